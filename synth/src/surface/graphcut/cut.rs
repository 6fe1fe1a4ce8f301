//! The minimum cut of one piece against what the surface already holds: seam costs between
//! neighbouring samples (old seams as seam nodes, so a new piece can replace them), plus, when
//! painting, each sample's constraint cost of its feature mask against the target.

use super::{Run, SCALE};
use crate::maxflow::{FlowGraph, SINK, SOURCE};
use glam::Vec2;

impl Run<'_> {
    /// Which members take the new patch by the minimum cut, and the mean seam cost of the
    /// result along the pairs it leaves between different patches.
    pub(super) fn cut(
        &mut self,
        members: &[u32],
        w: &[Vec2],
        copy: usize,
        t: Vec2,
        side: usize,
    ) -> (Vec<bool>, f64) {
        let ch = self.ex.channels;
        let angle_b = self.copies[copy].angle;
        let src_b: Vec<Vec2> = w
            .iter()
            .map(|&wq| self.new_src(copy, t, side, wq))
            .collect();
        let mut bval = vec![0.0f32; members.len() * ch];
        for (v, &s) in bval.chunks_exact_mut(ch).zip(&src_b) {
            self.read(s, v);
        }
        let cap = |c: f64| (c * SCALE).round().min((1u64 << 40) as f64) as i64;
        let mut g = FlowGraph::new();
        let node: Vec<usize> = members
            .iter()
            .map(|&p| {
                if self.is_filled(p as usize) {
                    g.add_node()
                } else {
                    usize::MAX
                }
            })
            .collect();
        // The constraint: taking the new piece costs its mask's difference from the target;
        // keeping the old value, the old mask's (a source edge is paid on the new side).
        if let Some(c) = &self.constraint {
            for (i, &p) in members.iter().enumerate() {
                let p = p as usize;
                let new = self.mask_at(src_b[i]);
                let target = if c.verbatim { new } else { c.target[p] };
                if node[i] != usize::MAX {
                    let old = self.old_mask(p);
                    g.add_edge(
                        SOURCE,
                        node[i],
                        cap((c.weight * (new - target).abs()) as f64),
                        0,
                    );
                    g.add_edge(
                        node[i],
                        SINK,
                        cap((c.weight * (old - target).abs()) as f64),
                        0,
                    );
                }
            }
        }
        let (mut e1, mut e2, mut e3, mut e4) =
            (vec![0.0; ch], vec![0.0; ch], vec![0.0; ch], vec![0.0; ch]);
        for (i, &p) in members.iter().enumerate() {
            let p = p as usize;
            let bp = &bval[i * ch..(i + 1) * ch];
            for &q in &self.s.adjacency[p] {
                let q = q as usize;
                let filled_p = node[i] != usize::MAX;
                let filled_q = self.is_filled(q);
                if let Some(j) = self.in_patch(q) {
                    if j < i {
                        continue;
                    }
                    let bq = &bval[j * ch..(j + 1) * ch];
                    match (filled_p, filled_q) {
                        (true, true) => {
                            let (ap, cq) = (self.val(p), self.val(q));
                            if self.patch[p] == self.patch[q] {
                                let c = cap(self.seam(ap, cq, bp, bq));
                                g.add_edge(node[i], node[j], c, c);
                            } else {
                                // An old seam: its node lets the new patch cut through it.
                                self.continued(p, q, &mut e1);
                                self.continued(q, p, &mut e2);
                                let s = g.add_node();
                                let c1 = cap(self.seam(ap, &e1, bp, bq));
                                let c2 = cap(self.seam(&e2, cq, bp, bq));
                                let c3 = cap(self.seam(ap, &e1, &e2, cq));
                                g.add_edge(node[i], s, c1, c1);
                                g.add_edge(s, node[j], c2, c2);
                                g.add_edge(s, SINK, c3, 0);
                            }
                        }
                        (true, false) => {
                            self.continued(p, q, &mut e1);
                            let c = cap(self.seam(self.val(p), &e1, bp, bq));
                            g.add_edge(node[i], SINK, c, 0);
                        }
                        (false, true) => {
                            self.continued(q, p, &mut e2);
                            let c = cap(self.seam(&e2, self.val(q), bp, bq));
                            g.add_edge(node[j], SINK, c, 0);
                        }
                        (false, false) => {}
                    }
                } else if filled_p && filled_q {
                    // Taking the new patch at p opens a seam against q outside the patch.
                    self.continued(q, p, &mut e2);
                    self.read(self.extend(src_b[i], angle_b, p, q), &mut e3);
                    let c = cap(self.seam(&e2, self.val(q), bp, &e3));
                    g.add_edge(SOURCE, node[i], c, 0);
                }
            }
        }
        g.max_flow();
        let side_of = g.source_side();
        let takes: Vec<bool> = node
            .iter()
            .map(|&nd| nd == usize::MAX || !side_of[nd])
            .collect();
        // The seams the piece leaves: new-patch samples against kept neighbours.
        let (mut sum, mut pairs) = (0.0f64, 0usize);
        for (i, &p) in members.iter().enumerate() {
            if !takes[i] {
                continue;
            }
            let p = p as usize;
            let bp = &bval[i * ch..(i + 1) * ch];
            for &q in &self.s.adjacency[p] {
                let q = q as usize;
                let kept = match self.in_patch(q) {
                    Some(j) => !takes[j],
                    None => true,
                };
                if !kept || !self.is_filled(q) {
                    continue;
                }
                self.read(self.extend(src_b[i], angle_b, p, q), &mut e3);
                self.continued(q, p, &mut e4);
                sum += self.seam(bp, &e3, &e4, self.val(q));
                pairs += 1;
            }
        }
        (takes, if pairs == 0 { 0.0 } else { sum / pairs as f64 })
    }

    /// The seams among the neighbour pairs (p, q), p < q, both `inside`: the summed Kwatra cost
    /// of the pairs from different patches (of their two continuations), how many such pairs
    /// there are, and how many pairs in all.
    pub(crate) fn seam_energy(&self, inside: &[bool]) -> (f64, usize, usize) {
        let ch = self.ex.channels;
        let (mut e1, mut e2) = (vec![0.0; ch], vec![0.0; ch]);
        let (mut sum, mut cut, mut pairs) = (0.0f64, 0usize, 0usize);
        for p in 0..inside.len() {
            if !inside[p] || !self.is_filled(p) {
                continue;
            }
            for &q in &self.s.adjacency[p] {
                let q = q as usize;
                if q <= p || !inside[q] || !self.is_filled(q) {
                    continue;
                }
                pairs += 1;
                if self.patch[p] != self.patch[q] {
                    self.continued(p, q, &mut e1);
                    self.continued(q, p, &mut e2);
                    sum += self.seam(self.val(p), &e1, &e2, self.val(q));
                    cut += 1;
                }
            }
        }
        (sum, cut, pairs)
    }
}
