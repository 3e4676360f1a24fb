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
//! Σ_{i<j∈a} (r_i + r_j)² = (n_a − 1) S2_a + (S1_a² − S2_a) (a = b),
//!
//! with n the count, S1 = Σ r and S2 = Σ r² of a class (in the same class,
//! the draws of the cross term that pick one member twice are redrawn, and
//! the uniform partner of the first term is redrawn until it differs).
//! A class pair is drawn ∝ D_ab P_ab from a small table, one of the three
//! terms ∝ its weight, and the members by r², by r or uniformly, so a pair is
//! proposed at rate M_ij exactly; it is accepted with probability
//! |v_i − v_j| / D_ab = Γ_ij / M_ij.
//!
//! A class keeps its members in radius bins a factor √2 wide, each with its
//! count, Σ r, Σ r² and a bound r⁺ on its radii: a member ∝ r is a bin drawn
//! ∝ its Σ r and a uniform member of it accepted with probability r / r⁺
//! (∝ r² likewise, with r² / r⁺²), which accepts at least 1/√2 (1/2) of the
//! draws and touches one member, not a tree.
//!
//! The bounds v⁻, v⁺ and r⁺ only widen when a cluster enters and are reset
//! to the members' extremes when the sums are recomputed, so they always
//! bound what is present. Incremental sums drift by round-off; a bin's sums
//! are recomputed after as many updates as it has members (plus a
//! constant), and the class table is recomputed from the classes every
//! [`TABLE_RESYNC`] refreshes, so every sum carries at most the rounding of a
//! bounded number of updates.

use rand::RngExt;

/// Width of a speed class in ln v: a class spans a factor e^{1/32} ≈ 1.032
/// in fall speed.
pub const CLASS_WIDTH: f64 = 1.0 / 32.0;

/// Width of a radius bin in log₂ r: a bin spans a factor √2 in enclosing
/// radius.
pub const RADIUS_BIN_WIDTH: f64 = 0.5;

/// Class refreshes between two recomputations of the whole class table.
pub const TABLE_RESYNC: u64 = 4096;

/// Updates of a radius bin (a class) beyond its member count after which
/// its sums (its speed bounds) are recomputed.
const SUM_SLACK: usize = 64;

/// A live cluster in a class: its slot, enclosing radius r and speed v.
#[derive(Debug, Clone, Copy, Default, serde::Serialize, serde::Deserialize)]
struct Member {
    slot: u32,
    r: f64,
    v: f64,
}

/// Where a slot's cluster is: its class (relative to the first, `u32::MAX`
/// for an empty slot), its radius bin (position in the class) and its
/// position in the bin; one record per slot, so that finding a cluster
/// costs one memory access.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
struct Place {
    class: u32,
    bin: u32,
    pos: u32,
}

impl Place {
    const NONE: Place = Place {
        class: u32::MAX,
        bin: 0,
        pos: 0,
    };
}

/// The members of a class whose radii fall in one bin.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
struct RadiusBin {
    /// Bin index, ⌊log₂ r / [`RADIUS_BIN_WIDTH`]⌋.
    index: i32,
    members: Vec<Member>,
    /// Σ r and Σ r² of the members.
    s1: f64,
    s2: f64,
    /// Upper bound on the members' radii.
    r_max: f64,
    /// Updates since the sums were last recomputed.
    updates: usize,
}

impl RadiusBin {
    fn n(&self) -> f64 {
        self.members.len() as f64
    }

    /// Recomputes the sums and the bound from the members.
    fn recompute(&mut self) {
        let (mut s1, mut s2, mut r_max) = (0.0, 0.0, 0.0f64);
        for m in &self.members {
            s1 += m.r;
            s2 += m.r * m.r;
            r_max = r_max.max(m.r);
        }
        (self.s1, self.s2, self.r_max, self.updates) = (s1, s2, r_max, 0);
    }
}

/// The clusters of one speed class, in radius bins.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Class {
    bins: Vec<RadiusBin>,
    /// Number of members, Σ r and Σ r² over the bins.
    n: usize,
    s1: f64,
    s2: f64,
    /// Lower and upper bounds on the members' speeds.
    v_lo: f64,
    v_hi: f64,
    /// Updates since the speed bounds were last reset.
    updates: usize,
}

impl Default for Class {
    fn default() -> Self {
        Class {
            bins: Vec::new(),
            n: 0,
            s1: 0.0,
            s2: 0.0,
            v_lo: f64::INFINITY,
            v_hi: f64::NEG_INFINITY,
            updates: 0,
        }
    }
}

