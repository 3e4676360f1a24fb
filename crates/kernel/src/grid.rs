//! The hybrid integer/geometric mass grid (ARCHITECTURE.md, "The mass grid").

use crate::KernelError;
use serde::{Deserialize, Serialize};

/// How a grid is laid out: exact integer bins `1..=exact_below`, then
/// `bins_per_decade` geometric bins per decade, up to `max_mass` if given
/// (the grid is then capped) or growing without bound otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// K: every integer mass 1..=K has its own bin.
    pub exact_below: u64,
    /// B: geometric bins per decade of mass above K + ½.
    pub bins_per_decade: u64,
    /// Largest representable mass; `None` lets the grid grow.
    pub max_mass: Option<f64>,
}

impl GridSpec {
    /// Checks the parameters: 1 ≤ K ≤ [`MAX_EXACT_MASSES`](crate::MAX_EXACT_MASSES),
    /// 1 ≤ B ≤ 1000, max mass finite and ≥ 2.
    pub fn validate(&self) -> Result<(), KernelError> {
        // B first: the default K is derived from it, so a B out of range
        // must be named as B, not as the K it implies
        if !(1..=1000).contains(&self.bins_per_decade) {
            return Err(KernelError::InvalidBinsPerDecade(self.bins_per_decade));
        }
        if !(1..=crate::MAX_EXACT_MASSES as u64).contains(&self.exact_below) {
            return Err(KernelError::InvalidExactBelow(self.exact_below));
        }
        if let Some(m) = self.max_mass
            && !(m.is_finite() && m >= 2.0)
        {
            return Err(KernelError::InvalidMaxMass(m));
        }
        Ok(())
    }

    /// The default K for `bins_per_decade` B: at least 16, and large enough
    /// that the first geometric cell is at least one monomer mass wide,
    /// `K + ½ ≥ 1/(10^{1/B} − 1)` (narrower cells would hold no integer mass
    /// and misrepresent the discrete distribution there).
    pub fn default_exact_below(bins_per_decade: u64) -> u64 {
        let r = 10f64.powf(1.0 / bins_per_decade.max(1) as f64) - 1.0;
        ((1.0 / r - 0.5).ceil() as u64).max(16)
    }

    /// Edge `i` of the geometric part, `(K + ½)·10^{i/B}`, computed directly
    /// (not by repeated multiplication) so that a grown grid has the same
    /// edges as one built at full size.
    pub fn geometric_edge(&self, i: usize) -> f64 {
        (self.exact_below as f64 + 0.5) * 10f64.powf(i as f64 / self.bins_per_decade as f64)
    }
}

/// Whether a bin holds one exact integer mass or a continuum of masses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BinKind {
    /// An integer bin: all its clusters have exactly this mass.
    Exact,
    /// A geometric cell: masses spread over `[lo, hi)`.
    Cell,
}

/// One bin of the grid: its edges, pivot and width (all in monomer masses).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bin {
    /// Lower edge.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Representative mass: the integer for an exact bin, the midpoint of a cell.
    pub pivot: f64,
    /// Exact integer bin or geometric cell.
    pub kind: BinKind,
}

impl Bin {
    /// Width `hi − lo` (1 for an integer bin).
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
}

/// The hybrid mass grid: integer bins 1..=K, then geometric cells.
#[derive(Debug, Clone, PartialEq)]
pub struct MassGrid {
    spec: GridSpec,
    bins: Vec<Bin>,
    /// Number of geometric edges in use (cells = edges − 1).
    geometric_edges: usize,
}

impl MassGrid {
    /// Builds a grid whose top edge is at least `top` (or the cap, if lower).
    pub fn new(spec: GridSpec, top: f64) -> Result<Self, KernelError> {
        spec.validate()?;
        let cap = spec.max_mass.unwrap_or(f64::INFINITY);
        let n_exact = if cap < spec.exact_below as f64 + 0.5 {
            cap.floor() as u64
        } else {
            spec.exact_below
        };
        let bins = (1..=n_exact)
            .map(|k| {
                let k = k as f64;
                Bin {
                    lo: k - 0.5,
                    hi: k + 0.5,
                    pivot: k,
                    kind: BinKind::Exact,
                }
            })
            .collect();
        let mut grid = MassGrid {
            spec,
            bins,
            geometric_edges: 0,
        };
        if n_exact == spec.exact_below && cap > spec.exact_below as f64 + 0.5 {
            grid.geometric_edges = 1;
            grid.grow_to(top);
        }
        Ok(grid)
    }

    /// The layout this grid was built from.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// All bins, lowest mass first.
    pub fn bins(&self) -> &[Bin] {
        &self.bins
    }

    /// Number of bins.
    pub fn len(&self) -> usize {
        self.bins.len()
    }

    /// True if the grid has no bins (never, for a valid spec).
    pub fn is_empty(&self) -> bool {
        self.bins.is_empty()
    }

    /// Number of exact integer bins at the bottom.
    pub fn n_exact(&self) -> usize {
        self.bins
            .iter()
            .take_while(|b| b.kind == BinKind::Exact)
            .count()
    }

    /// Upper edge of the top bin: the largest mass the grid holds.
    pub fn top(&self) -> f64 {
        self.bins.last().map_or(0.5, |b| b.hi)
    }

    /// True if the grid has reached its cap (`max_mass`) and cannot grow.
    pub fn is_capped(&self) -> bool {
        match self.spec.max_mass {
            Some(m) => self.geometric_edges == 0 || self.top() >= m,
            None => false,
        }
    }

