//! Maximum flow / minimum s–t cut by Dinic's algorithm (blocking flows on BFS level graphs),
//! for graphcut textures' seams.
//!
//! Hand-written: the crates that offer max-flow (pathfinding's Edmonds–Karp, petgraph's
//! Ford–Fulkerson) want `Ord` capacities on generic graphs and run one augmenting path per BFS,
//! far slower on the grid graphs of texture seams than Dinic's blocking flows. Capacities are
//! integers (the seam costs are quantised by the caller), so the flow is exact and the cut is
//! the same on every run.

/// A capacity large enough never to be cut: ties a pixel to its terminal.
pub const INFINITE: i64 = 1 << 52;

/// The source terminal: nodes on its side of the cut keep what they had.
pub const SOURCE: usize = 0;
/// The sink terminal: nodes on its side of the cut take the new value.
pub const SINK: usize = 1;

/// A flow network: the terminals [`SOURCE`] and [`SINK`] plus nodes from [`FlowGraph::add_node`].
#[derive(Default)]
pub struct FlowGraph {
    /// Per edge: head node and residual capacity; edge `e ^ 1` is its reverse.
    head: Vec<u32>,
    cap: Vec<i64>,
    /// For each node, the indices of its outgoing edges.
    adj: Vec<Vec<u32>>,
}

impl FlowGraph {
    /// A graph of the two terminals and no edges.
    pub fn new() -> Self {
        FlowGraph {
            adj: vec![Vec::new(), Vec::new()],
            ..Default::default()
        }
    }

    /// Adds a node and returns its index.
    pub fn add_node(&mut self) -> usize {
        self.adj.push(Vec::new());
        self.adj.len() - 1
    }

    /// Adds an edge `a → b` of capacity `ab` whose reverse has capacity `ba`.
    pub fn add_edge(&mut self, a: usize, b: usize, ab: i64, ba: i64) {
        if a == b || (ab <= 0 && ba <= 0) {
            return;
        }
        let e = self.head.len() as u32;
        self.head.push(b as u32);
        self.cap.push(ab.max(0));
        self.head.push(a as u32);
        self.cap.push(ba.max(0));
        self.adj[a].push(e);
        self.adj[b].push(e + 1);
    }

    /// Pushes the maximum flow from source to sink and returns its value.
    pub fn max_flow(&mut self) -> i64 {
        let (s, t) = (SOURCE, SINK);
        let nodes = self.adj.len();
        let mut flow = 0i64;
        let mut level = vec![u32::MAX; nodes];
        let mut next = vec![0usize; nodes];
        let mut queue = Vec::with_capacity(nodes);
        loop {
            // Level graph by breadth-first search on residual edges.
            level.iter_mut().for_each(|l| *l = u32::MAX);
            level[s] = 0;
            queue.clear();
            queue.push(s);
            let mut qi = 0;
            while qi < queue.len() {
                let u = queue[qi];
                qi += 1;
                for &e in &self.adj[u] {
                    let v = self.head[e as usize] as usize;
                    if self.cap[e as usize] > 0 && level[v] == u32::MAX {
                        level[v] = level[u] + 1;
                        queue.push(v);
                    }
                }
            }
            if level[t] == u32::MAX {
                return flow;
            }
            next.iter_mut().for_each(|n| *n = 0);
            // Blocking flow: iterative depth-first augmentation along increasing levels.
            loop {
                let pushed = self.augment(s, t, &level, &mut next);
                if pushed == 0 {
                    break;
                }
                flow += pushed;
            }
        }
    }

    /// One augmenting path along the level graph (iterative DFS with per-node edge cursors).
    fn augment(&mut self, s: usize, t: usize, level: &[u32], next: &mut [usize]) -> i64 {
        let mut path: Vec<u32> = Vec::new();
        let mut u = s;
        loop {
            if u == t {
                let push = path
                    .iter()
                    .map(|&e| self.cap[e as usize])
                    .min()
                    .unwrap_or(0);
                for &e in &path {
                    self.cap[e as usize] -= push;
                    self.cap[(e ^ 1) as usize] += push;
                }
                return push;
            }
            let mut advanced = false;
            while next[u] < self.adj[u].len() {
                let e = self.adj[u][next[u]] as usize;
                let v = self.head[e] as usize;
                if self.cap[e] > 0 && level[v] == level[u] + 1 {
                    path.push(e as u32);
                    u = v;
                    advanced = true;
                    break;
                }
                next[u] += 1;
            }
            if !advanced {
                // Dead end: retreat and skip the edge that led here.
                let Some(e) = path.pop() else {
                    return 0;
                };
                u = self.head[(e ^ 1) as usize] as usize;
                next[u] += 1;
            }
        }
    }

    /// After [`FlowGraph::max_flow`]: which nodes (terminals included) are on the source's side
    /// of the minimum cut.
    pub fn source_side(&self) -> Vec<bool> {
        let mut seen = vec![false; self.adj.len()];
        let mut stack = vec![SOURCE];
        seen[SOURCE] = true;
        while let Some(u) = stack.pop() {
            for &e in &self.adj[u] {
                let v = self.head[e as usize] as usize;
                if self.cap[e as usize] > 0 && !seen[v] {
                    seen[v] = true;
                    stack.push(v);
                }
            }
        }
        seen
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn textbook_network() {
        // CLRS figure 26.1: max flow 23.
        let mut g = FlowGraph::new();
        let v: Vec<usize> = (0..4).map(|_| g.add_node()).collect();
        let (s, t) = (SOURCE, SINK);
        for (a, b, c) in [
            (s, v[0], 16),
            (s, v[1], 13),
            (v[0], v[2], 12),
            (v[1], v[0], 4),
            (v[1], v[3], 14),
            (v[2], v[1], 9),
            (v[2], t, 20),
            (v[3], v[2], 7),
            (v[3], t, 4),
        ] {
            g.add_edge(a, b, c, 0);
        }
        assert_eq!(g.max_flow(), 23);
        // The minimum cut separates {s, 0, 1, 3} from {2, t}.
        let side = g.source_side();
        assert_eq!(
            v.iter().map(|&i| side[i]).collect::<Vec<_>>(),
            vec![true, true, false, true]
        );
        assert!(side[s] && !side[t]);
    }

    #[test]
    fn undirected_grid_cut() {
        // A 1 × 3 chain s – a – b – c – t with a weak middle link: the cut falls there.
        let mut g = FlowGraph::new();
        let (a, b, c) = (g.add_node(), g.add_node(), g.add_node());
        g.add_edge(SOURCE, a, INFINITE, 0);
        g.add_edge(a, b, 7, 7);
        g.add_edge(b, c, 2, 2);
        g.add_edge(c, SINK, INFINITE, 0);
        assert_eq!(g.max_flow(), 2);
        let side = g.source_side();
        assert_eq!((side[a], side[b], side[c]), (true, true, false));
    }
}
