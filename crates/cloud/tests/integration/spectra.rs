//! Size spectra against closed forms written here, their projection on a
//! mass grid conserving number and mass, tables read from CSV with their
//! refusals, and the mass–dimension fit against exact and noisy samples.

use smolsed_cloud::{
    Air, CloudError, CloudProblem, Crystal, Frame, Habit, MassDimension, RowProblem, Spectrum,
    Variable, effective_density, fit_mass_dimension,
};
use smolsed_kernel::DragCurve;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// e^{−t} Σ_{k ≥ s} t^k/k!, the lower regularised incomplete gamma of
/// integer order s, summed without cancellation.
fn lower_gamma_series(s: u32, t: f64) -> f64 {
    let mut term = (-t).exp();
    for k in 1..=s {
        term *= t / k as f64;
    }
    let (mut sum, mut k) = (0.0, s);
    while term > 1e-18 * sum || k < s + 5 {
        sum += term;
        k += 1;
        term *= t / k as f64;
    }
    sum
}

/// Exponential N λ e^{−λD}: number in [a, b] = N (e^{−λa} − e^{−λb}),
/// first moment N [(1 + λx) e^{−λx}]_b^a / λ (from 0: N P(2, λx)/λ by its
/// series); gamma with μ = 2: the number below x is N P(3, λx) (series),
/// above it N e^{−λx}(1 + λx + (λx)²/2); log-normal: half the number above
/// the median, mean N x_g e^{s²/2}, second moment N x_g² e^{2s²}.
/// Measured: 5.1e-15 at most (the first moment of the interval at 100–120
/// mean sizes, 10⁻⁴² of N, from differences of Q); the quantiles' numbers
/// 4.3e-16.
#[test]
fn parametric_spectra_against_closed_forms() {
    let (n, lam) = (1e4, 2e4); // 10 per litre, mean size 50 µm
    let e = Spectrum::exponential(Variable::Diameter, n, lam).unwrap();
    let mut worst = 0.0f64;
    for (a, b) in [(0.0, 1e-5), (2e-5, 7e-5), (1e-4, 3e-4), (5e-3, 6e-3)] {
        let num = n * ((-lam * a).exp() - (-lam * b).exp());
        worst = worst.max(rel(e.number_between(a, b), num));
        let m1 = |x: f64| (1.0 + lam * x) * (-lam * x).exp() / lam;
        let want = if a == 0.0 {
            n * lower_gamma_series(2, lam * b) / lam
        } else {
            n * (m1(a) - m1(b))
        };
        worst = worst.max(rel(e.partial_moment(1.0, a, b), want));
    }
    assert!(rel(e.number_between(0.0, f64::INFINITY), n) < 1e-15);
    assert!(rel(e.density(1e-4), n * lam * (-2.0f64).exp()) < 1e-14);
    let g = Spectrum::gamma(Variable::Diameter, n, 2.0, lam).unwrap();
    for x in [1e-6, 5e-5, 2e-4, 1e-3] {
        let t = lam * x;
        let below = n * lower_gamma_series(3, t);
        worst = worst.max(rel(g.number_between(0.0, x), below));
        // the upper tail, from its own closed form (no cancellation)
        let above = n * (-t).exp() * (1.0 + t + t * t / 2.0);
        worst = worst.max(rel(g.number_between(x, f64::INFINITY), above));
    }
    let (xg, sg) = (1e-4, 1.8f64);
    let s = sg.ln();
    let l = Spectrum::log_normal(Variable::Diameter, n, xg, sg).unwrap();
    worst = worst.max(rel(l.number_between(xg, f64::INFINITY), n / 2.0));
    worst = worst.max(rel(
        l.partial_moment(1.0, 0.0, f64::INFINITY),
        n * xg * (s * s / 2.0).exp(),
    ));
    worst = worst.max(rel(
        l.partial_moment(2.0, 0.0, f64::INFINITY),
        n * xg * xg * (2.0 * s * s).exp(),
    ));
    assert!(worst < 2e-14, "spectra against closed forms: {worst:.2e}");
    for u in [0.01, 0.3, 0.5, 0.9, 0.999] {
        for sp in [&e, &g, &l] {
            let x = sp.quantile(u);
            assert!(rel(sp.number_between(0.0, x), u * n) < 2e-15, "{u}");
        }
    }
}