    /// Adds geometric cells until the top edge is at least `top` or the cap
    /// is reached. Returns the number of cells added. Existing bins are not
    /// changed, so a state on the old grid is a prefix of one on the new.
    pub fn grow_to(&mut self, top: f64) -> usize {
        if self.geometric_edges == 0 {
            return 0;
        }
        let cap = self.spec.max_mass.unwrap_or(f64::INFINITY);
        let before = self.bins.len();
        while self.top() < top && self.top() < cap {
            let lo = self.spec.geometric_edge(self.geometric_edges - 1);
            let mut hi = self.spec.geometric_edge(self.geometric_edges);
            if hi > cap {
                hi = cap;
            }
            self.bins.push(Bin {
                lo,
                hi,
                pivot: 0.5 * (lo + hi),
                kind: BinKind::Cell,
            });
            self.geometric_edges += 1;
        }
        self.bins.len() - before
    }

    /// Adds `weight` clusters of mass `m` to per-bin `counts`, the cluster
    /// occupying `[m − ½, m + ½]` as integer bins do (ARCHITECTURE.md): a mass whose
    /// unit interval straddles a geometric edge is shared in proportion. This
    /// is how every engine bins integer masses, so binned counts compare
    /// between engines without the comb of one to three masses per narrow
    /// cell. Mass past the top is not counted (returns the weight left out).
    pub fn deposit(&self, m: f64, weight: f64, counts: &mut [f64]) -> f64 {
        assert_eq!(counts.len(), self.bins.len());
        let (a, b) = (m - 0.5, m + 0.5);
        let Some(mut k) = self.locate(a.max(0.5)) else {
            return weight;
        };
        let mut left = weight;
        while k < self.bins.len() && self.bins[k].lo < b {
            let overlap = b.min(self.bins[k].hi) - a.max(self.bins[k].lo);
            if overlap > 0.0 {
                counts[k] += weight * overlap;
                left -= weight * overlap;
            }
            k += 1;
        }
        left.max(0.0)
    }

    /// Index of the bin holding mass `m`, or `None` above the top (or below ½).
    /// A mass exactly on an edge belongs to the bin above it.
    pub fn locate(&self, m: f64) -> Option<usize> {
        if m.is_nan() || m < 0.5 || m >= self.top() {
            return None;
        }
        // bins are sorted and contiguous: find the first bin with hi > m
        let idx = self.bins.partition_point(|b| b.hi <= m);
        (idx < self.bins.len()).then_some(idx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(k: u64, b: u64, max: Option<f64>) -> GridSpec {
        GridSpec {
            exact_below: k,
            bins_per_decade: b,
            max_mass: max,
        }
    }

    #[test]
    fn bins_are_contiguous_and_geometric() {
        let g = MassGrid::new(spec(16, 20, None), 1e4).unwrap();
        assert_eq!(g.n_exact(), 16);
        for w in g.bins().windows(2) {
            assert_eq!(w[0].hi, w[1].lo);
        }
        let r = 10f64.powf(1.0 / 20.0);
        for b in &g.bins()[16..] {
            assert!((b.hi / b.lo - r).abs() < 1e-12);
        }
        assert!(g.top() >= 1e4 && g.top() < 1e4 * r);
    }

    #[test]
    fn grown_grid_equals_one_built_large() {
        let mut small = MassGrid::new(spec(8, 10, None), 100.0).unwrap();
        let big = MassGrid::new(spec(8, 10, None), 1e5).unwrap();
        small.grow_to(1e5);
        assert_eq!(small, big);
    }

    #[test]
    fn capped_grid_ends_at_max_mass() {
        let g = MassGrid::new(spec(16, 10, Some(1000.0)), 1e6).unwrap();
        assert_eq!(g.top(), 1000.0);
        assert!(g.is_capped());
        let d = MassGrid::new(spec(100, 10, Some(50.0)), 1e6).unwrap();
        assert_eq!(d.len(), 50);
        assert_eq!(d.top(), 50.5);
        assert!(d.is_capped());
    }

    #[test]
    fn locate_finds_the_containing_bin() {
        let g = MassGrid::new(spec(4, 5, None), 1e3).unwrap();
        for (i, b) in g.bins().iter().enumerate() {
            assert_eq!(g.locate(b.lo), Some(i));
            assert_eq!(g.locate(0.5 * (b.lo + b.hi)), Some(i));
        }
        assert_eq!(g.locate(g.top()), None);
        assert_eq!(g.locate(0.2), None);
        assert_eq!(g.locate(f64::NAN), None);
    }

    #[test]
    fn default_exact_below_keeps_cells_a_monomer_wide() {
        assert_eq!(GridSpec::default_exact_below(20), 16);
        for b in [10, 20, 40, 80, 160, 320] {
            let k = GridSpec::default_exact_below(b);
            let s = spec(k, b, None);
            assert!(
                s.geometric_edge(1) - s.geometric_edge(0) >= 1.0,
                "B = {b}, K = {k}"
            );
        }
    }

    #[test]
    fn deposit_shares_a_unit_interval() {
        let g = MassGrid::new(spec(4, 5, None), 100.0).unwrap();
        let mut counts = vec![0.0; g.len()];
        for m in 1..60 {
            assert_eq!(g.deposit(m as f64, 1.0, &mut counts), 0.0);
        }
        assert!((counts.iter().sum::<f64>() - 59.0).abs() < 1e-12);
        assert_eq!(counts[..4], [1.0, 1.0, 1.0, 1.0]);
    }

    #[test]
    fn bad_specs_are_rejected() {
        assert!(spec(0, 10, None).validate().is_err());
        assert!(spec(4, 0, None).validate().is_err());
        assert!(spec(4, 10, Some(f64::NAN)).validate().is_err());
        assert!(spec(4, 10, Some(1.0)).validate().is_err());
    }
}
