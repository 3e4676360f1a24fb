//! The classifications and measures the verdicts rely on, on inputs whose
//! answer is known by construction: the small-x shape of φ (both
//! branches), the collapse spread of shifted curves, and the appendix's
//! linear-size collapse worked out by hand.

use smolsed_analysis::{
    BinCount, Distribution, ScalingPoint, SmallXShape, Window, collapse_spread,
    linear_size_collapse, small_x_shape,
};

/// φ(x) on 40 log-spaced points over [0.01, 10], each its own bin.
fn curve(phi: impl Fn(f64) -> f64) -> Vec<ScalingPoint> {
    (0..40)
        .map(|k| {
            let x = 0.01 * 1000f64.powf(k as f64 / 39.0);
            ScalingPoint {
                x,
                phi: phi(x),
                x_lo: x * 0.92,
                dx: x * 0.16,
            }
        })
        .collect()
}

const SMALL: Window = Window { lo: 0.01, hi: 3.0 };

/// x e^{−2x} rises from 0 to its maximum at x = ½ and then falls: a bell
/// with its maximum at the grid point nearest ½; x^{−1.5} e^{−x} and
/// x^{−0.2} (slowly) keep rising towards small x: power laws; a φ flat to
/// within 5% at the low end is not called a bell.
#[test]
fn small_x_shape_tells_a_bell_from_a_power_law() {
    match small_x_shape(&curve(|x| x * (-2.0 * x).exp()), SMALL).unwrap() {
        SmallXShape::Bell { x_max } => {
            assert!(
                (x_max / 0.5).ln().abs() < 0.5 * 1000f64.ln() / 39.0,
                "x_max = {x_max}"
            )
        }
        other => panic!("x e^(−2x) classified {other:?}"),
    }
    let bell = small_x_shape(&curve(|x| x * x * (-x).exp()), SMALL).unwrap();
    assert_eq!(bell.name(), "bell");
    for (label, phi) in [
        (
            "x^−1.5 e^−x",
            (|x: f64| x.powf(-1.5) * (-x).exp()) as fn(f64) -> f64,
        ),
        ("x^−0.2", |x: f64| x.powf(-0.2)),
        // a maximum inside, but the low end within 5% of it
        ("plateau", |x: f64| {
            1.0 + 0.04 * (-(x.ln() + 2.0).powi(2)).exp()
        }),
    ] {
        let shape = small_x_shape(&curve(phi), SMALL).unwrap();
        assert_eq!(shape, SmallXShape::PowerLaw, "{label}");
        assert_eq!(shape.name(), "power-law");
    }
    // the low end 6% below an inner maximum is a bell
    let dip = small_x_shape(
        &curve(|x| 1.0 - 0.06 * (-(x / 0.01).ln().powi(2)).exp()),
        SMALL,
    )
    .unwrap();
    assert_eq!(dip.name(), "bell");
    assert!(
        small_x_shape(
            &curve(|x| x),
            Window {
                lo: 0.01,
                hi: 0.012
            }
        )
        .is_err()
    );
}

/// Curves that are one curve times e^{c_k}: the standard deviation of
/// ln φ between them is that of the c_k at every x, so the spread is
/// exactly sd(0, 0.1) = 0.1/√2 for two curves and sd(0, 0.1, 0.2) = 0.1
/// for three; equal curves have spread 0. Fewer than two curves, or a
/// window outside the curves, are errors.
#[test]
fn collapse_spread_of_shifted_curves() {
    let base = |x: f64| x.powf(-1.2) * (-x).exp();
    let shifted = |c: f64| curve(move |x| base(x) * c.exp());
    let w = Window { lo: 0.3, hi: 2.0 };
    let (s, n) = collapse_spread(&[shifted(0.0), shifted(0.0)], w).unwrap();
    assert_eq!((s, n), (0.0, 24));
    let (s, _) = collapse_spread(&[shifted(0.0), shifted(0.1)], w).unwrap();
    assert!((s - 0.1 / 2f64.sqrt()).abs() < 1e-12, "spread {s}");
    let (s, _) = collapse_spread(&[shifted(0.0), shifted(0.1), shifted(0.2)], w).unwrap();
    assert!((s - 0.1).abs() < 1e-12, "spread {s}");
    // a curve that covers only part of the window counts where it is
    let part: Vec<ScalingPoint> = shifted(0.3).into_iter().filter(|p| p.x < 1.0).collect();
    let (s, n) = collapse_spread(&[shifted(0.0), part], w).unwrap();
    assert!(n > 0 && n < 24, "{n} points");
    assert!((s - 0.3 / 2f64.sqrt()).abs() < 1e-12, "spread {s}");
    assert!(collapse_spread(&[shifted(0.0)], w).is_err());
    assert!(collapse_spread(&[shifted(0.0), shifted(0.1)], Window { lo: 50.0, hi: 90.0 }).is_err());
}

/// The appendix's collapse by hand: two bins, mass 1 ([½, 3⁄2], count 2)
/// and mass 8 ([7½, 8½], count 1), d_f = 3, so D = 1 and 2:
/// M(2) = 2·1² + 1·2² = 6, M(3) = 2·1³ + 1·2³ = 10, D* = 5/3;
/// ψ = dN/dD (D*)³ / M(2) with dN/dD = count / (hi^{1/3} − lo^{1/3}):
/// 4.3964375284999301164 at D/D* = 0.6 and 9.2525533371502710592 at 1.2.
#[test]
fn linear_size_collapse_by_hand() {
    let dist = Distribution {
        t: 1.0,
        bins: vec![
            BinCount {
                lo: 0.5,
                hi: 1.5,
                m: 1.0,
                count: 2.0,
            },
            BinCount {
                lo: 4.0,
                hi: 7.5,
                m: 5.0,
                count: 0.0,
            },
            BinCount {
                lo: 7.5,
                hi: 8.5,
                m: 8.0,
                count: 1.0,
            },
        ],
    };
    let c = linear_size_collapse(&dist, 3.0);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * b.abs();
    assert!(close(c.m2, 6.0), "M(2) = {}", c.m2);
    assert!(close(c.d_star, 5.0 / 3.0), "D* = {}", c.d_star);
    assert_eq!(c.points.len(), 2, "empty bins are left out");
    assert!(close(c.points[0].0, 0.6) && close(c.points[1].0, 1.2));
    assert!(
        close(c.points[0].1, 4.3964375284999301164),
        "{}",
        c.points[0].1
    );
    assert!(
        close(c.points[1].1, 9.2525533371502710592),
        "{}",
        c.points[1].1
    );
}
