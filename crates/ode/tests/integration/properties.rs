//! Identities of the discretisation on random inputs (ARCHITECTURE.md, "Conventions"): the
//! analytic Jacobian against finite differences of the right-hand side, and
//! exact number and mass conservation of the pair tables.

use proptest::prelude::*;
use smolsed_kernel::{BuiltinKernel, GridSpec, Kernel, MassGrid};
use smolsed_ode::{Scheme, Sectional, SumMethod};
use std::sync::Arc;

fn system(
    kernel: BuiltinKernel,
    k: u64,
    b: u64,
    top: f64,
    cap: Option<f64>,
    scheme: Scheme,
) -> Sectional {
    let spec = GridSpec {
        exact_below: k,
        bins_per_decade: b,
        max_mass: cap,
    };
    let kern: Arc<dyn Kernel> = Arc::new(kernel);
    Sectional::new(MassGrid::new(spec, top).unwrap(), kern, scheme)
}

fn kernels() -> impl Strategy<Value = BuiltinKernel> {
    prop_oneof![
        Just(BuiltinKernel::Constant),
        Just(BuiltinKernel::Sum),
        Just(BuiltinKernel::Product),
        (0.3f64..0.8).prop_map(|a| BuiltinKernel::diffsed(a, None).unwrap()),
    ]
}

/// A random positive state; `slope` ∈ [−1, 1] sets S = slope·N/3·(1.2) so
/// that some cells are past the limiter's bound.
fn random_state(sys: &Sectional, seed: &[f64]) -> Vec<f64> {
    let mut u = vec![0.0; sys.dim()];
    for b in 0..sys.n_bins() {
        let r = seed[b % seed.len()];
        let n = (-(b as f64) * 0.2).exp() * (0.5 + r);
        u[2 * b] = n;
        if !sys.is_point(b) {
            u[2 * b + 1] = (2.0 * r - 1.0) * 0.4 * n;
        }
    }
    u
}

proptest! {
    // a fixed seed: every run draws the same 24 cases, so a pass or a
    // failure does not depend on the run (a failure is written to
    // proptest-regressions/ beside this file, to be committed)
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0de5),
        ..ProptestConfig::default()
    })]

    /// The analytic Jacobian against central differences of the
    /// right-hand side (exact for the quadratic rates but for rounding,
    /// away from the limiter's kinks) on grids of 1–8 integer masses,
    /// 2–12 cells per decade, capped or not, both schemes and the sums
    /// `auto` picks (scaled tables for a homogeneous kernel under
    /// Galerkin, pair tables otherwise): every entry within 2e-8 of the
    /// largest (measured over the 24 cases: ≤ 5.3e-9, the rounding of the
    /// differences, ε|f|/h).
    #[test]
    fn jacobian_matches_finite_differences(
        kernel in kernels(),
        seed in prop::collection::vec(0.0f64..1.0, 7),
        fixed in any::<bool>(),
        k in 1u64..9,
        b in 2u64..13,
        capped in any::<bool>(),
    ) {
        let scheme = if fixed { Scheme::FixedPivot } else { Scheme::Galerkin };
        let sys = system(kernel, k, b, 300.0, capped.then_some(300.0), scheme);
        let u = random_state(&sys, &seed);
        let worst = jacobian_error(&sys, &u);
        eprintln!("jacobian {kernel:?} K = {k} B = {b} capped {capped} {scheme:?} {:?}: {worst:.2e}", sys.sums());
        prop_assert!(worst <= 2e-8, "{kernel:?} K = {k} B = {b} {scheme:?}: {worst:.3e}");
    }

    #[test]
    fn tables_conserve_number_and_mass(
        kernel in kernels(),
        seed in prop::collection::vec(0.0f64..1.0, 5),
        b in 3u64..30,
        k in 1u64..20,
        capped in any::<bool>(),
    ) {
        let cap = capped.then_some(200.0);
        let sys = system(kernel, k, b, 500.0, cap, Scheme::Galerkin);
        let u = random_state(&sys, &seed);
        let mut du = vec![0.0; sys.dim()];
        sys.rhs(&u, &mut du);
        // mass: Σ_b (c_b dN_b + h_b dS_b) + sink mass rate = 0
        let mut dmass = 0.0;
        let mut scale = 0.0;
        for bin in 0..=sys.n_bins() {
            let m = sys.bin_mass(&du, bin);
            dmass += m;
            scale += m.abs();
        }
        prop_assert!(dmass.abs() <= 1e-12 * scale, "mass rate {dmass:e} (scale {scale:e})");
        // number: every collision removes one cluster, so dM0/dt (sink
        // included) is minus the collision rate, which is negative
        let n = sys.n_bins();
        let dm0: f64 = (0..n).map(|b| du[2 * b]).sum::<f64>() + du[2 * n];
        prop_assert!(dm0 <= 1e-15);
        // and with clusters only at integer masses the collision rate is
        // ½ Σ_ij K(i, j) n_i n_j from the kernel itself (the products that
        // land in cells are spread over them with weights summing to 1)
        let mut v = u.clone();
        for b in (0..n).filter(|&b| !sys.is_point(b)) {
            v[2 * b] = 0.0;
            v[2 * b + 1] = 0.0;
        }
        sys.rhs(&v, &mut du);
        let dm0: f64 = (0..n).map(|b| du[2 * b]).sum::<f64>() + du[2 * n];
        let ints = sys.grid().n_exact();
        let collisions: f64 = (0..ints)
            .flat_map(|i| (0..ints).map(move |j| (i, j)))
            .map(|(i, j)| 0.5 * kernel.rate((i + 1) as f64, (j + 1) as f64) * v[2 * i] * v[2 * j])
            .sum();
        prop_assert!(
            (dm0 + collisions).abs() <= 1e-13 * collisions,
            "dM0/dt {dm0:e} against −{collisions:e}"
        );
    }
}

