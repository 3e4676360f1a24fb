//! Exact hit probabilities for one random trajectory between two single
//! rods with the enclosing radius (half the length): 1/8 for equal lengths,
//! 1/9 for lengths 1 and 2 (particle issue).

use rand::SeedableRng;
use smolsed_particles::{Cluster, Rotation, trial};

fn hit_fraction(l1: f64, l2: f64, trials: usize, seed: u64) -> f64 {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let id = Rotation::random(&mut rng);
    let (a, b) = (Cluster::rod(l1, &id), Cluster::rod(l2, &id));
    let hits = (0..trials)
        .filter(|_| trial(&a, &b, &mut rng).is_some())
        .count();
    hits as f64 / trials as f64
}

#[test]
fn single_rod_hit_probabilities() {
    let n = 200_000;
    for (l1, l2, p) in [
        (1.0, 1.0, 1.0 / 8.0),
        (2.0, 2.0, 1.0 / 8.0),
        (1.0, 2.0, 1.0 / 9.0),
    ] {
        let f = hit_fraction(l1, l2, n, 11);
        let se = (p * (1.0 - p) / n as f64).sqrt();
        assert!(
            (f - p).abs() < 3.0 * se,
            "lengths {l1}, {l2}: {f} vs {p} (3 SE = {})",
            3.0 * se
        );
    }
}

#[test]
fn a_hit_puts_the_rods_in_contact_without_overlap() {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
    let id = Rotation::random(&mut rng);
    let (a, b) = (Cluster::rod(1.0, &id), Cluster::rod(2.0, &id));
    let mut hits = 0;
    for _ in 0..20_000 {
        if let Some(c) = trial(&a, &b, &mut rng) {
            hits += 1;
            let (p, q) = (c.rods[c.touching.0], c.rods[c.touching.1]);
            // closest distance between the two segments is zero
            let d = segment_distance(&p, &q);
            assert!(d < 1e-9, "touching rods are {d} apart");
            let joined = Cluster::new(c.rods.clone());
            assert!((joined.mass - 3.0).abs() < 1e-12);
        }
    }
    assert!(hits > 1000);
}

/// Distance between two segments: minimise over the first segment's
/// parameter by golden-section search, the inner minimum being analytic
/// (the distance is convex in that parameter).
fn segment_distance(p: &smolsed_particles::Rod, q: &smolsed_particles::Rod) -> f64 {
    let at = |r: &smolsed_particles::Rod, t: f64| r.a.plus(r.b.minus(r.a).scale(t));
    let dist = |s: f64| {
        let x = at(p, s);
        let d = q.b.minus(q.a);
        let t = (x.minus(q.a).dot(d) / d.norm2()).clamp(0.0, 1.0);
        x.minus(at(q, t)).norm2().sqrt()
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (m1, m2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if dist(m1) < dist(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    dist(0.5 * (lo + hi))
}

/// After a join no other pair of rods has passed through each other: at
/// every crossing of projected rods, the rod of the falling cluster is still
/// at or above the rod of the other. And the joined cluster's R_g obeys the
/// parallel-axis rule for its two parents.
#[test]
fn joins_are_first_contacts_and_radii_compose() {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(21);
    // two small random clusters of 6 and 9 rods
    let make = |k: usize, rng: &mut rand_xoshiro::Xoshiro256PlusPlus| {
        let mut c = Cluster::rod(1.0, &Rotation::random(rng));
        while c.rods().len() < k {
            let other = Cluster::rod(2.0, &Rotation::random(rng));
            if let Some(contact) = trial(&c, &other, rng) {
                c = Cluster::new(contact.rods);
            }
        }
        c
    };
    let (a, b) = (make(6, &mut rng), make(9, &mut rng));
    let mut joins = 0;
    for _ in 0..2000 {
        let Some(contact) = trial(&a, &b, &mut rng) else {
            continue;
        };
        joins += 1;
        let (ra, rb) = contact.rods.split_at(a.rods().len());
        for p in ra {
            for q in rb {
                if let Some((s, u)) = crossing_xy(p, q) {
                    let za = p.a.0[2] + s * (p.b.0[2] - p.a.0[2]);
                    let zb = q.a.0[2] + u * (q.b.0[2] - q.a.0[2]);
                    assert!(
                        zb - za >= -1e-9,
                        "rods pass through each other by {}",
                        za - zb
                    );
                }
            }
        }
        let (ca, cb) = (Cluster::new(ra.to_vec()), Cluster::new(rb.to_vec()));
        let joined = Cluster::new(contact.rods.clone());
        let m = ca.mass + cb.mass;
        let pa = ca.mass * (ca.rg * ca.rg + ca.com.minus(joined.com).norm2());
        let pb = cb.mass * (cb.rg * cb.rg + cb.com.minus(joined.com).norm2());
        assert!(((pa + pb) / m - joined.rg * joined.rg).abs() < 1e-9 * joined.rg * joined.rg);
        assert!(
            (ca.rg - a.rg).abs() < 1e-9 && (cb.rg - b.rg).abs() < 1e-9,
            "rigid motion keeps R_g"
        );
    }
    assert!(joins > 100);
}

fn crossing_xy(p: &smolsed_particles::Rod, q: &smolsed_particles::Rod) -> Option<(f64, f64)> {
    let (ax, ay) = (p.a.0[0], p.a.0[1]);
    let (dx, dy) = (p.b.0[0] - ax, p.b.0[1] - ay);
    let (ex, ey) = (q.b.0[0] - q.a.0[0], q.b.0[1] - q.a.0[1]);
    let den = dx * ey - dy * ex;
    if den == 0.0 {
        return None;
    }
    let (fx, fy) = (q.a.0[0] - ax, q.a.0[1] - ay);
    let s = (fx * ey - fy * ex) / den;
    let u = (fx * dy - fy * dx) / den;
    ((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&u)).then_some((s, u))
}