impl Class {
    fn n(&self) -> f64 {
        self.n as f64
    }

    /// Re-adds the bins' sums; after as many updates as members (plus a
    /// constant) resets the speed bounds to the members' extremes.
    fn total(&mut self) {
        let (mut n, mut s1, mut s2) = (0, 0.0, 0.0);
        for b in &self.bins {
            n += b.members.len();
            s1 += b.s1;
            s2 += b.s2;
        }
        (self.n, self.s1, self.s2) = (n, s1, s2);
        self.updates += 1;
        if n == 0 || self.updates > n + SUM_SLACK {
            let speeds = self.bins.iter().flat_map(|b| b.members.iter().map(|m| m.v));
            (self.v_lo, self.v_hi) = speeds
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(v), h.max(v))
                });
            self.updates = 0;
        }
    }

    /// A member drawn ∝ r (`power` 1), ∝ r² (`power` 2) or uniformly
    /// (`power` 0): a bin ∝ its Σ r, Σ r² or count, then a uniform member of
    /// it accepted with probability (r / r⁺)^power.
    fn draw(&self, power: i32, rng: &mut impl rand::Rng) -> Member {
        let bin = self.bin(power, rng);
        let bound = bin.r_max.powi(power);
        loop {
            let m = bin.members[stable_index(bin.members.len(), rng)];
            if power == 0 || rng.random::<f64>() * bound < m.r.powi(power) {
                return m;
            }
        }
    }

    /// A radius bin drawn ∝ its count (`power` 0), Σ r (1) or Σ r² (2).
    fn bin(&self, power: i32, rng: &mut impl rand::Rng) -> &RadiusBin {
        let weight = |b: &RadiusBin| match power {
            0 => b.n(),
            1 => b.s1,
            _ => b.s2,
        };
        let total = match power {
            0 => self.n(),
            1 => self.s1,
            _ => self.s2,
        };
        let target = rng.random::<f64>() * total;
        let (mut acc, mut pick) = (0.0, None);
        for (k, b) in self.bins.iter().enumerate() {
            if b.members.is_empty() {
                continue;
            }
            acc += weight(b);
            pick = Some(k);
            if target < acc {
                break;
            }
        }
        &self.bins[pick.expect("a member to draw")]
    }
}

