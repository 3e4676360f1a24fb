//! The parts of the `Kernel` interface a user kernel relies on, checked on
//! kernels written here with values worked out by hand: the default bound
//! (1.5 × the largest value on a 9 × 9 grid of the box), the recorder and the
//! batch table of a two-pass build, and the kernel matrix's size.

use smolsed_kernel::{
    BuiltinKernel, GridSpec, Kernel, KernelMatrix, MassGrid, Recorder, Tabulated,
};
use std::sync::atomic::{AtomicUsize, Ordering};

/// K(x, y) = x(4 − x) + 2y: not monotone in x (largest at x = 2), linear in y.
#[derive(Debug, Default)]
struct Hump {
    calls: AtomicUsize,
}

impl Kernel for Hump {
    fn rate(&self, x: f64, y: f64) -> f64 {
        self.calls.fetch_add(1, Ordering::Relaxed);
        x * (4.0 - x) + 2.0 * y
    }
    fn name(&self) -> &str {
        "hump"
    }
}

/// The default bound samples the box on a 9 × 9 grid including its edges:
/// on [0, 4] × [1, 3] the grid holds x = 2 (the maximum in x) and y = 3, so
/// the bound is 1.5 × (4 + 6) = 15; on [1, 1.5] × [2, 2.5] the largest grid
/// value is at the corner (1.5, 2.5): 1.5 × (3.75 + 5) = 13.125.
#[test]
fn default_bound_by_hand() {
    let k = Hump::default();
    assert_eq!(k.bound((0.0, 4.0), (1.0, 3.0)), 15.0);
    assert_eq!(k.bound((1.0, 1.5), (2.0, 2.5)), 13.125);
    // and on a box of one point, 1.5 × the value there
    assert_eq!(k.bound((3.0, 3.0), (0.5, 0.5)), 1.5 * 4.0);
}

/// The recorder returns the points it was asked for (repeats included) and
/// answers 1 to each.
#[test]
fn recorder_returns_the_points_asked_for() {
    let r = Recorder::default();
    assert_eq!(r.rate(1.0, 2.0), 1.0);
    assert_eq!(r.rate(3.5, 0.5), 1.0);
    assert_eq!(r.rate(1.0, 2.0), 1.0);
    let mut points = r.into_points();
    points.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(points, vec![(1.0, 2.0), (1.0, 2.0), (3.5, 0.5)]);
    assert!(Recorder::default().into_points().is_empty());
}

/// A table holds each distinct point once, answers the kernel's value there
/// and passes any other point to the kernel.
#[test]
fn tabulated_holds_distinct_points_and_the_kernels_values() {
    let k = Hump::default();
    let points = vec![(1.0, 2.0), (2.0, 1.0), (1.0, 2.0), (0.5, 0.5)];
    let table = Tabulated::new(&k, points);
    assert_eq!(table.len(), 3);
    assert!(!table.is_empty());
    // one evaluation per distinct point
    assert_eq!(k.calls.load(Ordering::Relaxed), 3);
    assert_eq!(table.rate(1.0, 2.0), 7.0);
    assert_eq!(table.rate(2.0, 1.0), 6.0);
    assert_eq!(table.rate(0.5, 0.5), 2.75);
    assert_eq!(k.calls.load(Ordering::Relaxed), 3);
    // a point outside the table is asked of the kernel
    assert_eq!(table.rate(3.0, 1.0), 5.0);
    assert_eq!(k.calls.load(Ordering::Relaxed), 4);
    assert_eq!(table.name(), "hump");
    let empty = Tabulated::new(&k, Vec::new());
    assert_eq!(empty.len(), 0);
    assert!(empty.is_empty());
}

/// The kernel matrix of a grid has one row per bin.
#[test]
fn kernel_matrix_size() {
    let grid = MassGrid::new(
        GridSpec {
            exact_below: 4,
            bins_per_decade: 2,
            max_mass: None,
        },
        100.0,
    )
    .unwrap();
    let m = KernelMatrix::at_pivots(&BuiltinKernel::Sum, &grid);
    assert_eq!(m.len(), grid.len());
    assert!(m.len() > 4);
    assert!(!m.is_empty());
}

/// A user kernel declares no degree of homogeneity unless it says so (the
/// scaled tables would otherwise treat K(cx, cy) = K(x, y), which `Hump`
/// is not: K(2, 2) = 8 against K(1, 1) = 5); a built-in homogeneous kernel
/// declares its own.
#[test]
fn a_user_kernel_has_no_homogeneity_degree_by_default() {
    let k = Hump::default();
    assert_eq!(k.homogeneity_degree(), None);
    assert_eq!((k.rate(1.0, 1.0), k.rate(2.0, 2.0)), (5.0, 8.0));
    assert_eq!(BuiltinKernel::Sum.homogeneity_degree(), Some(1.0));
}