/// Refused parameters.
#[test]
fn spectrum_parameters_refused() {
    assert!(Spectrum::exponential(Variable::Mass, 0.0, 1.0).is_err());
    assert!(Spectrum::exponential(Variable::Mass, 1.0, f64::NAN).is_err());
    assert!(Spectrum::gamma(Variable::Mass, 1.0, -1.0, 1.0).is_err());
    assert!(Spectrum::log_normal(Variable::Diameter, 1.0, 1e-4, 1.0).is_err());
    assert!(Spectrum::log_normal(Variable::Diameter, 1.0, -1e-4, 2.0).is_err());
}

fn cirrus() -> CloudProblem {
    let air = Air::at(228.15, 30000.0).unwrap();
    let crystal = Crystal::new(Habit::Rosette, 100e-6, 30e-6, 917.0).unwrap();
    CloudProblem::new(air, crystal, 1e4, DragCurve::Boehm, None).unwrap()
}

/// Projected on mass cells (integers 1..16, then 20 a decade to 10⁶), the
/// number and mass of every spectrum add up to its totals: ∫ over the
/// cells is ∫ over all masses to rounding, and the totals are the SI
/// totals in model units. Spectra in D go through m = a D^b; in m directly.
/// Measured: 2.2e-16 (number), 2.1e-16 (mass).
#[test]
fn projection_conserves_number_and_mass() {
    let c = cirrus();
    let units = c.units(Frame::MeanField, 1.0);
    let md = c.crystal.mass_dimension();
    let mut edges: Vec<f64> = vec![0.0];
    edges.extend((1..=16).map(|k| k as f64 + 0.5));
    edges.extend((1..=100).map(|i| 16.5 * 10f64.powf(i as f64 / 20.0)));
    edges.push(f64::INFINITY);
    let d1 = c.crystal.max_dimension();
    let table = Spectrum::table(
        Variable::Diameter,
        &[
            (0.5 * d1, 0.0),
            (d1, 4e7),
            (3.0 * d1, 1e7),
            (20.0 * d1, 0.0),
        ],
    )
    .unwrap();
    let m1 = c.crystal.mass();
    let spectra = [
        (
            Spectrum::gamma(Variable::Diameter, 1e4, 1.5, 1.0e4).unwrap(),
            Some(md),
        ),
        (
            Spectrum::log_normal(Variable::Diameter, 1e4, 2.5 * d1, 1.6).unwrap(),
            Some(md),
        ),
        (
            Spectrum::exponential(Variable::Mass, 1e4, 1.0 / (5.0 * m1)).unwrap(),
            None,
        ),
        (table, Some(MassDimension::new(md.a * 1.0, 1.0).unwrap())),
    ];
    let (mut wn, mut wm) = (0.0f64, 0.0f64);
    for (sp, rel_md) in &spectra {
        let model = sp.in_model_units(*rel_md, &units).unwrap();
        let n: f64 = edges.windows(2).map(|w| model.number_in(w[0], w[1])).sum();
        let m: f64 = edges.windows(2).map(|w| model.mass_in(w[0], w[1])).sum();
        wn = wn.max(rel(n, model.total_number()));
        wm = wm.max(rel(m, model.total_mass()));
        assert!(
            rel(
                model.total_number(),
                sp.total_number() / units.number_per_m3
            ) < 1e-15
        );
    }
    assert!(
        wn < 1e-15 && wm < 1e-15,
        "projection: number {wn:.2e}, mass {wm:.2e}"
    );
    assert!(spectra[0].0.in_model_units(None, &units).is_err());
    // the model density is the SI one times the Jacobian: m = a D (b = 1)
    let model = spectra[1].0.in_model_units(Some(md), &units).unwrap();
    let m = 3.0;
    let d = md.diameter(m * units.mass_kg);
    let want = spectra[1].0.density(d) / md.a * units.mass_kg / units.number_per_m3;
    assert!(rel(model.density(m), want) < 1e-14);
}

