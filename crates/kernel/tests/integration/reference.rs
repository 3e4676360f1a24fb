//! The kernels and the grid against values worked out by hand, not by the
//! code under test: the ODE and the Monte Carlo share `BuiltinKernel::rate`,
//! so an error in it (a factor, a wrong exponent) would pass every engine
//! comparison. The reference numbers were computed once with 30-digit
//! arithmetic (mpmath) from the formula written beside each.

use smolsed_kernel::{BinKind, BuiltinKernel, GridSpec, Kernel, KernelMatrix, MassGrid};

/// Relative agreement required of a closed form evaluated in f64: a few
/// ulps of the powers; a kernel off by 10⁻¹² (let alone 2%) fails.
const REL: f64 = 1e-13;

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= REL * want.abs(),
        "{what}: {got:.17e} against the hand value {want:.17e} (relative {:.1e})",
        (got - want) / want
    );
}

/// Paper eq. 7, K(i, j) = |i^a − j^a| (i^{1/d_f} + j^{1/d_f})², a = α − 1/d_f:
/// * α = 0.55, d_f = 2 (a = 0.05): K(1, 2) = (2^0.05 − 1)(1 + √2)²
///   = 0.20553903866919325683; K(3, 7) = (7^0.05 − 3^0.05)(√3 + √7)²
///   = 0.8762062119689141512;
/// * α = 0.55 with the self-consistent d_f = 1/(1 − α) = 20/9 (a = 0.1):
///   K(1, 2) = (2^0.1 − 1)(1 + 2^0.45)² = 0.40179835784513813594,
///   K(10, 1000) = (1000^0.1 − 10^0.1)(10^0.45 + 1000^0.45)²
///   = 467.81102285839502709;
/// * α = 0.4, d_f = 2 (a = −0.1): K(2, 5) = (2^−0.1 − 5^−0.1)(√2 + √5)²
///   = 1.088523817392084782.
#[test]
fn diffsed_kernel_at_hand_computed_points() {
    let fixed = BuiltinKernel::diffsed(0.55, Some(2.0)).unwrap();
    close(
        fixed.rate(1.0, 2.0),
        0.20553903866919325683,
        "K(1, 2), d_f = 2",
    );
    close(
        fixed.rate(2.0, 1.0),
        0.20553903866919325683,
        "K(2, 1), d_f = 2",
    );
    close(
        fixed.rate(3.0, 7.0),
        0.8762062119689141512,
        "K(3, 7), d_f = 2",
    );
    let own = BuiltinKernel::diffsed(0.55, None).unwrap();
    close(
        own.rate(1.0, 2.0),
        0.40179835784513813594,
        "K(1, 2), d_f = 20/9",
    );
    close(
        own.rate(10.0, 1000.0),
        467.81102285839502709,
        "K(10, 1000), d_f = 20/9",
    );
    let low = BuiltinKernel::diffsed(0.4, Some(2.0)).unwrap();
    close(low.rate(2.0, 5.0), 1.088523817392084782, "K(2, 5), α = 0.4");
    // α = ½ with d_f = 2: a = 0, every cluster falls at the same speed
    let still = BuiltinKernel::diffsed(0.5, Some(2.0)).unwrap();
    assert_eq!(still.rate(1.0, 2.0), 0.0);
    assert_eq!(still.rate(3.0, 700.0), 0.0);
}

/// The classical kernels: 1, i + j, i j.
#[test]
fn classical_kernels_at_points() {
    for (i, j) in [(1.0, 2.0), (3.0, 7.0), (12.5, 0.5)] {
        assert_eq!(BuiltinKernel::Constant.rate(i, j), 1.0);
        assert_eq!(BuiltinKernel::Sum.rate(i, j), i + j);
        assert_eq!(BuiltinKernel::Product.rate(i, j), i * j);
    }
}

/// λ = α + 1/d_f and ν = max(α + 1/d_f, 2/d_f) (paper eq. 10) by hand:
/// α = 0.55, d_f = 2: λ = 1.05, ν = 1.05; α = 0.4, d_f = 2: λ = 0.9, ν = 1;
/// α = 0.55, d_f = 20/9: λ = ν = 1.
#[test]
fn exponents_by_hand() {
    let k = BuiltinKernel::diffsed(0.55, Some(2.0)).unwrap();
    assert!((k.homogeneity() - 1.05).abs() < 1e-15 && (k.nu() - 1.05).abs() < 1e-15);
    let k = BuiltinKernel::diffsed(0.4, Some(2.0)).unwrap();
    assert!((k.homogeneity() - 0.9).abs() < 1e-15 && (k.nu() - 1.0).abs() < 1e-15);
    let k = BuiltinKernel::diffsed(0.55, None).unwrap();
    assert!((k.homogeneity() - 1.0).abs() < 1e-12 && (k.nu() - 1.0).abs() < 1e-12);
    assert_eq!(BuiltinKernel::Product.homogeneity(), 2.0);
    assert_eq!(BuiltinKernel::Product.nu(), 1.0);
}

