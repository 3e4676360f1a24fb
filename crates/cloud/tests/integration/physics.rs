//! The air, the crystals and the map against independent values: tabulated
//! air properties, measured fall speeds of water drops (spheres), the
//! force balance of a falling body, geometry by hand, and the physical
//! kernels written in SI against the model's kernels times their units.

use smolsed_cloud::{
    Air, AirInputs, Body, CloudError, CloudProblem, Crystal, Frame, GRAVITY, Habit, ICE_DENSITY,
    ROD_DIAMETER_PER_RG, best_number, dry_air_density, sutherland_viscosity, terminal_speed,
};
use smolsed_kernel::{CrossoverKernel, DragCurve, FallSpeed, Kernel};
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// U.S. Standard Atmosphere 1976 sea level (ρ = 1.2250 kg m⁻³ at
/// 101325 Pa and 288.15 K, η = 1.7894e-5 Pa s), and the measured viscosity
/// of air of Incropera & DeWitt's Table A.4 (132.5, 159.6, 184.6 × 10⁻⁷
/// Pa s at 200, 250, 300 K). Measured: density 1.0e-5 (the table's R is
/// 287.053; its 5 digits allow 4e-5), standard viscosity 1.1e-5, the
/// measurements 2.7e-3 at most (Sutherland's law against experiment).
#[test]
fn air_against_tables() {
    assert!(rel(dry_air_density(288.15, 101325.0), 1.2250) < 4e-5);

    assert!(rel(sutherland_viscosity(288.15), 1.7894e-5) < 5e-5);
    let mut worst = 0.0f64;
    for (t, eta) in [(200.0, 132.5e-7), (250.0, 159.6e-7), (300.0, 184.6e-7)] {
        worst = worst.max(rel(sutherland_viscosity(t), eta));
    }
    assert!(
        worst < 6e-3,
        "Sutherland against measured viscosity: {worst:.2e}"
    );
    let a = Air::at(228.15, 30000.0).unwrap();
    assert_eq!(a.density, 30000.0 / (287.05 * 228.15));
    assert_eq!(a.kinematic_viscosity(), a.viscosity / a.density);
}

#[test]
fn air_inputs_given_missing_and_refused() {
    let given = Air::new(AirInputs {
        density: Some(0.5),
        viscosity: Some(1.5e-5),
        ..AirInputs::default()
    })
    .unwrap();
    assert_eq!((given.density, given.viscosity), (0.5, 1.5e-5));
    let mixed = Air::new(AirInputs {
        temperature: Some(230.0),
        density: Some(0.4),
        ..AirInputs::default()
    })
    .unwrap();
    assert_eq!(mixed.viscosity, sutherland_viscosity(230.0));
    let missing = Air::new(AirInputs {
        temperature: Some(230.0),
        ..AirInputs::default()
    });
    assert!(matches!(
        missing,
        Err(CloudError::Missing {
            quantity: "air density",
            ..
        })
    ));
    for (t, p) in [
        (100.0, 3e4),
        (f64::NAN, 3e4),
        (230.0, -1.0),
        (230.0, 0.0),
        (230.0, 2e5),
    ] {
        assert!(Air::at(t, p).is_err(), "({t}, {p}) accepted");
    }
    let e = Air::at(400.0, 3e4).unwrap_err().to_string();
    assert_eq!(
        e,
        "temperature 400 K is out of range: it must be between 150 K and 300 K"
    );
}

/// Water drops of 0.1–1 mm are near spheres: their measured terminal
/// speeds in air at 1013 hPa and 20 °C (Gunn & Kinzer 1949, J. Meteor. 6,
/// 243: 27, 72, 117, 162, 206, 247, 327, 403 cm s⁻¹ at D = 0.1, 0.2, …,
/// 0.6, 0.8, 1.0 mm) against Abraham's sphere curve with A_r = 1 (Re from
/// 1.5 to 260), buoyancy included by hand. Measured: 14% at D = 0.1 mm
/// (Re 1.5, where the curve's √Re correction overstates the drag: C_D 7%
/// above the measured sphere's), 5.9% at 0.2 mm, 3.4% at most from 0.3 mm
/// (Re 23) on.
#[test]
fn sphere_speeds_against_measured_drops() {
    let air = Air::at(293.15, 101325.0).unwrap();
    let (mut small, mut large) = (0.0f64, 0.0f64);
    for (d_mm, v_cm) in [
        (0.1, 27.0),
        (0.2, 72.0),
        (0.3, 117.0),
        (0.4, 162.0),
        (0.5, 206.0),
        (0.6, 247.0),
        (0.8, 327.0),
        (1.0, 403.0),
    ] {
        let d = d_mm * 1e-3;
        let body = Body {
            mass: (998.2 - air.density) * PI * d * d * d / 6.0,
            max_dimension: d,
            area_ratio: 1.0,
        };
        let v = terminal_speed(&air, DragCurve::Boehm, &body);
        let e = rel(v, v_cm / 100.0);
        if d_mm < 0.25 {
            small = small.max(e);
        } else {
            large = large.max(e);
        }
    }
    assert!(
        small < 0.3 && large < 0.07,
        "sphere speeds against Gunn & Kinzer: {small:.3}, {large:.3}"
    );
}

