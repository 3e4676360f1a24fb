//! Rods and rigid clusters of rods.

use crate::{Rotation, Vec3};

/// A rod of zero thickness from `a` to `b`; its mass is its length.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rod {
    /// One end.
    pub a: Vec3,
    /// The other end.
    pub b: Vec3,
}

impl Rod {
    /// Length (= mass).
    pub fn length(&self) -> f64 {
        self.b.minus(self.a).norm2().sqrt()
    }
    /// Midpoint.
    pub fn centre(&self) -> Vec3 {
        self.a.plus(self.b).scale(0.5)
    }
}

/// Rods per block of a cluster's spatial index: clusters of at most this
/// many rods have no blocks, larger ones blocks of at most this many rods.
pub const BLOCK_RODS: usize = 16;

/// A run of consecutive rods of a cluster, `rods[start..end]` (`start` the
/// previous block's `end`), inside the sphere of centre `centre` and radius
/// `radius` (the cluster's own frame, rod lengths' units). A trial rotates
/// only the rods of blocks whose projected sphere can meet the other
/// cluster.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct Block {
    pub centre: Vec3,
    pub radius: f64,
    pub end: u32,
}

impl Block {
    /// The sphere around `rods` (centre of their ends' bounding box) ending at
    /// index `end`.
    fn around(rods: &[Rod], end: usize) -> Block {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in rods.iter().flat_map(|r| [r.a, r.b]) {
            for k in 0..3 {
                lo[k] = lo[k].min(p.0[k]);
                hi[k] = hi[k].max(p.0[k]);
            }
        }
        let centre = Vec3(std::array::from_fn(|k| 0.5 * (lo[k] + hi[k])));
        let radius = rods
            .iter()
            .flat_map(|r| [r.a, r.b])
            .map(|p| p.minus(centre).norm2())
            .fold(0.0, f64::max)
            .sqrt();
        Block {
            centre,
            radius,
            end: end as u32,
        }
    }
}

/// The largest |p − centre|² over the rod ends p: the exact maximum, with
/// the rods of a block scanned only if its sphere can reach beyond the
/// largest found so far (every block when there are none).
fn farthest_end2(rods: &[Rod], blocks: &[Block], centre: Vec3) -> f64 {
    let scan = |rods: &[Rod]| {
        rods.iter()
            .flat_map(|r| [r.a, r.b])
            .map(|p| p.minus(centre).norm2())
            .fold(0.0, f64::max)
    };
    if blocks.is_empty() {
        return scan(rods);
    }
    // every point of a block is at least |c − centre| − radius away
    let reach = |b: &Block| b.centre.minus(centre).norm2().sqrt();
    let mut best = blocks
        .iter()
        .map(|b| (reach(b) - b.radius).max(0.0))
        .fold(0.0, f64::max);
    best = best * best * (1.0 - 1e-9);
    let mut start = 0;
    for b in blocks {
        let end = b.end as usize;
        let upper = (reach(b) + b.radius) * (1.0 + 1e-9) + 1e-9;
        if upper * upper > best {
            best = best.max(scan(&rods[start..end]));
        }
        start = end;
    }
    best
}

/// Orders `rods` into spatially compact runs of at most [`BLOCK_RODS`] by
/// recursive median splits of the rod centres along the widest axis, and
/// returns the blocks (`offset` added to their ends).
fn build_blocks(rods: &mut [Rod], offset: usize, out: &mut Vec<Block>) {
    if rods.len() <= BLOCK_RODS {
        out.push(Block::around(rods, offset + rods.len()));
        return;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for c in rods.iter().map(Rod::centre) {
        for k in 0..3 {
            lo[k] = lo[k].min(c.0[k]);
            hi[k] = hi[k].max(c.0[k]);
        }
    }
    let axis = (0..3)
        .max_by(|&i, &j| (hi[i] - lo[i]).total_cmp(&(hi[j] - lo[j])))
        .unwrap();
    // a multiple of the block size, so that blocks stay full
    let half = rods.len().div_ceil(2 * BLOCK_RODS) * BLOCK_RODS;
    let key = |r: &Rod| r.a.0[axis] + r.b.0[axis];
    rods.select_nth_unstable_by(half, |p, q| key(p).total_cmp(&key(q)));
    let (left, right) = rods.split_at_mut(half);
    build_blocks(left, offset, out);
    build_blocks(right, offset + half, out);
}

/// A rigid cluster: rods, mass (total length), centre of mass, radius of
/// gyration and enclosing radius (paper §III and the particle issue), and a
/// spatial index of its rods for the collision trials.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cluster {
    /// The rods, in the cluster's own frame.
    pub rods: Vec<Rod>,
    /// Total length.
    pub mass: f64,
    /// Centre of mass.
    pub com: Vec3,
    /// Radius of gyration: R_g² = Σ L (|c − com|² + L²/12) / Σ L.
    pub rg: f64,
    /// Largest distance from the centre of mass to a rod end.
    pub r_enc: f64,
    /// Blocks of consecutive rods (empty for at most [`BLOCK_RODS`] rods).
    blocks: Vec<Block>,
    /// Total rod length, the weight of the centre of mass and R_g (equal to
    /// `mass` up to rounding for rods, three times it for rosettes).
    length: f64,
}

