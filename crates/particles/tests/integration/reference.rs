//! The particle model's quantities against values worked out by hand from
//! the paper's formulas, and the random rotations against the uniform
//! (Haar) distribution.
//!
//! * Radius of gyration, R_g² = Σ L (|c − com|² + L²/12) / Σ L, enclosing
//!   radius r (largest distance from the centre of mass to a rod end), fall
//!   speed v = m^α / R_g (paper eq. 4 with the radius ∝ R_g) and the
//!   close-approach rate Γ_ij = π (r_i + r_j)² |v_i − v_j| (paper eq. 1)
//!   for shapes whose geometry is known in closed form. The reference
//!   numbers were computed once with 25-digit arithmetic (mpmath) from the
//!   formulas in the comments; a Γ without its π, a speed with R_g², a
//!   radius of gyration without the L²/12 of each rod, all fail.
//! * A uniform rotation sends the z axis to a direction with cos θ uniform on
//!   [−1, 1] and azimuth uniform on [0, 2π), and turns the x axis about that
//!   direction by an angle uniform on [0, 2π), independent of it.
//!   Kolmogorov–Smirnov tests of all three (and of the turn in each
//!   hemisphere) on 10⁵ rotations; rotations that map the axes onto axes
//!   (or any finite set of rotations) fail them at once.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use smolsed_particles::{Cluster, FallSpeed, Monomer, Rod, Rotation, Simulation, Vec3};
use std::f64::consts::TAU;

const ALPHA: f64 = 0.55;
const REL: f64 = 1e-13;

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= REL * want.abs(),
        "{what}: {got:.17e} against the hand value {want:.17e}"
    );
}

fn rod(a: [f64; 3], b: [f64; 3]) -> Rod {
    Rod {
        a: Vec3(a),
        b: Vec3(b),
    }
}

/// A rod of length 2 along z through the origin: m = 2, R_g = 2/√12,
/// r = 1, v = 2^0.55 √3.
fn single() -> Cluster {
    Cluster::new(vec![rod([0.0, 0.0, -1.0], [0.0, 0.0, 1.0])])
}

/// Two parallel rods of length 2 a distance 1.5 apart: m = 4,
/// R_g² = 4/12 + 1.5²/4, r = √(2² + 1.5²)/2 = 1.25.
fn parallel() -> Cluster {
    Cluster::new(vec![
        rod([-0.75, 0.0, -1.0], [-0.75, 0.0, 1.0]),
        rod([0.75, 0.0, -1.0], [0.75, 0.0, 1.0]),
    ])
}