/// A sphere's Best number by its definition C_D Re² = 2 m g ρ_a D²/(A η²)
/// with A = π D²/4; and the terminal speed balances weight and drag,
/// m g = ½ ρ_a v² C_D(Re) A, on both curves and for A_r < 1 (κ = 1 for
/// Abraham's, ½ for HW10's modified X*, whose balance is written with
/// A_r^½). Measured: 7.0e-16.
#[test]
fn best_number_and_force_balance() {
    let air = Air::at(228.15, 30000.0).unwrap();
    let mut worst = 0.0f64;
    for drag in [DragCurve::Boehm, DragCurve::Hw10] {
        for (mass, d, ar) in [(1e-12, 5e-5, 1.0), (3e-10, 2e-4, 0.45), (1e-7, 3e-3, 0.2)] {
            let body = Body {
                mass,
                max_dimension: d,
                area_ratio: ar,
            };
            let k = CloudProblem::area_ratio_power(drag);
            let area = ar.powf(k) * PI * d * d / 4.0;
            let x = 2.0 * mass * GRAVITY * air.density * d * d / (area * air.viscosity.powi(2));
            worst = worst.max(rel(best_number(&air, drag, &body), x));
            let v = terminal_speed(&air, drag, &body);
            let re = air.density * v * d / air.viscosity;
            let drag_force = 0.5 * air.density * v * v * drag.drag_coefficient(re) * area;
            worst = worst.max(rel(drag_force, mass * GRAVITY));
        }
    }
    assert!(worst < 4e-15, "Best number and force balance: {worst:.2e}");
}

/// Columns and rosettes by hand: the hexagon's area from its six corners
/// (shoelace), the volumes, the doubled monomer, the rod length and the
/// refusals.
#[test]
fn crystals_by_hand() {
    let (l, w) = (100e-6, 30e-6);
    let corners: Vec<(f64, f64)> = (0..6)
        .map(|k| {
            let a = PI / 3.0 * k as f64;
            (0.5 * w * a.cos(), 0.5 * w * a.sin())
        })
        .collect();
    let shoelace = 0.5
        * (0..6)
            .map(|k| {
                let (p, q) = (corners[k], corners[(k + 1) % 6]);
                p.0 * q.1 - q.0 * p.1
            })
            .sum::<f64>();
    let c = Crystal::new(Habit::Column, l, w, ICE_DENSITY).unwrap();
    assert!(rel(c.volume(), shoelace * l) < 1e-14);
    assert!(rel(c.mass(), 917.0 * shoelace * l) < 1e-14);
    assert_eq!((c.rod_length(), c.max_dimension()), (l, l));
    let r = Crystal::new(Habit::Rosette, l, w, ICE_DENSITY).unwrap();
    assert!(rel(r.volume(), 6.0 * shoelace * l) < 1e-14);
    assert_eq!((r.rod_length(), r.max_dimension()), (2.0 * l, 2.0 * l));
    for x in [c, r] {
        let twice = x.with_length_scaled(2.0).unwrap();
        assert!(rel(twice.mass(), 2.0 * x.mass()) < 1e-15);
        let md = x.mass_dimension();
        assert!(rel(md.mass(twice.max_dimension()), twice.mass()) < 1e-15);
        assert!(x.area_ratio() > 0.0 && x.area_ratio() < 1.0);
    }
    // a column's random-orientation area is a quarter of its surface
    let surface = 6.0 * 0.5 * w * l + 2.0 * shoelace;
    assert!(rel(c.projected_area(), surface / 4.0) < 1e-14);
    assert!(matches!(
        Crystal::new(Habit::Column, 1e-5, 2e-5, 917.0),
        Err(CloudError::WidthExceedsLength { .. })
    ));
    assert!(Crystal::new(Habit::Rosette, 1e-4, 3e-5, 2000.0).is_err());
    assert!(Crystal::new(Habit::Rosette, 0.0, 3e-5, 917.0).is_err());
    assert!(Crystal::new(Habit::Rosette, 1e-4, f64::NAN, 917.0).is_err());
}

fn cirrus(drag: DragCurve) -> CloudProblem {
    let air = Air::at(228.15, 30000.0).unwrap();
    let crystal = Crystal::new(Habit::Rosette, 100e-6, 30e-6, ICE_DENSITY).unwrap();
    CloudProblem::new(air, crystal, 1e4, drag, None).unwrap()
}

