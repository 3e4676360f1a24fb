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

/// A rigid cluster: rods, mass (total length), centre of mass, radius of
/// gyration and enclosing radius (paper §III and the particle issue).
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
}

impl Cluster {
    /// A cluster of `rods` with its derived quantities.
    pub fn new(rods: Vec<Rod>) -> Self {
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