/// Two unit rods meeting at a right angle at the origin, along x and y:
/// m = 2, com = (¼, ¼, 0), R_g² = ½ Σ (|c − com|² + 1/12) = ⅛ + 1/12,
/// r = |(1, 0, 0) − com| = √0.625.
fn corner() -> Cluster {
    Cluster::new(vec![
        rod([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        rod([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ])
}

#[test]
fn geometry_and_fall_speed_of_known_shapes() {
    let s = single();
    close(s.mass, 2.0, "rod mass");
    close(s.rg, 0.57735026918962576451, "rod R_g = 2/√12");
    close(s.r_enc, 1.0, "rod r");
    close(
        FallSpeed::power_law(ALPHA).speed(s.mass, s.rg),
        2.5358708120126622462,
        "rod v = 2^α/R_g",
    );

    let p = parallel();
    close(p.mass, 4.0, "pair mass");
    close(p.rg, 0.94648472430004560182, "pair R_g");
    close(p.r_enc, 1.25, "pair r");
    close(
        FallSpeed::power_law(ALPHA).speed(p.mass, p.rg),
        2.2647453995179952129,
        "pair v",
    );

    let c = corner();
    close(c.mass, 2.0, "corner mass");
    for k in 0..2 {
        close(c.com.0[k], 0.25, "corner centre of mass");
    }
    close(c.rg, 0.45643546458763842788, "corner R_g");
    close(c.r_enc, 0.790569415042094833, "corner r");
    close(
        FallSpeed::power_law(ALPHA).speed(c.mass, c.rg),
        3.2076510471602758767,
        "corner v",
    );

    // a rosette of rod length 1: three crossing rods, total length 3,
    // R_g = 1/√12, r = ½, v = 3^0.55 √12
    let r = Monomer::Rosettes.cluster(1.0);
    close(r.mass, 3.0, "rosette mass");
    close(r.rg, 1.0 / 12f64.sqrt(), "rosette R_g");
    close(r.r_enc, 0.5, "rosette r");
    close(
        FallSpeed::power_law(ALPHA).speed(r.mass, r.rg),
        6.3388038512972271684,
        "rosette v",
    );
}

/// Γ = π (r_i + r_j)² |v_i − v_j| for the pairs of the three shapes:
/// rod–pair π 2.25² (2.53587 − 2.26475) = 4.3120633707296632122,
/// rod–corner π (1 + √0.625)² |2.53587 − 3.20765| = 6.7664272794412850329,
/// pair–corner π (1.25 + √0.625)² |2.26475 − 3.20765| = 12.334480298521548459.
#[test]
fn close_approach_rate_by_hand() {
    let sim = Simulation::from_clusters(
        vec![single(), parallel(), corner()],
        FallSpeed::power_law(ALPHA),
        3.0,
        Xoshiro256PlusPlus::seed_from_u64(1),
    );
    close(
        sim.gamma(&single(), &parallel()),
        4.3120633707296632122,
        "Γ rod–pair",
    );
    close(
        sim.gamma(&parallel(), &single()),
        4.3120633707296632122,
        "Γ pair–rod",
    );
    close(
        sim.gamma(&single(), &corner()),
        6.7664272794412850329,
        "Γ rod–corner",
    );
    close(
        sim.gamma(&parallel(), &corner()),
        12.334480298521548459,
        "Γ pair–corner",
    );
    assert_eq!(sim.gamma(&corner(), &corner()), 0.0);
}

/// The Kolmogorov–Smirnov distance of `x` from the uniform distribution
/// on [lo, hi].
fn ks_uniform(mut x: Vec<f64>, lo: f64, hi: f64) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len() as f64;
    x.iter()
        .enumerate()
        .map(|(i, &v)| {
            let f = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
            (f - i as f64 / n).abs().max((f - (i + 1) as f64 / n).abs())
        })
        .fold(0.0, f64::max)
}

/// KS critical value at significance 10⁻³ (Kolmogorov's limit 1.95/√n).
/// With 10⁵ samples it is 0.0062: a density of cos θ tilted to
/// (1 + ε cos θ)/2 moves the CDF by ε/8 and is detected for ε ≥ 0.05; a
/// finite set of rotations has a step of at least 1/24 in some CDF.
fn ks_limit(n: usize) -> f64 {
    1.95 / (n as f64).sqrt()
}

/// `(cos θ, φ, ψ)` of a rotation: the polar and azimuthal angles of the
/// image of z, and the angle of the image of x about it, measured from
/// e_θ towards e_φ of the spherical basis at that direction.
fn angles(r: &Rotation) -> (f64, f64, f64) {
    let z = r.apply(Vec3([0.0, 0.0, 1.0]));
    let x = r.apply(Vec3([1.0, 0.0, 0.0]));
    let [a, b, c] = z.0;
    let cos_t = c.clamp(-1.0, 1.0);
    let phi = b.atan2(a).rem_euclid(TAU);
    let sin_t = (1.0 - cos_t * cos_t).sqrt();
    let e_theta = Vec3([cos_t * phi.cos(), cos_t * phi.sin(), -sin_t]);
    let e_phi = Vec3([-phi.sin(), phi.cos(), 0.0]);
    let psi = x.dot(e_phi).atan2(x.dot(e_theta)).rem_euclid(TAU);
    (cos_t, phi, psi)
}

#[test]
fn random_rotations_are_uniform() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2004);
    let n = 100_000;
    let (mut cos_t, mut phi, mut psi) = (Vec::new(), Vec::new(), Vec::new());
    let (mut psi_up, mut psi_down) = (Vec::new(), Vec::new());
    for _ in 0..n {
        let r = Rotation::random(&mut rng);
        let (c, f, p) = angles(&r);
        // a rotation keeps lengths and angles
        let (x, y) = (
            r.apply(Vec3([1.0, 0.0, 0.0])),
            r.apply(Vec3([0.0, 1.0, 0.0])),
        );
        assert!((x.norm2() - 1.0).abs() < 1e-12 && x.dot(y).abs() < 1e-12);
        cos_t.push(c);
        phi.push(f);
        psi.push(p);
        if c > 0.0 {
            psi_up.push(p);
        } else {
            psi_down.push(p);
        }
    }
    for (what, x, lo, hi) in [
        ("cos θ of the axis", cos_t, -1.0, 1.0),
        ("azimuth of the axis", phi, 0.0, TAU),
        ("angle about the axis", psi, 0.0, TAU),
        ("angle about the axis, upper hemisphere", psi_up, 0.0, TAU),
        ("angle about the axis, lower hemisphere", psi_down, 0.0, TAU),
    ] {
        let m = x.len();
        let d = ks_uniform(x, lo, hi);
        eprintln!("{what}: KS distance {d:.4} (limit {:.4})", ks_limit(m));
        assert!(
            d < ks_limit(m),
            "{what}: KS distance {d:.4} ≥ {:.4}",
            ks_limit(m)
        );
    }
}

/// The test has the power it claims: rotations that map the axes onto
/// axes send z to one of the six axis directions, so cos θ takes only the
/// values −1, 0, 1 (with probabilities ⅙, ⅔, ⅙); the KS distance of that
/// from uniform is ⅓, fifty times the limit.
#[test]
fn the_uniformity_test_rejects_axis_directions() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let n = 100_000;
    let cos_t: Vec<f64> = (0..n)
        .map(|_| [-1.0, 0.0, 0.0, 0.0, 0.0, 1.0][rand::RngExt::random_range(&mut rng, 0..6)])
        .collect();
    let d = ks_uniform(cos_t, -1.0, 1.0);
    assert!(d > 0.3 && d > 10.0 * ks_limit(n), "KS distance {d}");
    // the identity leaves z in place
    assert!((angles(&Rotation::identity()).0 - 1.0).abs() < 1e-15);
}

/// `Cluster::with_mass` keeps the exact monomer mass it is given, not the
/// sum of the rods' lengths (two rods of length √2 and √3 here, mass 3 by
/// construction), while R_g and r come from the rods as in `Cluster::new`.
#[test]
fn with_mass_keeps_the_given_mass() {
    let rods = vec![
        smolsed_particles::Rod {
            a: Vec3([0.0, 0.0, 0.0]),
            b: Vec3([1.0, 1.0, 0.0]),
        },
        smolsed_particles::Rod {
            a: Vec3([0.0, 0.0, 1.0]),
            b: Vec3([1.0, 1.0, 2.0]),
        },
    ];
    let plain = Cluster::new(rods.clone());
    assert!((plain.mass - (2f64.sqrt() + 3f64.sqrt())).abs() < 1e-15);
    let exact = Cluster::with_mass(rods, 3.0);
    assert_eq!(exact.mass, 3.0);
    assert_eq!(
        (exact.rg, exact.r_enc, exact.com),
        (plain.rg, plain.r_enc, plain.com)
    );
}
