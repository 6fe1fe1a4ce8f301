//! The minimum-error boundary cut of image quilting (Efros & Freeman 2001): through an overlap,
//! the path of least summed squared difference between the old and the new block, found by
//! dynamic programming; the new block keeps the pixels on its side of the path.

/// For an `n_along` × `n_across` error surface (`err[a * n_across + k]`, `a` along the cut,
/// `k` across it), the offset across of the cheapest 8-connected path from end to end.
pub fn min_cut(err: &[f64], n_along: usize, n_across: usize) -> Vec<usize> {
    if n_across == 0 || n_along == 0 {
        return vec![0; n_along];
    }
    let mut cost = err[..n_across].to_vec();
    let mut from = vec![0usize; n_along * n_across];
    for a in 1..n_along {
        let mut next = vec![0.0; n_across];
        for k in 0..n_across {
            // Ties go to the smallest offset, so the cut is deterministic.
            let (mut best, mut arg) = (cost[k], k);
            if k > 0 && cost[k - 1] < best {
                (best, arg) = (cost[k - 1], k - 1);
            }
            if k + 1 < n_across && cost[k + 1] < best {
                (best, arg) = (cost[k + 1], k + 1);
            }
            next[k] = best + err[a * n_across + k];
            from[a * n_across + k] = arg;
        }
        cost = next;
    }
    let mut k = (0..n_across)
        .min_by(|&i, &j| cost[i].total_cmp(&cost[j]).then(i.cmp(&j)))
        .unwrap_or(0);
    let mut path = vec![0; n_along];
    for a in (0..n_along).rev() {
        path[a] = k;
        k = from[a * n_across + k];
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follows_the_valley() {
        // A 5 × 4 surface with a zero-cost valley wandering 1 → 2 → 2 → 3 → 2.
        let valley = [1, 2, 2, 3, 2];
        let mut e = vec![1.0; 5 * 4];
        for (a, &k) in valley.iter().enumerate() {
            e[a * 4 + k] = 0.0;
        }
        assert_eq!(min_cut(&e, 5, 4), valley);
    }
}
