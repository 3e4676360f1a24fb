//! One close-approach trajectory between two clusters (paper §III).

use crate::{Cluster, Rod, Rotation, Vec3};
use rand::RngExt;

/// Where and how two clusters touch.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Rods of both clusters in a common frame after the join (cluster `a`
    /// with its centre of mass at the origin, `b` moved down to touch it).
    pub rods: Vec<Rod>,
    /// Index in `rods` of the touching rod of `a` and of `b`.
    pub touching: (usize, usize),
}

/// Where the xy projections of two segments cross: the parameters along
/// each (`None` if they do not cross).
fn crossing(p: &Rod, q: &Rod) -> Option<(f64, f64)> {
    let (ax, ay) = (p.a.0[0], p.a.0[1]);
    let (dx, dy) = (p.b.0[0] - ax, p.b.0[1] - ay);
    let (bx, by) = (q.a.0[0], q.a.0[1]);
    let (ex, ey) = (q.b.0[0] - bx, q.b.0[1] - by);
    let den = dx * ey - dy * ex;
    if den == 0.0 {
        return None;
    }
    let (fx, fy) = (bx - ax, by - ay);
    let s = (fx * ey - fy * ex) / den;
    let u = (fx * dy - fy * dx) / den;
    ((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&u)).then_some((s, u))
}

/// One trajectory: both clusters get uniformly random orientations, `b`
/// starts far above `a` (falling along −z relative to it) with its centre
/// offset uniformly in the disc of radius `r_a + r_b`. They collide iff a
/// projected rod of one crosses a projected rod of the other; the contact
/// is the crossing `b` reaches first (the smallest vertical gap).
pub fn trial(a: &Cluster, b: &Cluster, rng: &mut impl rand::Rng) -> Option<Contact> {
    let ra = Rotation::random(rng);
    let rb = Rotation::random(rng);
    let radius = a.r_enc + b.r_enc;
    let (rho, phi) = (
        radius * rng.random::<f64>().sqrt(),
        std::f64::consts::TAU * rng.random::<f64>(),
    );
    let rods_a = a.placed(&ra, Vec3([0.0; 3]));
    // far above: every rod of b is higher than every rod of a
    let lift = 2.0 * radius + 1.0;
    let rods_b = b.placed(&rb, Vec3([rho * phi.cos(), rho * phi.sin(), lift]));
    let mut best: Option<(f64, usize, usize)> = None;
    for (i, p) in rods_a.iter().enumerate() {
        for (j, q) in rods_b.iter().enumerate() {
            if let Some((s, u)) = crossing(p, q) {
                let za = p.a.0[2] + s * (p.b.0[2] - p.a.0[2]);
                let zb = q.a.0[2] + u * (q.b.0[2] - q.a.0[2]);
                let gap = zb - za;
                if best.is_none_or(|(g, _, _)| gap < g) {
                    best = Some((gap, i, j));
                }
            }
        }
    }
    let (gap, i, j) = best?;
    let drop = Vec3([0.0, 0.0, -gap]);
    let n = rods_a.len();
    let mut rods = rods_a;
    rods.extend(rods_b.into_iter().map(|r| Rod {
        a: r.a.plus(drop),
        b: r.b.plus(drop),
    }));
    Some(Contact {
        rods,
        touching: (i, n + j),
    })
}