/// The mean field's kernel in SI — π (R_i + R_j)² |v_i − v_j| with
/// R = D/2, D = ℓ m^{1/d_f}, v the terminal speed of a body of mass m m₁,
/// maximum dimension D and the problem's area ratio — equals K0 times the
/// crossover kernel; its time unit makes K0 N t_s/n0 = 1; the particles'
/// Γ in SI (enclosing radii and R_g in rod lengths, D = √12 R_g ℓ) equals
/// ℓ² × speed unit × the simulation's π (r_i + r_j)² |V_i/R_g,i − V_j/R_g,j|.
/// Measured: 1.3e-15 (mean field), 3.3e-15 (particles).
#[test]
fn si_kernels_equal_the_models_times_units() {
    let mut worst = (0.0f64, 0.0f64);
    for drag in [DragCurve::Boehm, DragCurve::Hw10] {
        let c = cirrus(drag);
        let (l, m1) = (c.crystal.rod_length(), c.crystal.mass());
        let df = 2.1;
        let body = |m: f64, d: f64| Body {
            mass: m * m1,
            max_dimension: d,
            area_ratio: c.area_ratio,
        };
        let k = CrossoverKernel::new(c.crossover(), df).unwrap();
        let u = c.units(Frame::MeanField, 1.0);
        for (i, j) in [(1.0, 2.0), (3.0, 70.0), (500.0, 20000.0)] {
            let (di, dj) = (l * f64::powf(i, 1.0 / df), l * f64::powf(j, 1.0 / df));
            let vi = terminal_speed(&c.air, drag, &body(i, di));
            let vj = terminal_speed(&c.air, drag, &body(j, dj));
            let si = PI * (0.5 * (di + dj)).powi(2) * (vi - vj).abs();
            worst.0 = worst.0.max(rel(c.kernel_prefactor() * k.rate(i, j), si));
        }
        assert!(rel(c.kernel_prefactor() * c.number * u.time_s, 1.0) < 1e-15);
        let law = c.crossover();
        let p = c.units(Frame::Particles, 2.0);
        for (mi, rgi, rei, mj, rgj, rej) in [
            (1.0, 0.2887, 0.5, 2.0, 0.577, 1.0),
            (40.0, 2.1, 3.4, 3.0, 0.5, 0.9),
        ] {
            let vi = terminal_speed(&c.air, drag, &body(mi, ROD_DIAMETER_PER_RG * rgi * l));
            let vj = terminal_speed(&c.air, drag, &body(mj, ROD_DIAMETER_PER_RG * rgj * l));
            let si = PI * (l * (rei + rej)).powi(2) * (vi - vj).abs();
            let sim =
                PI * (rei + rej) * (rei + rej) * (law.speed(mi, rgi) - law.speed(mj, rgj)).abs();
            worst.1 = worst.1.max(rel(l * l * p.speed_m_per_s * sim, si));
        }
        // particle time: n0 / (ℓ² U N), with n0 = 2 here
        assert!(rel(p.time_s * l * l * p.speed_m_per_s * c.number, 2.0) < 1e-15);
        assert_eq!(p.number_per_m3, c.number / 2.0);
        // the unit rod (R_g = 1/√12) and the mean field's monomer fall at v₁
        let v1 = c.monomer_fall_speed();
        assert!(
            rel(
                p.speed_m_per_s * law.speed(1.0, 1.0 / ROD_DIAMETER_PER_RG),
                v1
            ) < 1e-15
        );
        assert!(rel(u.speed_m_per_s * law.speed(1.0, 1.0), v1) < 1e-15);
    }
    assert!(
        worst.0 < 1e-14 && worst.1 < 1e-14,
        "SI against model kernels: {worst:?}"
    );
}

/// The power law shares the map: its SI kernel is K0 × diffsed, with the
/// same time unit, and the Reynolds crossings are exact on the drag curve.
#[test]
fn power_law_twin_and_reynolds_crossings() {
    let c = cirrus(DragCurve::Boehm);
    let u = c.units(Frame::MeanField, 1.0);
    let p = CrossoverKernel::new(FallSpeed::power(0.55).unwrap(), 2.2).unwrap();
    let b = smolsed_kernel::BuiltinKernel::diffsed(0.55, Some(2.2)).unwrap();
    assert!(rel(p.rate(3.0, 8.0), b.rate(3.0, 8.0)) < 1e-14);
    assert_eq!(u.best_number, c.monomer_best_number());
    for re in [1.0, 100.0] {
        let m = c.mass_at_reynolds(re);
        assert!(rel(c.crossover().reynolds(m).unwrap(), re) < 1e-14);
    }
    assert!(c.mass_at_reynolds(1.0) < c.mass_at_reynolds(100.0));
    let refused = CloudProblem::new(c.air, c.crystal, 1e4, DragCurve::Boehm, Some(1.5));
    assert!(refused.is_err());
    assert!(CloudProblem::new(c.air, c.crystal, 0.0, DragCurve::Boehm, None).is_err());
}
