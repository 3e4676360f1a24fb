//! The close-approach sampler: pairs (i, j) drawn at the rate
//! Γ_ij / V = π (r_i + r_j)² |v_i − v_j| / V of the paper's eq. 1 by
//! thinning against a majorant that is exact in the radii and tight in the
//! speeds.
//!
//! Clusters are binned into speed classes of equal width in ln v. Within the
//! pair of classes a ≤ b, |v_i − v_j| ≤ D_ab = v⁺_b − v⁻_a, with v⁻, v⁺
//! bounds on the speeds present in a class; the majorant of a pair is
//! M_ij = π (r_i + r_j)² D_ab / V, and its sum over the pairs of two classes
//! factorises exactly:
//!
//! Σ_{i∈a, j∈b} (r_i + r_j)² = n_b S2_a + 2 S1_a S1_b + n_a S2_b (a < b),
//! Σ_{i<j∈a} (r_i + r_j)² ≤ (n_a − 1) S2_a + (S1_a² − S2_a) (a = b),
//!
//! with n the count, S1 = Σ r and S2 = Σ r² of a class (the same-class bound
//! counts the diagonal i = j of the cross term, whose draws are redrawn).
//! A class pair is drawn ∝ D_ab P_ab from a small table, one of the three
//! terms ∝ its weight, and the members from per-class Fenwick trees by r², by
//! r or uniformly, so a pair is proposed at rate M_ij exactly; it is accepted
//! with probability |v_i − v_j| / D_ab = Γ_ij / M_ij.
//!
//! The bounds v⁻, v⁺ only widen when a cluster enters a class and are reset
//! to the members' extremes when the class's trees are rebuilt, so they
//! always bound the speeds present. Incremental sums drift by round-off; a
//! class's trees are rebuilt after as many updates as it has members (plus a
//! constant), and the class table is recomputed from the classes every
//! [`TABLE_RESYNC`] refreshes, so every sum carries at most the rounding of a
//! bounded number of updates.

use crate::fenwick::Fenwick;
use rand::RngExt;

/// Width of a speed class in ln v: a class spans a factor e^{1/32} ≈ 1.032
/// in fall speed.
pub const CLASS_WIDTH: f64 = 1.0 / 32.0;

/// Class refreshes between two recomputations of the whole class table.
pub const TABLE_RESYNC: u64 = 4096;

/// Updates of a class beyond its member count after which its trees are
/// rebuilt.
const TREE_SLACK: usize = 256;

/// The clusters of one speed class.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
struct Class {
    /// Slot of each member.
    members: Vec<u32>,
    /// Enclosing radius r of each member.
    r: Fenwick,
    /// r² of each member.
    r2: Fenwick,
    /// Lower bound on the members' speeds.
    v_lo: f64,
    /// Upper bound on the members' speeds.
    v_hi: f64,
    /// Updates since the trees were last rebuilt.
    updates: usize,
    /// Σ r and Σ r² as the trees give them.
    s1: f64,
    s2: f64,
}

impl Class {
    fn empty() -> Self {
        Class {
            v_lo: f64::INFINITY,
            v_hi: f64::NEG_INFINITY,
            ..Class::default()
        }
    }

    fn n(&self) -> f64 {
        self.members.len() as f64
    }
}

/// Speed classes of the live clusters, with the table of class-pair
/// majorant weights. Slots are the simulation's cluster slots.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub(crate) struct SpeedClasses {
    /// Class index (in units of [`CLASS_WIDTH`] of ln v) of `classes[0]`.
    first: i64,
    classes: Vec<Class>,
    /// `table[a K + b]` = D_ab P_ab for b ≥ a (zero below the diagonal).
    table: Vec<f64>,
    /// Row sums of `table`.
    rows: Vec<f64>,
    /// Per slot: speed, class (relative to `first`) and position in the
    /// class; `u32::MAX` class for an empty slot.
    v: Vec<f64>,
    class: Vec<u32>,
    pos: Vec<u32>,
    /// Classes changed since the last refresh of the table.
    dirty: Vec<u32>,
    refreshes: u64,
}

/// A proposal: the two slots (`None` only when no pair can approach); the total
/// majorant weight Σ D_ab P_ab (rate × V/π); and D of the pair's classes.
pub(crate) struct Proposal {
    pub pair: Option<(usize, usize)>,
    pub total: f64,
    pub bound: f64,
}

