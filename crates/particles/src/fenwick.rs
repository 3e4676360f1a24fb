//! A Fenwick (binary indexed) tree of non-negative weights: point update,
//! append, swap-remove and sampling an index ∝ weight in O(log n), and a
//! rebuild in O(n) that clears the round-off incremental updates leave in
//! the partial sums.

/// Weights `w_0 … w_{n−1}` with prefix sums.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Fenwick {
    tree: Vec<f64>,
    weights: Vec<f64>,
}

impl Fenwick {
    /// `n` zero weights.
    pub fn new(n: usize) -> Self {
        Fenwick {
            tree: vec![0.0; n + 1],
            weights: vec![0.0; n],
        }
    }

    /// Number of weights.
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// Whether there are no weights.
    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    /// Sets `w_i`.
    pub fn set(&mut self, i: usize, w: f64) {
        let delta = w - self.weights[i];
        self.weights[i] = w;
        let mut k = i + 1;
        while k < self.tree.len() {
            self.tree[k] += delta;
            k += k & k.wrapping_neg();
        }
    }

    /// Appends `w_n = w`.
    pub fn push(&mut self, w: f64) {
        if self.tree.is_empty() {
            self.tree.push(0.0);
        }
        let k = self.tree.len();
        // node k sums w over (k − lowbit(k), k]: w plus its children
        let low = k & k.wrapping_neg();
        let mut s = w;
        let mut step = 1;
        while step < low {
            s += self.tree[k - step];
            step <<= 1;
        }
        self.tree.push(s);
        self.weights.push(w);
    }

    /// Removes `w_i`, moving the last weight into its place; returns the
    /// weight removed.
    pub fn swap_remove(&mut self, i: usize) -> f64 {
        let last = self.weights.len() - 1;
        let w = self.weights[i];
        if i != last {
            self.set(i, self.weights[last]);
        }
        // no node below the last covers it: dropping the last node is exact
        self.weights.pop();
        self.tree.pop();
        w
    }

    /// Recomputes every partial sum from the weights (O(n)), so that the
    /// sums carry only the rounding of one summation.
    pub fn rebuild(&mut self) {
        let n = self.weights.len();
        self.tree.clear();
        self.tree.resize(n + 1, 0.0);
        for k in 1..=n {
            self.tree[k] += self.weights[k - 1];
            let parent = k + (k & k.wrapping_neg());
            if parent <= n {
                self.tree[parent] += self.tree[k];
            }
        }
    }

    /// `w_i`.
    pub fn get(&self, i: usize) -> f64 {
        self.weights[i]
    }

    /// Σ w.
    pub fn total(&self) -> f64 {
        let mut k = self.weights.len();
        let mut s = 0.0;
        while k > 0 {
            s += self.tree[k];
            k &= k - 1;
        }
        s
    }

    /// The index whose cumulative interval contains `target` (a number in
    /// [0, total)); zero-weight slots are never returned unless all are zero.
    pub fn sample(&self, target: f64) -> usize {
        let n = self.weights.len();
        let mut pos = 0;
        let mut rem = target;
        let mut step = n.next_power_of_two();
        while step > 0 {
            let next = pos + step;
            if next <= n && self.tree[next] <= rem {
                pos = next;
                rem -= self.tree[next];
            }
            step >>= 1;
        }
        // skip zero-weight slots that round-off may land on
        let mut i = pos.min(n - 1);
        while self.weights[i] == 0.0 && i + 1 < n {
            i += 1;
        }
        while self.weights[i] == 0.0 && i > 0 {
            i -= 1;
        }
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_by_cumulative_weight() {
        let mut f = Fenwick::new(5);
        for (i, w) in [1.0, 0.0, 2.0, 3.0, 4.0].iter().enumerate() {
            f.set(i, *w);
        }
        assert_eq!(f.total(), 10.0);
        assert_eq!(f.sample(0.5), 0);
        assert_eq!(f.sample(1.5), 2);
        assert_eq!(f.sample(3.5), 3);
        assert_eq!(f.sample(9.9), 4);
        f.set(4, 0.0);
        assert_eq!(f.total(), 6.0);
        // each slot holds its own weight
        assert_eq!(
            (0..5).map(|i| f.get(i)).collect::<Vec<_>>(),
            [1.0, 0.0, 2.0, 3.0, 0.0]
        );
    }

    /// A target at or past the total (round-off in the caller) lands past
    /// the last positive weight; the trailing zero-weight slots are skipped
    /// backwards to it.
    #[test]
    fn trailing_zero_weights_are_never_sampled() {
        let mut f = Fenwick::new(4);
        for (i, w) in [1.0, 2.0, 0.0, 0.0].iter().enumerate() {
            f.set(i, *w);
        }
        for target in [2.999_999, 3.0, 3.5] {
            assert_eq!(f.sample(target), 1, "target {target}");
        }
        // all zero: the first slot, as documented
        let z = Fenwick::new(3);
        assert_eq!(z.sample(0.0), 0);
    }

    /// Appends and swap-removes keep every prefix sum equal to the direct
    /// sum of the weights, and a rebuild gives the same tree.
    #[test]
    fn push_and_swap_remove_keep_prefix_sums() {
        let mut f = Fenwick::default();
        let mut w: Vec<f64> = Vec::new();
        for k in 0..300u32 {
            let x = f64::from((k * 37) % 11);
            f.push(x);
            w.push(x);
            if k % 3 == 2 {
                let i = ((k * 13) as usize) % w.len();
                assert_eq!(f.swap_remove(i), w.swap_remove(i));
            }
            assert_eq!(f.len(), w.len());
            assert_eq!(f.total(), w.iter().sum::<f64>());
            let cut = w.len() / 2;
            let target = w[..cut].iter().sum::<f64>();
            if w[cut] > 0.0 {
                assert_eq!(f.sample(target), cut, "after {k} pushes");
            }
        }
        let before = f.tree.clone();
        f.rebuild();
        assert_eq!(f.tree, before, "small integers sum exactly either way");
    }
}