/// A table's moments against the exact integral of its linear pieces,
/// ∫ x^k (c0 + c1 x) dx = c0 x^{k+1}/(k+1) + c1 x^{k+2}/(k+2) on a wide
/// piece (no cancellation), for k = 0, 1 and the fractal 2.04. Measured:
/// 1.0e-15 (the quadrature over 12 pieces of ratio ≤ 1.5).
#[test]
fn table_moments_against_exact_pieces() {
    let t = Spectrum::table(Variable::Diameter, &[(1e-5, 3e9), (1e-3, 1e7)]).unwrap();
    let (c1, c0) = {
        let s = (1e7 - 3e9) / (1e-3 - 1e-5);
        (s, 3e9 - s * 1e-5)
    };
    for k in [0.0, 1.0, 2.04] {
        let f = |x: f64| c0 * x.powf(k + 1.0) / (k + 1.0) + c1 * x.powf(k + 2.0) / (k + 2.0);
        let want = f(1e-3) - f(1e-5);
        assert!(rel(t.partial_moment(k, 0.0, 1.0), want) < 4e-15, "k = {k}");
    }
    assert_eq!(t.density(1e-6), 0.0);
    assert_eq!(t.density(1e-5), 3e9);
}

/// CSV tables: units in the header converted to SI, comments and blank
/// lines skipped; bad headers and rows refused naming the row.
#[test]
fn csv_tables_and_refusals() {
    let text = "# a measured spectrum\nD [um],dNdD [L^-1 um^-1]\n50, 2\n\n100, 1\n400, 0.01\n";
    let t = Spectrum::from_csv(text).unwrap();
    assert_eq!(t.variable(), Variable::Diameter);
    assert!(rel(t.density(1e-4), 1e9) < 1e-15);
    // trapezoids: (2 + 1)/2 × 50 + (1 + 0.01)/2 × 300 per litre
    assert!(rel(t.total_number(), (75.0 + 151.5) * 1e3) < 1e-14);
    let m = Spectrum::from_csv("m [mg],n [m^-3 mg^-1]\n0.001,5\n0.01,1\n").unwrap();
    assert_eq!(m.variable(), Variable::Mass);
    assert!(rel(m.density(1e-9), 5e6) < 1e-14);
    let si = Spectrum::from_csv("D,dNdD\n1e-5,1e9\n1e-4,1e8\n").unwrap();
    assert_eq!(si.density(1e-4), 1e8);
    let bad = [
        ("D [ft],dNdD [m^-4]\n1,1\n2,1\n", None),
        ("size,count\n1,1\n", None),
        (
            "D [m],dNdD [m^-4]\n1e-5,1\n1e-4,-3\n",
            Some((2, RowProblem::Negative)),
        ),
        (
            "D [m],dNdD [m^-4]\n1e-5,1\n1e-4,nan\n",
            Some((2, RowProblem::NotFinite)),
        ),
        (
            "D [m],dNdD [m^-4]\n1e-5,1\n1e-4,x\n",
            Some((2, RowProblem::NotANumber)),
        ),
        (
            "D [m],dNdD [m^-4]\n1e-5,1\n1e-6,1\n",
            Some((2, RowProblem::NotIncreasing)),
        ),
        (
            "D [m],dNdD [m^-4]\n1e-5,1\n5,1\n",
            Some((
                2,
                RowProblem::OutOfRange {
                    min: 1e-7,
                    max: 1.0,
                },
            )),
        ),
        (
            "D [m],dNdD [m^-4]\n1e-5,inf\n1e-4,1\n",
            Some((1, RowProblem::NotFinite)),
        ),
        ("D [m],dNdD [m^-4]\n1e-5,1\n", None),
        ("D [m],dNdD [m^-4]\n1e-5,0\n1e-4,0\n", None),
    ];
    for (text, want) in bad {
        let e = Spectrum::from_csv(text).expect_err(text);
        let msg = e.to_string();
        assert!(!msg.contains('\n'), "{msg}");
        match (want, &e) {
            (
                Some((row, problem)),
                CloudError::TableRow {
                    row: r, problem: p, ..
                },
            ) => {
                assert_eq!((*r, *p), (row, problem), "{text}");
                assert!(msg.contains(&format!("row {row}")), "{msg}");
            }
            (None, CloudError::TableHeader { .. } | CloudError::TableEmpty { .. }) => {}
            _ => panic!("{text}: {e:?}"),
        }
    }
}