/// The diffsed majorant over a box is the product of corner maxima: for
/// α = 0.55, d_f = 2 on [1, 2] × [3, 7] it is
/// max(|1^0.05 − 7^0.05|, |2^0.05 − 3^0.05|)(√2 + √7)²
/// = (7^0.05 − 1)(√2 + √7)² = 1.684364492803946265, attained at the corner
/// (1, 7).
#[test]
fn diffsed_bound_by_hand() {
    let k = BuiltinKernel::diffsed(0.55, Some(2.0)).unwrap();
    close(
        k.bound((1.0, 2.0), (3.0, 7.0)),
        1.684364492803946265,
        "bound on [1, 2] × [3, 7]",
    );
}

/// Pivot values are the kernel at the bin pivots: integers in the exact
/// part, cell midpoints above (K(1, 2) at the first two integer bins).
#[test]
fn kernel_matrix_holds_values_at_pivots() {
    let k = BuiltinKernel::diffsed(0.55, Some(2.0)).unwrap();
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: 10,
        max_mass: None,
    };
    let grid = MassGrid::new(spec, 1000.0).unwrap();
    let m = KernelMatrix::at_pivots(&k, &grid);
    assert_eq!(m.len(), grid.len());
    close(m.get(0, 1), 0.20553903866919325683, "K at pivots (1, 2)");
    close(m.get(6, 2), 0.8762062119689141512, "K at pivots (7, 3)");
    let top = grid.len() - 1;
    let b = grid.bins()[top];
    assert_eq!(b.kind, BinKind::Cell);
    let p = 0.5 * (b.lo + b.hi);
    close(m.get(0, top), k.rate(1.0, p), "K(1, top pivot)");
    assert_eq!(m.get(top, 0), m.get(0, top));
}

/// The default K: the smallest integer ≥ 16 with K + ½ ≥ 1/(10^{1/B} − 1),
/// found here by counting up. For B = 100 that is 43 (1/(10^0.01 − 1) =
/// 42.93), for B = 1000 it is 434.
#[test]
fn default_exact_below_is_the_smallest_that_keeps_cells_a_monomer_wide() {
    for b in [1u64, 10, 20, 40, 60, 100, 200, 1000] {
        let width = 10f64.powf(1.0 / b as f64) - 1.0;
        let mut k = 16u64;
        while (k as f64 + 0.5) * width < 1.0 {
            k += 1;
        }
        assert_eq!(GridSpec::default_exact_below(b), k, "B = {b}");
    }
    assert_eq!(GridSpec::default_exact_below(100), 43);
    assert_eq!(GridSpec::default_exact_below(1000), 434);
}

/// The rates at one x and many y (the tables' batched path) are the
/// hand-computed values above, for the fall-speed kernel with its own d_f
/// (1/d_f = 0.45: a wrong `1/d_f` changes every value) and with d_f = 2, and
/// K(x, y) by hand for the closed-form kernels.
#[test]
fn rates_from_one_mass_are_the_hand_computed_values() {
    let own = BuiltinKernel::diffsed(0.55, None).unwrap();
    let mut out = [0.0; 2];
    own.rates_from(1.0, &[2.0, 1.0], &mut out);
    close(out[0], 0.40179835784513813594, "K(1, 2), d_f = 20/9");
    assert_eq!(out[1], 0.0, "K(1, 1) of equal masses");
    own.rates_from(10.0, &[1000.0, 10.0], &mut out);
    close(out[0], 467.81102285839502709, "K(10, 1000), d_f = 20/9");
    let fixed = BuiltinKernel::diffsed(0.55, Some(2.0)).unwrap();
    fixed.rates_from(3.0, &[7.0, 1.0], &mut out);
    close(out[0], 0.8762062119689141512, "K(3, 7), d_f = 2");
    close(
        out[1],
        fixed.rate(3.0, 1.0),
        "K(3, 1) by the one-pair path, d_f = 2",
    );
    for (k, want) in [
        (BuiltinKernel::Constant, [1.0, 1.0]),
        (BuiltinKernel::Sum, [5.0, 9.0]),
        (BuiltinKernel::Product, [6.0, 18.0]),
    ] {
        k.rates_from(3.0, &[2.0, 6.0], &mut out);
        assert_eq!(out, want, "{k:?}");
    }
}

/// A bin's width: 1 for an exact mass ([k − ½, k + ½)); lo (10^{1/B} − 1)
/// for a geometric cell of B per decade; and the widths of all bins add up
/// to the grid's span, top edge less ½ (the bins tile it).
#[test]
fn bin_widths_are_their_spans() {
    let spec = GridSpec {
        exact_below: 20,
        bins_per_decade: 20,
        max_mass: None,
    };
    let g = MassGrid::new(spec, 1e4).unwrap();
    let ratio = 10f64.powf(1.0 / 20.0) - 1.0;
    let mut total = 0.0;
    for b in g.bins() {
        match b.kind {
            BinKind::Exact => assert_eq!(b.width(), 1.0, "{b:?}"),
            BinKind::Cell => {
                assert!((b.width() / (b.lo * ratio) - 1.0).abs() < 1e-12, "{b:?}")
            }
        }
        total += b.width();
    }
    let span = g.bins().last().unwrap().hi - 0.5;
    assert!((total / span - 1.0).abs() < 1e-12, "{total} against {span}");
}