fn class_index(v: f64) -> i64 {
    (v.ln() / CLASS_WIDTH).floor() as i64
}

impl SpeedClasses {
    /// Room for `slots` slots, all empty.
    pub fn new(slots: usize) -> Self {
        SpeedClasses {
            v: vec![0.0; slots],
            class: vec![u32::MAX; slots],
            pos: vec![0; slots],
            ..SpeedClasses::default()
        }
    }

    /// Cached fall speed of slot `i`.
    pub fn v(&self, i: usize) -> f64 {
        self.v[i]
    }

    /// Puts slot `i` with radius `r` and speed `v` into its class.
    pub fn insert(&mut self, i: usize, r: f64, v: f64) {
        assert!(v > 0.0 && v.is_finite(), "fall speed {v} of slot {i}");
        assert_eq!(self.class[i], u32::MAX, "slot {i} is already in a class");
        let k = class_index(v);
        if self.classes.is_empty() {
            self.first = k;
        }
        if k < self.first {
            let extra = (self.first - k) as usize;
            self.classes
                .splice(0..0, (0..extra).map(|_| Class::empty()));
            self.first = k;
            for c in self.class.iter_mut().filter(|c| **c != u32::MAX) {
                *c += extra as u32;
            }
            for d in &mut self.dirty {
                *d += extra as u32;
            }
            self.resize_table();
        }
        let c = (k - self.first) as usize;
        if c >= self.classes.len() {
            self.classes.resize_with(c + 1, Class::empty);
            self.resize_table();
        }
        let class = &mut self.classes[c];
        self.v[i] = v;
        self.class[i] = c as u32;
        self.pos[i] = class.members.len() as u32;
        class.members.push(i as u32);
        class.r.push(r);
        class.r2.push(r * r);
        class.v_lo = class.v_lo.min(v);
        class.v_hi = class.v_hi.max(v);
        self.touch(c);
    }

    /// Takes slot `i` out of its class.
    pub fn remove(&mut self, i: usize) {
        let c = self.class[i] as usize;
        assert_ne!(self.class[i], u32::MAX, "slot {i} is in no class");
        let p = self.pos[i] as usize;
        let class = &mut self.classes[c];
        class.members.swap_remove(p);
        class.r.swap_remove(p);
        class.r2.swap_remove(p);
        if let Some(&moved) = class.members.get(p) {
            self.pos[moved as usize] = p as u32;
        }
        if class.members.is_empty() {
            *class = Class::empty();
        }
        self.class[i] = u32::MAX;
        self.touch(c);
    }