/// A small xorshift generator and Box–Muller normals for the noisy fits.
struct Normal(u64);
impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn sample(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// Exact power-law samples give a and b back (to 1e-13) with zero error; on
/// log-normal noise of 20% the spread of b over 2000 replicate fits is the
/// fit's own error estimate (ratio 1 within the 3% sampling error of a
/// spread from 2000 draws, ×2: 0.94–1.06; measured 0.999), and the mean b
/// is unbiased (measured 1.0 standard errors from 2.04). The effective density's exponent is b − 3 (the paper's
/// −0.96 ⇔ b = 2.04).
#[test]
fn mass_dimension_fits() {
    let truth = MassDimension::new(0.0185, 2.04).unwrap();
    let sizes: Vec<f64> = (0..25).map(|i| 1e-4 * 1.2f64.powi(i)).collect();
    let exact: Vec<(f64, f64)> = sizes.iter().map(|&d| (truth.mass(d), d)).collect();
    let f = fit_mass_dimension(&exact).unwrap();
    assert!(rel(f.relation.b, 2.04) < 1e-13 && rel(f.relation.a, 0.0185) < 1e-12);
    assert!(f.b_err < 1e-12 && f.rms_residual < 1e-12);
    assert!((f.effective_density_exponent().0 + 0.96).abs() < 1e-12);
    let (c, e) = truth.effective_density_law();
    assert!(
        rel(
            c * 2e-3f64.powf(e),
            effective_density(truth.mass(2e-3), 2e-3)
        ) < 1e-14
    );
    let mut rng = Normal(0x9e37_79b9_7f4a_7c15);
    let (mut bs, mut errs) = (Vec::new(), Vec::new());
    for _ in 0..2000 {
        let noisy: Vec<(f64, f64)> = sizes
            .iter()
            .map(|&d| (truth.mass(d) * (0.2 * rng.sample()).exp(), d))
            .collect();
        let f = fit_mass_dimension(&noisy).unwrap();
        bs.push(f.relation.b);
        errs.push(f.b_err);
    }
    let mean = bs.iter().sum::<f64>() / bs.len() as f64;
    let sd = (bs.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / (bs.len() - 1) as f64).sqrt();
    let est = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    assert!(
        (sd / est - 1.0).abs() < 0.06,
        "spread {sd:.4} against the estimate {est:.4}"
    );
    assert!(
        (mean - 2.04).abs() < 3.0 * sd / (bs.len() as f64).sqrt(),
        "mean b {mean}"
    );
    assert!(matches!(
        fit_mass_dimension(&exact[..2]),
        Err(CloudError::TooFewSamples { .. })
    ));
    let mut bad = exact.clone();
    bad[3].0 = -1.0;
    assert!(matches!(
        fit_mass_dimension(&bad),
        Err(CloudError::InvalidSample { index: 3, .. })
    ));
    let same = vec![(1.0, 1e-3); 5];
    assert!(matches!(
        fit_mass_dimension(&same),
        Err(CloudError::TooFewSamples { distinct: 1, .. })
    ));
}