/// For the constant kernel, dM0/dt = −½ M0² exactly (every collision counted
/// once), whatever the state.
#[test]
fn constant_kernel_number_rate_is_exact() {
    let sys = system(BuiltinKernel::Constant, 8, 10, 1e4, None, Scheme::Galerkin);
    let u = random_state(&sys, &[0.3, 0.9, 0.1, 0.6]);
    let mut du = vec![0.0; sys.dim()];
    sys.rhs(&u, &mut du);
    let n = sys.n_bins();
    let m0: f64 = (0..n).map(|b| u[2 * b]).sum();
    let dm0: f64 = (0..n).map(|b| du[2 * b]).sum::<f64>() + du[2 * n];
    assert!(
        (dm0 + 0.5 * m0 * m0).abs() <= 1e-13 * m0 * m0,
        "{dm0} vs {}",
        -0.5 * m0 * m0
    );
}

/// Tables grown incrementally equal tables built on the large grid: the
/// right-hand sides agree to the last bit (same pairs, same order).
#[test]
fn grown_tables_equal_fresh_tables() {
    for kernel in [
        BuiltinKernel::Sum,
        BuiltinKernel::diffsed(0.55, None).unwrap(),
    ] {
        for (scheme, sums) in [
            (Scheme::Galerkin, SumMethod::Scaled),
            (Scheme::Galerkin, SumMethod::Tables),
            (Scheme::FixedPivot, SumMethod::Tables),
        ] {
            // from a top of 200, and from 25, below 2K: some products of two
            // integer masses then lie past the small grid's top
            for top in [200.0, 25.0] {
                let kern: Arc<dyn Kernel> = Arc::new(kernel);
                let small = system(kernel, 16, 10, top, None, scheme);
                let small =
                    Sectional::with_sums(small.grid().clone(), kern.clone(), scheme, sums).unwrap();
                let mut grid = small.grid().clone();
                grid.grow_to(1e5);
                let grown = small.grown(grid.clone());
                let fresh = Sectional::with_sums(grid, kern, scheme, sums).unwrap();
                assert_eq!(grown.sums(), sums);
                assert_eq!(grown.n_pairs(), fresh.n_pairs());
                let u = random_state(&fresh, &[0.2, 0.7, 0.4]);
                let (mut a, mut b) = (vec![0.0; fresh.dim()], vec![0.0; fresh.dim()]);
                grown.rhs(&u, &mut a);
                fresh.rhs(&u, &mut b);
                assert_eq!(a, b, "{kernel:?} {scheme:?} from top {top}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 32,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5ca1_ed00),
        ..ProptestConfig::default()
    })]

    /// The scaled tables (one cell pair per offset, scaled by r^λ) give the
    /// right-hand side and Jacobian of the full pair tables, built pair by
    /// pair by quadrature, to rounding: every component within 1e-12 of
    /// the largest of its kind (N or S rates) and, where it is at least a
    /// millionth of that, within 1e-9 relative (measured over the 32
    /// cases, 1–59 bins per decade and 1–59 cells: ≤ 1.3e-14 and ≤ 1.1e-11
    /// for the right-hand side, ≤ 1.3e-14 and ≤ 3.9e-11 for the Jacobian);
    /// the AVX2 copy of the sums gives
    /// the portable copy's numbers bit for bit. Uncapped grids and grids capped at a cell edge, whose
    /// sink is reached through the virtual cells past the top.
    #[test]
    fn scaled_tables_equal_the_full_tables(
        kernel in kernels(),
        seed in prop::collection::vec(0.0f64..1.0, 5),
        b in 1u64..60,
        k in 1u64..20,
        cells in 1usize..60,
        capped in any::<bool>(),
    ) {
        let spec0 = GridSpec { exact_below: k, bins_per_decade: b, max_mass: None };
        let top = spec0.geometric_edge(cells);
        let spec = GridSpec { max_mass: capped.then_some(top), ..spec0 };
        let grid = MassGrid::new(spec, top).unwrap();
        prop_assert_eq!(grid.len(), k as usize + cells);
        let kern: Arc<dyn Kernel> = Arc::new(kernel);
        let scaled = Sectional::with_sums(grid.clone(), kern.clone(), Scheme::Galerkin, SumMethod::Scaled).unwrap();
        let tables = Sectional::with_sums(grid, kern, Scheme::Galerkin, SumMethod::Tables).unwrap();
        prop_assert_eq!(scaled.n_pairs(), tables.n_pairs());
        let u = random_state(&tables, &seed);
        let (mut a, mut t) = (vec![0.0; tables.dim()], vec![0.0; tables.dim()]);
        scaled.rhs(&u, &mut a);
        tables.rhs(&u, &mut t);
        // the AVX2 copy of the sums and the portable one: the same bits
        let mut portable = vec![0.0; tables.dim()];
        scaled.rhs_portable(&u, &mut portable);
        prop_assert_eq!(&portable, &a);
        let (worst_abs, worst_rel) = compare(&a, &t);
        prop_assert!(worst_abs <= 1e-12 && worst_rel <= 1e-9, "{worst_abs:e} {worst_rel:e}");
        if tables.dim() <= 120 {
            let d = tables.dim();
            let (mut ja, mut jt) = (vec![0.0; d * d], vec![0.0; d * d]);
            scaled.jacobian(&u, &mut ja);
            tables.jacobian(&u, &mut jt);
            let (worst_abs, worst_rel) = compare(&ja, &jt);
            prop_assert!(worst_abs <= 1e-12 && worst_rel <= 1e-9, "{worst_abs:e} {worst_rel:e}");
        }
    }
}

/// The largest difference of `a` from `t` relative to the largest entry of
/// `t` of the same parity (N and S rates have their own scales), and the
/// largest relative difference over the entries at least 1e-6 of that.
fn compare(a: &[f64], t: &[f64]) -> (f64, f64) {
    let mut worst = (0.0f64, 0.0f64);
    for parity in 0..2 {
        let idx = || (parity..t.len()).step_by(2);
        let scale = idx().map(|i| t[i].abs()).fold(0.0, f64::max);
        if scale == 0.0 {
            continue;
        }
        for i in idx() {
            let d = (a[i] - t[i]).abs();
            worst.0 = worst.0.max(d / scale);
            if t[i].abs() >= 1e-6 * scale {
                worst.1 = worst.1.max(d / t[i].abs());
            }
        }
    }
    worst
}

/// The largest difference of the analytic Jacobian from central
/// differences of the right-hand side (steps 1e-6 of each unknown, at
/// least 1e-9), relative to the Jacobian's largest entry; columns whose
/// limiter kink lies within the stencil are skipped.
fn jacobian_error(sys: &Sectional, u: &[f64]) -> f64 {
    let d = sys.dim();
    let mut jac = vec![0.0; d * d];
    sys.jacobian(u, &mut jac);
    let (mut fp, mut fm) = (vec![0.0; d], vec![0.0; d]);
    let scale = jac.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut worst = 0.0f64;
    for c in 0..d {
        let h = 1e-6 * u[c].abs().max(1e-3);
        let b = c / 2;
        if b < sys.n_bins() && !sys.is_point(b) {
            let (n, s) = (u[2 * b], u[2 * b + 1]);
            if (3.0 * s.abs() - n).abs() < 10.0 * h {
                continue;
            }
        }
        let (mut up, mut um) = (u.to_vec(), u.to_vec());
        up[c] += h;
        um[c] -= h;
        sys.rhs(&up, &mut fp);
        sys.rhs(&um, &mut fm);
        for r in 0..d {
            let fd = (fp[r] - fm[r]) / (2.0 * h);
            worst = worst.max((fd - jac[c * d + r]).abs() / scale);
        }
    }
    worst
}