/// A uniform index below `len`: the top bits of one draw over the power of
/// two at or above `len`, drawn again while at or past `len` (at least half
/// the draws are kept). A member leaving a bin changes only the draws that
/// land on it or on the last member (which takes its place), so a proposal
/// drawn again with the same numbers after a join elsewhere in the bin
/// mostly finds the same member (a multiply-and-shift index over `len`
/// itself would move one place for about half of them).
fn stable_index(len: usize, rng: &mut impl rand::Rng) -> usize {
    let span = len.next_power_of_two() as u128;
    loop {
        let k = ((rng.random::<u64>() as u128 * span) >> 64) as usize;
        if k < len {
            return k;
        }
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
    /// Per slot: class (relative to `first`, `u32::MAX` for an empty
    /// slot), radius bin (position in the class) and position in the bin.
    place: Vec<Place>,
    /// Classes changed since the last refresh of the table.
    dirty: Vec<u32>,
    refreshes: u64,
    /// Σ of `rows` as of the last refresh.
    total: f64,
}

/// A proposal: the two members (`None` only when no pair can approach); the
/// total majorant weight Σ D_ab P_ab (rate × V/π); and D of the pair's
/// classes.
pub(crate) struct Proposal {
    pub pair: Option<((usize, f64), (usize, f64))>,
    pub total: f64,
    pub bound: f64,
}

fn class_index(v: f64) -> i64 {
    (v.ln() / CLASS_WIDTH).floor() as i64
}

fn radius_index(r: f64) -> i32 {
    (r.log2() / RADIUS_BIN_WIDTH).floor() as i32
}

/// Bytes the speed classes hold per live cluster (its member record) and per
/// slot (its place record).
pub(crate) const BYTES_PER_MEMBER: usize = std::mem::size_of::<Member>();
pub(crate) const BYTES_PER_SLOT: usize = std::mem::size_of::<Place>();

impl SpeedClasses {
    /// Room for `slots` slots, all empty.
    pub fn new(slots: usize) -> Self {
        SpeedClasses {
            place: vec![Place::NONE; slots],
            ..SpeedClasses::default()
        }
    }

    /// The speed of every live cluster.
    pub fn speeds(&self) -> impl Iterator<Item = f64> + '_ {
        self.classes
            .iter()
            .flat_map(|c| c.bins.iter().flat_map(|b| b.members.iter().map(|m| m.v)))
    }

    /// Puts slot `i` with radius `r` and speed `v` into its class.
    pub fn insert(&mut self, i: usize, r: f64, v: f64) {
        assert!(v > 0.0 && v.is_finite(), "fall speed {v} of slot {i}");
        assert!(r > 0.0 && r.is_finite(), "enclosing radius {r} of slot {i}");
        assert_eq!(
            self.place[i].class,
            u32::MAX,
            "slot {i} is already in a class"
        );
        let k = class_index(v);
        if self.classes.is_empty() {
            self.first = k;
        }
        if k < self.first {
            let extra = (self.first - k) as usize;
            self.classes
                .splice(0..0, (0..extra).map(|_| Class::default()));
            self.first = k;
            for p in self.place.iter_mut().filter(|p| p.class != u32::MAX) {
                p.class += extra as u32;
            }
            self.resize_table();
        }
        let c = (k - self.first) as usize;
        if c >= self.classes.len() {
            self.classes.resize_with(c + 1, Class::default);
            self.resize_table();
        }
        let class = &mut self.classes[c];
        let index = radius_index(r);
        let b = match class.bins.binary_search_by_key(&index, |b| b.index) {
            Ok(b) => b,
            Err(b) => {
                class.bins.insert(
                    b,
                    RadiusBin {
                        index,
                        ..RadiusBin::default()
                    },
                );
                // the bins above moved up by one
                for bin in &class.bins[b + 1..] {
                    for m in &bin.members {
                        self.place[m.slot as usize].bin += 1;
                    }
                }
                b
            }
        };
        let bin = &mut class.bins[b];
        self.place[i] = Place {
            class: c as u32,
            bin: b as u32,
            pos: bin.members.len() as u32,
        };
        bin.members.push(Member {
            slot: i as u32,
            r,
            v,
        });
        bin.s1 += r;
        bin.s2 += r * r;
        bin.r_max = bin.r_max.max(r);
        bin.updates += 1;
        class.v_lo = class.v_lo.min(v);
        class.v_hi = class.v_hi.max(v);
        self.touch(c, b);
    }

    /// Takes slot `i` out of its class.
    pub fn remove(&mut self, i: usize) {
        let place = self.place[i];
        assert_ne!(place.class, u32::MAX, "slot {i} is in no class");
        let (c, b, p) = (place.class as usize, place.bin as usize, place.pos as usize);
        let bin = &mut self.classes[c].bins[b];
        let m = bin.members.swap_remove(p);
        if let Some(moved) = bin.members.get(p) {
            self.place[moved.slot as usize].pos = p as u32;
        }
        bin.s1 -= m.r;
        bin.s2 -= m.r * m.r;
        bin.updates += 1;
        if bin.members.capacity() > 64 && bin.members.len() < bin.members.capacity() / 2 {
            bin.members.shrink_to_fit();
        }
        self.place[i] = Place::NONE;
        self.touch(c, b);
    }

    /// Recomputes what drifted too far, re-adds the class's sums and marks
    /// it for the table.
    fn touch(&mut self, c: usize, b: usize) {
        let class = &mut self.classes[c];
        let bin = &mut class.bins[b];
        if bin.members.is_empty() || bin.updates > bin.members.len() + SUM_SLACK {
            bin.recompute();
        }
        class.total();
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
        self.total = self.rows.iter().sum();
    }

    /// D_ab P_ab of the class pair a ≤ b.
    fn weight(&self, a: usize, b: usize) -> f64 {
        let (ca, cb) = (&self.classes[a], &self.classes[b]);
        if a == b {
            if ca.n < 2 {
                return 0.0;
            }
            let p = (ca.n() - 1.0) * ca.s2 + (ca.s1 * ca.s1 - ca.s2).max(0.0);
            (ca.v_hi - ca.v_lo) * p
        } else {
            if ca.n == 0 || cb.n == 0 {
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

    /// Brings the table up to date with the classes changed since the
    /// last refresh (a no-op when none changed); [`SpeedClasses::propose`]
    /// draws from the table as of the last refresh.
    pub fn refresh(&mut self) {
        if self.dirty.is_empty() {
            return;
        }
        self.refresh_dirty();
        self.total = self.rows.iter().sum();
    }

    /// Refreshes the table and gives back the room the radius bins grew
    /// into while they were filled (after the initial inserts).
    pub fn settle(&mut self) {
        self.refresh();
        for b in self.classes.iter_mut().flat_map(|c| c.bins.iter_mut()) {
            b.members.shrink_to_fit();
        }
    }

    /// Whether the table holds every change of the classes.
    pub fn is_fresh(&self) -> bool {
        self.dirty.is_empty()
    }

    fn refresh_dirty(&mut self) {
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
    /// members ∝ (r_i + r_j)². `total` is 0 when no pair can approach. The
    /// table must be fresh ([`SpeedClasses::refresh`]).
    pub fn propose(&self, rng: &mut impl rand::Rng) -> Proposal {
        debug_assert!(self.is_fresh(), "a proposal from a stale class table");
        let total = self.total;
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
        let (p, q, bound) = if a != b {
            let t1 = cb.n() * ca.s2;
            let t2 = 2.0 * ca.s1 * cb.s1;
            let t3 = ca.n() * cb.s2;
            let u = rng.random::<f64>() * (t1 + t2 + t3);
            let (p, q) = if u < t1 {
                (ca.draw(2, rng), cb.draw(0, rng))
            } else if u < t1 + t2 {
                (ca.draw(1, rng), cb.draw(1, rng))
            } else {
                (ca.draw(0, rng), cb.draw(2, rng))
            };
            (p, q, cb.v_hi - ca.v_lo)
        } else {
            let ta = (ca.n() - 1.0) * ca.s2;
            let tb = (ca.s1 * ca.s1 - ca.s2).max(0.0);
            let u = rng.random::<f64>() * (ta + tb);
            let (p, q) = if u < ta {
                // i ∝ r², j uniform among the other n − 1 (redrawn)
                let p = ca.draw(2, rng);
                loop {
                    let q = ca.draw(0, rng);
                    if q.slot != p.slot {
                        break (p, q);
                    }
                }
            } else {
                // i, j ∝ r each, redrawn until distinct: ∝ r_i r_j, i ≠ j
                loop {
                    let (p, q) = (ca.draw(1, rng), ca.draw(1, rng));
                    if p.slot != q.slot {
                        break (p, q);
                    }
                }
            };
            (p, q, ca.v_hi - ca.v_lo)
        };
        Proposal {
            pair: Some(((p.slot as usize, p.v), (q.slot as usize, q.v))),
            total,
            bound,
        }
    }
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

#[cfg(test)]
mod tests {
    use super::SpeedClasses;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// Within one speed class the majorant draws a pair ∝ (r_i + r_j)², as the
    /// mixture of "i ∝ r², j uniform among the others" (weight (n − 1) Σr²) and
    /// "i, j ∝ r each" (weight (Σr)² − Σr²): three members of radii 1, 2, 3 in
    /// one class give the pairs {1,2}, {1,3}, {2,3} with 9/50, 16/50, 25/50 of
    /// 3·10⁵ proposals (each within 5 standard errors, ±0.0045; measured
    /// |z| ≤ 2.5).
    #[test]
    fn pairs_within_a_speed_class_come_with_the_weight_of_their_radii() {
        let mut classes = SpeedClasses::new(3);
        for (i, r) in [1.0, 2.0, 3.0].into_iter().enumerate() {
            classes.insert(i, r, 1.0 + 0.001 * i as f64);
        }
        classes.refresh();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        let draws = 300_000;
        let mut counts = [0usize; 3];
        for _ in 0..draws {
            let p = classes.propose(&mut rng);
            let ((a, _), (b, _)) = p.pair.expect("a pair");
            let pair = (a.min(b), a.max(b));
            counts[match pair {
                (0, 1) => 0,
                (0, 2) => 1,
                (1, 2) => 2,
                other => panic!("{other:?}"),
            }] += 1;
        }
        for (k, want) in [9.0 / 50.0, 16.0 / 50.0, 25.0 / 50.0]
            .into_iter()
            .enumerate()
        {
            let got = counts[k] as f64 / draws as f64;
            let se = (want * (1.0 - want) / draws as f64).sqrt();
            assert!(
                (got - want).abs() < 5.0 * se,
                "pair {k}: {got} against {want} ± {se}"
            );
        }
    }
}