    fn touch(&mut self, c: usize) {
        let class = &mut self.classes[c];
        class.updates += 1;
        if class.updates > class.members.len() + TREE_SLACK {
            class.r.rebuild();
            class.r2.rebuild();
            class.updates = 0;
            let speeds = class.members.iter().map(|&m| self.v[m as usize]);
            let (lo, hi) = speeds.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(v), h.max(v))
            });
            class.v_lo = lo;
            class.v_hi = hi;
        }
        class.s1 = class.r.total();
        class.s2 = class.r2.total();
        if !self.dirty.contains(&(c as u32)) {
            self.dirty.push(c as u32);
        }
    }

    fn resize_table(&mut self) {
        let k = self.classes.len();
        self.table = vec![0.0; k * k];
        self.rows = vec![0.0; k];
        self.dirty.clear();
        self.resync();
    }

    /// D_ab P_ab of the class pair a ≤ b.
    fn weight(&self, a: usize, b: usize) -> f64 {
        let (ca, cb) = (&self.classes[a], &self.classes[b]);
        if a == b {
            if ca.members.len() < 2 {
                return 0.0;
            }
            let p = (ca.n() - 1.0) * ca.s2 + (ca.s1 * ca.s1 - ca.s2).max(0.0);
            (ca.v_hi - ca.v_lo) * p
        } else {
            if ca.members.is_empty() || cb.members.is_empty() {
                return 0.0;
            }
            let p = cb.n() * ca.s2 + 2.0 * ca.s1 * cb.s1 + ca.n() * cb.s2;
            (cb.v_hi - ca.v_lo) * p
        }
    }

    /// Recomputes the whole table and its row sums.
    fn resync(&mut self) {
        let k = self.classes.len();
        for a in 0..k {
            let mut row = 0.0;
            for b in a..k {
                let w = self.weight(a, b);
                self.table[a * k + b] = w;
                row += w;
            }
            self.rows[a] = row;
        }
    }

    /// Brings the table up to date with the classes changed since.
    fn refresh(&mut self) {
        let k = self.classes.len();
        while let Some(c) = self.dirty.pop() {
            let c = c as usize;
            for a in 0..c {
                let w = self.weight(a, c);
                self.rows[a] += w - self.table[a * k + c];
                self.table[a * k + c] = w;
            }
            let mut row = 0.0;
            for b in c..k {
                let w = self.weight(c, b);
                self.table[c * k + b] = w;
                row += w;
            }
            self.rows[c] = row;
            self.refreshes += 1;
            if self.refreshes.is_multiple_of(TABLE_RESYNC) {
                self.resync();
            }
        }
    }

    /// Draws a pair from the majorant: a class pair ∝ D_ab P_ab, then the
    /// members ∝ (r_i + r_j)². `total` is 0 when no pair can approach.
    pub fn propose(&mut self, rng: &mut impl rand::Rng) -> Proposal {
        if !self.dirty.is_empty() {
            self.refresh();
        }
        let total: f64 = self.rows.iter().sum();
        if total <= 0.0 {
            return Proposal {
                pair: None,
                total: 0.0,
                bound: 0.0,
            };
        }
        let k = self.classes.len();
        let a = pick(&self.rows, rng.random::<f64>() * total);
        let row = &self.table[a * k..(a + 1) * k];
        let b = pick(row, rng.random::<f64>() * self.rows[a]);
        let (ca, cb) = (&self.classes[a], &self.classes[b]);
        let bound = if a == b {
            ca.v_hi - ca.v_lo
        } else {
            cb.v_hi - ca.v_lo
        };
        let pair = if a != b {
            let t1 = cb.n() * ca.s2;
            let t2 = 2.0 * ca.s1 * cb.s1;
            let t3 = ca.n() * cb.s2;
            let u = rng.random::<f64>() * (t1 + t2 + t3);
            let (p, q) = if u < t1 {
                (by(&ca.r2, ca.s2, rng), uniform(cb, rng))
            } else if u < t1 + t2 {
                (by(&ca.r, ca.s1, rng), by(&cb.r, cb.s1, rng))
            } else {
                (uniform(ca, rng), by(&cb.r2, cb.s2, rng))
            };
            (ca.members[p], cb.members[q])
        } else {
            let ta = (ca.n() - 1.0) * ca.s2;
            let tb = (ca.s1 * ca.s1 - ca.s2).max(0.0);
            let u = rng.random::<f64>() * (ta + tb);
            let n = ca.members.len();
            let (p, q) = if u < ta {
                // i ∝ r², j uniform among the other n − 1
                let p = by(&ca.r2, ca.s2, rng);
                let q = rng.random_range(0..n - 1);
                (p, if q >= p { q + 1 } else { q })
            } else {
                // i, j ∝ r each, redrawn until distinct: ∝ r_i r_j, i ≠ j
                loop {
                    let (p, q) = (by(&ca.r, ca.s1, rng), by(&ca.r, ca.s1, rng));
                    if p != q {
                        break (p, q);
                    }
                }
            };
            (ca.members[p], ca.members[q])
        };
        Proposal {
            pair: Some((pair.0 as usize, pair.1 as usize)),
            total,
            bound,
        }
    }
}

/// A uniformly random member position of `c`.
fn uniform(c: &Class, rng: &mut impl rand::Rng) -> usize {
    rng.random_range(0..c.members.len())
}

/// A member position of the tree `f` drawn ∝ its weights (Σ = `total`).
fn by(f: &Fenwick, total: f64, rng: &mut impl rand::Rng) -> usize {
    f.sample(rng.random::<f64>() * total)
}

/// The index whose cumulative interval of `w` contains `target`; the last
/// positive entry if round-off puts `target` past the end.
fn pick(w: &[f64], target: f64) -> usize {
    let mut acc = 0.0;
    let mut last = 0;
    for (k, &x) in w.iter().enumerate() {
        if x > 0.0 {
            acc += x;
            last = k;
            if target < acc {
                return k;
            }
        }
    }
    last
}
