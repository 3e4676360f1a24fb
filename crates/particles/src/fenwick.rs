//! A Fenwick (binary indexed) tree of non-negative weights: point update
//! and sampling an index ∝ weight in O(log n).

/// Weights `w_0 … w_{n−1}` with prefix sums.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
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

    /// The index whose cumulative interval contains `u · total` (u ∈ [0, 1)).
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
    }
}
