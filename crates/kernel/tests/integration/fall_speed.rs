//! The fall-speed laws and the crossover kernel against references that do
//! not share their code: the drag curve solved by bisection, the asymptotic
//! series of the closed form, the built-in diffsed kernel, finite
//! differences, and the kernel sampled densely inside its bound's box.

use proptest::prelude::*;
use smolsed_kernel::{
    BuiltinKernel, CrossoverKernel, DragCurve, FallSpeed, Kernel, MonomerFlow, fall_speed_table,
};

const CURVES: [DragCurve; 2] = [DragCurve::Boehm, DragCurve::Hw10];

/// Re solving C_D(Re) Re² = X by bisection in ln Re, with the drag curve
/// written out here from its definition C_D = C0 (1 + δ0/√Re)².
fn bisect_reynolds(delta0: f64, c0: f64, x: f64) -> f64 {
    let g = |re: f64| c0 * (1.0 + delta0 / re.sqrt()).powi(2) * re * re;
    let (mut lo, mut hi) = ((1e-30f64).ln(), (1e30f64).ln());
    for _ in 0..400 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        if g(mid.exp()) < x {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The constants are the published ones (Abraham 1970 / Böhm; Heymsfield &
/// Westbrook 2010), and Abraham's satisfy Stokes' law C_D → 24/Re.
#[test]
fn drag_curve_constants() {
    assert_eq!(
        (DragCurve::Boehm.delta0(), DragCurve::Boehm.c0()),
        (9.06, 0.292)
    );
    assert_eq!(
        (DragCurve::Hw10.delta0(), DragCurve::Hw10.c0()),
        (8.0, 0.35)
    );
    let b = DragCurve::Boehm;
    assert!(rel(b.drag_coefficient(1e-10) * 1e-10, 24.0) < 2e-3);
    assert_eq!(DragCurve::default(), DragCurve::Boehm);
    assert_eq!(DragCurve::from_name("hw10").unwrap(), DragCurve::Hw10);
    assert!(DragCurve::from_name("mitchell").is_err());
}

/// Re(X) in closed form against the bisection of the drag curve over X from
/// 1e-8 to 1e14 (both curves, 10 points a decade), and the inverse X(Re)
/// back again. Measured: 3.9e-15 (bisection, whose own test C_D(Re) Re² < X
/// rounds) and 1.4e-15 (round trip) at most.
#[test]
fn reynolds_against_bisection() {
    let mut worst = (0.0f64, 0.0f64);
    for drag in CURVES {
        for k in 0..=220 {
            let x = 10f64.powf(-8.0 + k as f64 / 10.0);
            let re = drag.reynolds(x);
            let reference = bisect_reynolds(drag.delta0(), drag.c0(), x);
            worst.0 = worst.0.max(rel(re, reference));
            worst.1 = worst.1.max(rel(drag.best_number(re), x));
        }
    }
    assert!(
        worst.0 < 1e-14,
        "closed form against bisection: {:.2e}",
        worst.0
    );
    assert!(worst.1 < 5e-15, "X(Re(X)) against X: {:.2e}", worst.1);
}

/// The viscous end against its series in ε = 4√X/(δ0²√C0):
/// Re = X/(C0 δ0²) (1 − ε/2 + O(ε²)) and α = 1 − ε/4 + O(ε²); the
/// inertial end against Re = √(X/C0)(1 − 2/√ε + 2/ε + O(ε^{−3/2})) and
/// α = ½ + 1/(2√ε) + O(ε^{−3/2}); at X = 1e-6 and 1e12, for V(m) =
/// Re(X₁ m)/Re(X₁) (the normalised law) at m = 1..100 and α_local, to 1e-6.
/// Measured: 3.5e-7 at most over both curves (V at X = 1e-4, where the
/// viscous series' next term 5ε²/16 is 2.5e-7).
#[test]
fn crossover_limits_against_series() {
    let mut worst = 0.0f64;
    for drag in CURVES {
        let (d, c) = (drag.delta0(), drag.c0());
        let eps = |x: f64| 4.0 * x.sqrt() / (d * d * c.sqrt());
        let viscous = |x: f64| x / (c * d * d) * (1.0 - eps(x) / 2.0);
        let inertial = |x: f64| {
            let e = eps(x);
            (x / c).sqrt() * (1.0 - 2.0 / e.sqrt() + 2.0 / e)
        };
        for (x1, series, alpha) in [
            (
                1e-6,
                &viscous as &dyn Fn(f64) -> f64,
                &(|x: f64| 1.0 - eps(x) / 4.0) as &dyn Fn(f64) -> f64,
            ),
            (1e12, &inertial, &(|x: f64| 0.5 + 0.5 / eps(x).sqrt())),
        ] {
            let law = FallSpeed::crossover(x1, drag).unwrap();
            for m in [1.0, 2.0, 10.0, 100.0] {
                let want = series(x1 * m) / series(x1);
                worst = worst.max(rel(law.speed_factor(m), want));
                worst = worst.max(rel(law.alpha_local(m), alpha(x1 * m)));
                assert!(rel(law.speed(m, 3.0), want / 3.0) < 1e-6);
            }
        }
    }
    assert!(
        worst < 1e-6,
        "crossover against its limits' series: {worst:.2e}"
    );
}

/// The limits themselves, the pure power laws V = m and V = √m, to 1e-6
/// where the corrections have fallen below it (X₁ = 1e-12 and 1e28; at
/// the series test's X₁ = 1e-6 and 1e12 the first corrections are 4.5e-5
/// and 6.7e-3 for Böhm's curve). Measured: 4.8e-7 at most.
#[test]
fn crossover_reaches_the_power_laws() {
    let mut worst = 0.0f64;
    for drag in CURVES {
        for (x1, alpha) in [(1e-12, 1.0), (1e28, 0.5)] {
            let law = FallSpeed::crossover(x1, drag).unwrap();
            let power = FallSpeed::power(alpha).unwrap();
            for m in [1.0, 3.0, 30.0, 100.0] {
                worst = worst.max(rel(law.speed_factor(m), power.speed_factor(m)));
                worst = worst.max(rel(law.alpha_local(m), alpha));
            }
        }
    }
    assert!(
        worst < 1e-6,
        "crossover against the power laws: {worst:.2e}"
    );
    // and at the brief's points the corrections are real: the laws differ
    let b = FallSpeed::crossover(1e-6, DragCurve::Boehm).unwrap();
    assert!(rel(b.speed_factor(100.0), 100.0) > 1e-4);
}

/// α_local against a central difference of ln Re in ln X (step 1e-4:
/// truncation h²/6 × the third derivative). Measured: 1.5e-11.
#[test]
fn alpha_local_against_finite_differences() {
    let h: f64 = 1e-4;
    let mut worst = 0.0f64;
    for drag in CURVES {
        for k in 0..=44 {
            let x = 10f64.powf(-8.0 + k as f64 / 2.0);
            let fd =
                (drag.reynolds(x * h.exp()).ln() - drag.reynolds(x * (-h).exp()).ln()) / (2.0 * h);
            worst = worst.max((drag.alpha_local(x) - fd).abs());
            let a = drag.alpha_local(x);
            if a > 0.5 + 1e-6 && a < 1.0 - 1e-6 {
                assert!(rel(drag.alpha_local(drag.best_number_at_alpha(a)), a) < 1e-9);
            }
        }
    }
    assert!(
        worst < 1e-10,
        "alpha_local against finite differences: {worst:.2e}"
    );
}

#[test]
fn laws_are_validated_and_power_law_is_unchanged() {
    assert!(FallSpeed::power(0.0).is_err());
    assert!(FallSpeed::power(f64::NAN).is_err());
    assert!(FallSpeed::crossover(0.0, DragCurve::Boehm).is_err());
    assert!(FallSpeed::crossover(f64::INFINITY, DragCurve::Boehm).is_err());
    assert!(FallSpeed::crossover(-1.0, DragCurve::Hw10).is_err());
    let p = FallSpeed::power(0.55).unwrap();
    // exactly today's m^α / R_g
    assert_eq!(p.speed(7.0, 1.3), 7f64.powf(0.55) / 1.3);
    let c = FallSpeed::crossover(20.0, DragCurve::Boehm).unwrap();
    assert_eq!(c.speed_factor(1.0), 1.0);
    assert!(CrossoverKernel::new(c, 1.0).is_err());
    assert!(CrossoverKernel::new(c, 3.5).is_err());
    assert!(CrossoverKernel::new(FallSpeed::Power { alpha: 2.0 }, 2.0).is_err());
}

/// The table's rows: v = V(m)/r and the law's X, Re, α; a power law with a
/// monomer's flow states X₁ m and Re₁ m^α, without one NaN.
#[test]
fn fall_speed_table_rows() {
    let c = FallSpeed::crossover(20.0, DragCurve::Hw10).unwrap();
    let rows = fall_speed_table(&c, &[(1.0, 0.29), (8.0, 0.9)], None);
    assert_eq!(rows.len(), 2);
    let r = rows[1];
    assert_eq!((r.m, r.r), (8.0, 0.9));
    assert_eq!(r.best_number, 160.0);
    assert_eq!(r.reynolds, DragCurve::Hw10.reynolds(160.0));
    assert_eq!(r.v, c.speed(8.0, 0.9));
    assert_eq!(r.alpha_local, DragCurve::Hw10.alpha_local(160.0));
    let p = FallSpeed::power(0.5).unwrap();
    let flow = MonomerFlow {
        best_number: 20.0,
        reynolds: 0.7,
    };
    let rows = fall_speed_table(&p, &[(4.0, 2.0)], Some(flow));
    assert_eq!((rows[0].best_number, rows[0].reynolds), (80.0, 1.4));
    assert_eq!((rows[0].v, rows[0].alpha_local), (1.0, 0.5));
    assert!(
        fall_speed_table(&p, &[(4.0, 2.0)], None)[0]
            .reynolds
            .is_nan()
    );
}

/// The fastest mass of d_f < 2: α_local = 1/d_f there, and v is lower on
/// either side.
#[test]
fn fastest_mass_is_the_speed_maximum() {
    let k =
        CrossoverKernel::new(FallSpeed::crossover(1e-3, DragCurve::Boehm).unwrap(), 1.6).unwrap();
    let m = k.fastest_mass().unwrap();
    let law = k.law();
    assert!(rel(law.alpha_local(m), 1.0 / 1.6) < 1e-12);
    let v = |m: f64| law.speed(m, m.powf(1.0 / 1.6));
    assert!(v(m) > v(m * 1.01) && v(m) > v(m / 1.01));
    let k2 = CrossoverKernel::new(law, 2.0).unwrap();
    assert_eq!(k2.fastest_mass(), None);
}

/// run.json: the power law is written exactly as the built-in diffsed
/// kernel; the crossover as a flat object named `crossover`; both read back,
/// and a bad value read back is refused.
#[test]
fn kernel_serialisation() {
    let p = CrossoverKernel::new(FallSpeed::power(0.55).unwrap(), 2.2).unwrap();
    let builtin = BuiltinKernel::diffsed(0.55, Some(2.2)).unwrap();
    assert_eq!(
        serde_json::to_string(&p).unwrap(),
        serde_json::to_string(&builtin).unwrap()
    );
    let c =
        CrossoverKernel::new(FallSpeed::crossover(16.5, DragCurve::Hw10).unwrap(), 2.0).unwrap();
    let v = serde_json::to_value(c).unwrap();
    assert_eq!(
        v,
        serde_json::json!({"name": "crossover", "best_number": 16.5, "drag": "hw10", "df": 2.0})
    );
    assert_eq!(c.name(), "crossover");
    assert_eq!(p.name(), "diffsed");
    let back: CrossoverKernel = serde_json::from_value(v).unwrap();
    assert_eq!(back, c);
    let bad =
        serde_json::json!({"name": "crossover", "best_number": -1.0, "drag": "boehm", "df": 2.0});
    assert!(serde_json::from_value::<CrossoverKernel>(bad).is_err());
    let law = serde_json::to_value(c.law()).unwrap();
    assert_eq!(
        law,
        serde_json::json!({"law": "crossover", "best_number": 16.5, "drag": "hw10"})
    );
    assert_eq!(c.homogeneity_degree(), None);
    assert!(c.separable().is_none());
    assert_eq!(p.homogeneity_degree(), Some(builtin.homogeneity()));
}

fn log_uniform(lo: f64, hi: f64, u: f64) -> f64 {
    (lo.ln() + u * (hi.ln() - lo.ln())).exp()
}

proptest! {
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(0xfa11_5eed),
        cases: 512,
        ..ProptestConfig::default()
    })]

    /// With the power law the kernel is diffsed to rounding: within 8 ulps
    /// of the larger of its two terms, (r_x + r_y)² max(v_x, v_y) (the
    /// difference of speeds cancels for x ≈ y). Measured: 8.2e-16 (3.7 ulps).
    #[test]
    fn power_law_kernel_is_diffsed(
        ux in 0.0f64..1.0, uy in 0.0f64..1.0, alpha in 0.05f64..1.0, df in 1.05f64..3.0,
    ) {
        let (x, y) = (log_uniform(1.0, 1e7, ux), log_uniform(1.0, 1e7, uy));
        let k = CrossoverKernel::new(FallSpeed::power(alpha).unwrap(), df).unwrap();
        let d = BuiltinKernel::diffsed(alpha, Some(df)).unwrap();
        let (rx, ry) = (x.powf(1.0 / df), y.powf(1.0 / df));
        let scale = (rx + ry).powi(2) * (x.powf(alpha) / rx).max(y.powf(alpha) / ry);
        let (got, want) = (k.rate(x, y), d.rate(x, y));
        prop_assert!((got - want).abs() <= 8.0 * f64::EPSILON * scale,
            "({x}, {y}): {got} against diffsed {want}, scale {scale}");
        let mut out = [0.0; 2];
        k.rates_from(x, &[y, x], &mut out);
        prop_assert_eq!(out[0], got);
        prop_assert_eq!(out[1], 0.0);
    }

    /// Symmetric to the bit, non-negative, zero on the diagonal, finite.
    #[test]
    fn crossover_kernel_symmetric_nonnegative(
        ux in 0.0f64..1.0, uy in 0.0f64..1.0, ub in 0.0f64..1.0, df in 1.05f64..3.0, hw in any::<bool>(),
    ) {
        let (x, y) = (log_uniform(0.5, 1e8, ux), log_uniform(0.5, 1e8, uy));
        let drag = if hw { DragCurve::Hw10 } else { DragCurve::Boehm };
        let k = CrossoverKernel::new(
            FallSpeed::crossover(log_uniform(1e-8, 1e12, ub), drag).unwrap(), df).unwrap();
        let kxy = k.rate(x, y);
        prop_assert!(kxy.is_finite() && kxy >= 0.0);
        prop_assert_eq!(kxy, k.rate(y, x));
        prop_assert_eq!(k.rate(x, x), 0.0);
    }

    /// The bound bounds: random boxes (masses 1 to 1e7, widths up to ×1000),
    /// X₁ from 1e-8 to 1e12, d_f from 1.05 (speed maximum inside many
    /// boxes) to 3, sampled on a 33 × 33 grid of each box with its edges,
    /// plus the fastest mass when it lies inside, against the Monte Carlo's
    /// own test K ≤ bound (1 + 1e-12).
    #[test]
    fn bound_bounds_the_kernel(
        ux in 0.0f64..1.0, wx in 0.0f64..1.0, uy in 0.0f64..1.0, wy in 0.0f64..1.0,
        ub in 0.0f64..1.0, df in 1.05f64..3.0, hw in any::<bool>(), power in any::<bool>(),
        alpha in 0.05f64..1.0,
    ) {
        let drag = if hw { DragCurve::Hw10 } else { DragCurve::Boehm };
        let law = if power { FallSpeed::power(alpha).unwrap() }
            else { FallSpeed::crossover(log_uniform(1e-8, 1e12, ub), drag).unwrap() };
        let k = CrossoverKernel::new(law, df).unwrap();
        let x0 = log_uniform(1.0, 1e7, ux);
        let y0 = log_uniform(1.0, 1e7, uy);
        let x = (x0, x0 * log_uniform(1.0, 1e3, wx));
        let y = (y0, y0 * log_uniform(1.0, 1e3, wy));
        check_bound(&k, x, y)?;
        // a box around the fastest mass, where the speed is not monotone
        if let Some(m) = k.fastest_mass()
            && m > 1e-3
            && m < 1e12
        {
            check_bound(&k, (m / 3.0, m * 2.0), y)?;
            check_bound(&k, (m / 3.0, m * 2.0), (m * 0.9, m * 1.1))?;
            check_bound(&k, (m / 3.0, m * 2.0), (m, m))?;
        }
    }
}

fn check_bound(k: &CrossoverKernel, x: (f64, f64), y: (f64, f64)) -> Result<(), TestCaseError> {
    let b = k.bound(x, y);
    prop_assert!(b.is_finite() && b >= 0.0);
    let n = 32;
    let mut xs: Vec<f64> = (0..=n)
        .map(|i| x.0 + (x.1 - x.0) * i as f64 / n as f64)
        .collect();
    let mut ys: Vec<f64> = (0..=n)
        .map(|i| y.0 + (y.1 - y.0) * i as f64 / n as f64)
        .collect();
    if let Some(m) = k.fastest_mass() {
        for (v, r) in [(&mut xs, x), (&mut ys, y)] {
            if r.0 < m && m < r.1 {
                v.push(m);
            }
        }
    }
    for &a in &xs {
        for &c in &ys {
            let val = k.rate(a, c);
            prop_assert!(
                val <= b * (1.0 + 1e-12),
                "K({a}, {c}) = {val} > bound {b} of {x:?} × {y:?}"
            );
        }
    }
    Ok(())
}