impl Cluster {
    /// A cluster of `rods` with its derived quantities; rods beyond
    /// [`BLOCK_RODS`] are reordered into spatially compact blocks (the centre
    /// of mass, R_g and r are computed in the given order first).
    pub fn new(rods: Vec<Rod>) -> Self {
        Self::with_blocks(rods, Vec::new())
    }

    /// [`Cluster::new`] with `blocks` of the rods as they come (their ends
    /// increasing, the last equal to the number of rods), kept unless they
    /// are more than twice as many as a fresh index would have, which is
    /// then built.
    pub(crate) fn with_blocks(rods: Vec<Rod>, blocks: Vec<Block>) -> Self {
        let mut c = Self::derived(rods);
        let n = c.rods.len();
        if n > BLOCK_RODS {
            c.blocks = blocks;
            if c.blocks.is_empty() || c.blocks.len() > 2 * n.div_ceil(BLOCK_RODS) + 2 {
                c.blocks.clear();
                build_blocks(&mut c.rods, 0, &mut c.blocks);
            }
            debug_assert_eq!(c.blocks.last().map(|b| b.end as usize), Some(n));
        }
        c
    }

    /// The blocks of the spatial index (empty for small clusters).
    pub(crate) fn blocks(&self) -> &[Block] {
        &self.blocks
    }

    fn derived(rods: Vec<Rod>) -> Self {
        let mass: f64 = rods.iter().map(Rod::length).sum();
        let com = rods
            .iter()
            .fold(Vec3::default(), |acc, r| {
                acc.plus(r.centre().scale(r.length()))
            })
            .scale(1.0 / mass);
        let rg2 = rods
            .iter()
            .map(|r| {
                let l = r.length();
                l * (r.centre().minus(com).norm2() + l * l / 12.0)
            })
            .sum::<f64>()
            / mass;
        let r_enc = rods
            .iter()
            .flat_map(|r| [r.a, r.b])
            .map(|p| p.minus(com).norm2())
            .fold(0.0, f64::max)
            .sqrt();
        Cluster {
            rods,
            mass,
            com,
            rg: rg2.sqrt(),
            r_enc,
            blocks: Vec::new(),
            length: mass,
        }
    }

    /// A cluster of `rods` whose mass is the exact `mass` of its monomers
    /// (integer rod lengths), not the sum of the rotated rods' lengths, which
    /// carries rounding; the centre of mass, R_g and r weigh the rods by
    /// their lengths as in [`Cluster::new`].
    pub fn with_mass(rods: Vec<Rod>, mass: f64) -> Self {
        Cluster {
            mass,
            ..Cluster::new(rods)
        }
    }

    /// A joined cluster from a [`crate::Contact`], with the exact `mass` of
    /// its monomers. The centre of mass and R_g follow from the parents'
    /// (weighted by rod length, the parallel-axis theorem:
    /// L R_g² = Σ_k L_k (R_g,k² + |c_k − c|²)), r_enc from the rod ends of
    /// the blocks that can hold the farthest one; the parents' blocks are
    /// kept (see [`Cluster::new`] for when they are rebuilt). The same
    /// cluster as [`Cluster::with_mass`] of the contact's rods, up to the
    /// rounding of the sums.
    pub fn from_contact(contact: crate::Contact, mass: f64) -> Self {
        let [pa, pb] = contact.parents;
        let length = pa.length + pb.length;
        let com = pa
            .com
            .scale(pa.length)
            .plus(pb.com.scale(pb.length))
            .scale(1.0 / length);
        let rg2 = (pa.length * (pa.rg * pa.rg + pa.com.minus(com).norm2())
            + pb.length * (pb.rg * pb.rg + pb.com.minus(com).norm2()))
            / length;
        let far2 = farthest_end2(&contact.rods, &contact.blocks, com);
        let mut c = Cluster {
            rods: contact.rods,
            mass,
            com,
            rg: rg2.sqrt(),
            r_enc: far2.sqrt(),
            blocks: Vec::new(),
            length,
        };
        let n = c.rods.len();
        if n > BLOCK_RODS {
            c.blocks = contact.blocks;
            if c.blocks.len() > 2 * n.div_ceil(BLOCK_RODS) + 2 {
                c.blocks.clear();
                build_blocks(&mut c.rods, 0, &mut c.blocks);
            }
        }
        c
    }

