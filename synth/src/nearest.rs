//! Approximate-then-exact nearest neighbours among a texture's patches or neighbourhoods: a
//! kd-tree (kiddo) over their 16 leading principal components finds the 16 closest, which are
//! then re-ranked by their exact distance. Shared by the metrics and the optimization-based
//! methods; never a linear scan.

use kiddo::{KdTree, SquaredEuclidean};
use nalgebra::{DMatrix, SymmetricEigen};

/// Principal components kept.
pub const DIMS: usize = 16;
/// Approximate neighbours re-ranked exactly.
pub const RERANK: usize = 16;
/// Vectors the principal axes are estimated from (evenly spaced through the set).
const PCA_SAMPLE: usize = 4096;

/// A searchable set of `len` vectors of one length, each produced on demand by the caller.
pub struct Index {
    mean: Vec<f32>,
    axes: Vec<Vec<f32>>,
    tree: KdTree<f32, DIMS>,
    /// Items sharing one projection (flat regions give thousands of identical patches, which
    /// kiddo's leaves cannot split): the tree holds each distinct projection once.
    groups: Vec<Vec<u32>>,
}

/// The top principal axes of `sample` and its mean.
fn pca(sample: &[Vec<f32>]) -> (Vec<f32>, Vec<Vec<f32>>) {
    let d = sample[0].len();
    let n = sample.len() as f64;
    let mut mean = vec![0.0f64; d];
    for p in sample {
        for (m, &v) in mean.iter_mut().zip(p) {
            *m += v as f64 / n;
        }
    }
    let mut cov = DMatrix::<f64>::zeros(d, d);
    for p in sample {
        let c: Vec<f64> = p.iter().zip(&mean).map(|(&v, m)| v as f64 - m).collect();
        for a in 0..d {
            if c[a] == 0.0 {
                continue;
            }
            for b in a..d {
                cov[(a, b)] += c[a] * c[b];
            }
        }
    }
    for a in 0..d {
        for b in 0..a {
            cov[(a, b)] = cov[(b, a)];
        }
    }
    let eig = SymmetricEigen::new(cov);
    let mut order: Vec<usize> = (0..d).collect();
    order.sort_by(|&a, &b| {
        eig.eigenvalues[b]
            .total_cmp(&eig.eigenvalues[a])
            .then(a.cmp(&b))
    });
    let axes = order
        .iter()
        .take(DIMS)
        .map(|&k| {
            eig.eigenvectors
                .column(k)
                .iter()
                .map(|&v| v as f32)
                .collect()
        })
        .collect();
    (mean.iter().map(|&m| m as f32).collect(), axes)
}

/// Squared Euclidean distance.
pub fn distance2(a: &[f32], b: &[f32]) -> f64 {
    a.iter().zip(b).map(|(x, y)| ((x - y) as f64).powi(2)).sum()
}

impl Index {
    /// Indexes items `0..len`, item `i` being `vector(i)`.
    pub fn build(len: usize, vector: impl Fn(usize) -> Vec<f32>) -> Self {
        let step = len.div_ceil(PCA_SAMPLE).max(1);
        let sample: Vec<Vec<f32>> = (0..len).step_by(step).map(&vector).collect();
        let (mean, axes) = pca(&sample);
        let mut index = Index {
            mean,
            axes,
            tree: KdTree::new(),
            groups: Vec::new(),
        };
        let mut seen: std::collections::HashMap<[u32; DIMS], usize> = Default::default();
        for i in 0..len {
            let q = index.project(&vector(i));
            let key = q.map(f32::to_bits);
            match seen.get(&key) {
                Some(&g) => index.groups[g].push(i as u32),
                None => {
                    seen.insert(key, index.groups.len());
                    index.tree.add(&q, index.groups.len() as u64);
                    index.groups.push(vec![i as u32]);
                }
            }
        }
        index
    }

    fn project(&self, p: &[f32]) -> [f32; DIMS] {
        let mut q = [0.0f32; DIMS];
        for (k, a) in self.axes.iter().enumerate() {
            q[k] = p
                .iter()
                .zip(&self.mean)
                .zip(a)
                .map(|((&v, &m), &w)| (v - m) * w)
                .sum();
        }
        q
    }

    /// The item nearest to `q` and its exact squared distance, `distance2(i)` giving the exact
    /// squared distance from `q` to item `i`; ties go to the lowest index.
    pub fn nearest(&self, q: &[f32], distance2: impl Fn(usize) -> f64) -> (usize, f64) {
        if self.groups.is_empty() {
            return (0, f64::INFINITY);
        }
        let pq = self.project(q);
        self.tree
            .nearest_n::<SquaredEuclidean>(&pq, RERANK.min(self.groups.len()))
            .iter()
            .flat_map(|nn| self.groups[nn.item as usize].iter())
            .map(|&i| (i as usize, distance2(i as usize)))
            .fold((usize::MAX, f64::INFINITY), |best, c| {
                if c.1 < best.1 || (c.1 == best.1 && c.0 < best.0) {
                    c
                } else {
                    best
                }
            })
    }
}