    /// Total rod length.
    pub(crate) fn length(&self) -> f64 {
        self.length
    }

    /// One rod of length `length` through the origin along the direction
    /// `rotation` gives to the z axis.
    pub fn rod(length: f64, rotation: &Rotation) -> Self {
        let half = rotation.apply(Vec3([0.0, 0.0, 0.5 * length]));
        Cluster::new(vec![Rod {
            a: half.scale(-1.0),
            b: half,
        }])
    }

    /// Fall speed v = m^α / R_g (paper eq. 4 with the radius ∝ R_g).
    pub fn fall_speed(&self, alpha: f64) -> f64 {
        self.mass.powf(alpha) / self.rg
    }

    /// The rods rotated by `rotation` about the centre of mass and moved so
    /// that the centre of mass is at `at`.
    pub fn placed(&self, rotation: &Rotation, at: Vec3) -> Vec<Rod> {
        let mut rods = Vec::with_capacity(self.rods.len());
        self.place_into(rotation, at, &mut rods);
        rods
    }

    /// [`Cluster::placed`] into a reused buffer (cleared first).
    pub fn place_into(&self, rotation: &Rotation, at: Vec3, out: &mut Vec<Rod>) {
        let place = |p: Vec3| rotation.apply(p.minus(self.com)).plus(at);
        out.clear();
        out.extend(self.rods.iter().map(|r| Rod {
            a: place(r.a),
            b: place(r.b),
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Clusters grown by trial joins keep blocks that cover their rods in
    /// order and whose spheres hold every rod end (to the rounding the
    /// trials allow for), through kept and rebuilt indices alike.
    #[test]
    fn blocks_cover_their_rods() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(4);
        let mut ws = crate::Workspace::default();
        let mut layer: Vec<Cluster> = (0..512)
            .map(|i| Cluster::rod(1.0 + (i % 2) as f64, &Rotation::random(&mut rng)))
            .collect();
        // and one cluster fed single rods, whose blocks are rebuilt often
        let mut fed = layer[0].clone();
        let mut checked = 0;
        while layer.len() > 1 {
            let mut next = Vec::new();
            for p in layer.chunks(2) {
                let joined = loop {
                    if let Some(c) = crate::trial_in(&p[0], &p[1], &mut rng, &mut ws) {
                        break Cluster::from_contact(c, p[0].mass + p[1].mass);
                    }
                };
                next.push(joined);
            }
            layer = next;
            for _ in 0..80 {
                let rod = Cluster::rod(2.0, &Rotation::random(&mut rng));
                if let Some(c) = crate::trial_in(&fed, &rod, &mut rng, &mut ws) {
                    fed = Cluster::from_contact(c, fed.mass + 2.0);
                }
            }
            for c in layer.iter().chain([&fed]) {
                let n = c.rods.len();
                if n <= BLOCK_RODS {
                    assert!(c.blocks().is_empty());
                    continue;
                }
                let mut start = 0;
                for b in c.blocks() {
                    assert!(b.end as usize > start && b.end as usize <= n);
                    for r in &c.rods[start..b.end as usize] {
                        for p in [r.a, r.b] {
                            let d = p.minus(b.centre).norm2().sqrt();
                            assert!(d <= b.radius * (1.0 + 1e-12) + 1e-12, "{d} > {}", b.radius);
                        }
                    }
                    start = b.end as usize;
                }
                assert_eq!(start, n);
                assert!(c.blocks().len() <= 2 * n.div_ceil(BLOCK_RODS) + 2);
                // the parallel-axis R_g and the block-bounded r_enc are those
                // of the rods
                let direct = Cluster::new(c.rods.clone());
                assert!((c.rg - direct.rg).abs() <= 1e-12 * direct.rg);
                assert!((c.r_enc - direct.r_enc).abs() <= 1e-12 * direct.r_enc);
                assert!(c.com.minus(direct.com).norm2().sqrt() <= 1e-12 * direct.r_enc);
                checked += 1;
            }
        }
        assert!(
            checked > 10 && fed.rods.len() > 100,
            "{checked}, {}",
            fed.rods.len()
        );
    }

    #[test]
    fn a_single_rod() {
        let c = Cluster::new(vec![Rod {
            a: Vec3([0.0; 3]),
            b: Vec3([2.0, 0.0, 0.0]),
        }]);
        assert_eq!(c.mass, 2.0);
        assert!((c.rg - (4.0f64 / 12.0).sqrt()).abs() < 1e-15);
        assert!((c.r_enc - 1.0).abs() < 1e-15);
    }
}
