//! The library as a front end uses it: options to problems with typed
//! errors, engine runs in memory, run directories written and read back.

use smolsed_study::run_dir::EngineMeta;
use smolsed_study::{
    McProblem, OdeProblem, ParticleProblem, RunData, RunOptions, StudyError, Windows, analyze,
};

fn sum_kernel() -> RunOptions {
    RunOptions {
        kernel: Some("sum".into()),
        init: Some("monodisperse".into()),
        times: Some(vec![0.5, 1.0, 2.0]),
        ..Default::default()
    }
}

/// The sum kernel's exact moments, M0 = e^{−t} and M2 = e^{2t} (n0 = 1),
/// from an in-memory run; the run directory reads back to the same data.
#[test]
fn an_ode_run_in_memory_matches_the_exact_moments_and_round_trips() {
    let problem = OdeProblem::resolve(&sum_kernel()).unwrap();
    let run = smolsed_study::run_ode(&problem, vec!["test".into()], |_, _| {}).unwrap();
    let m = &run.moments;
    for k in 0..m.len() {
        let t = m.t[k];
        // measured 3.9e-12 (M0) and 6.4e-5 (M2, B = 20 at s = e^{2t} ≤ 55)
        assert!((m.m0[k] / (-t).exp() - 1.0).abs() < 2e-11, "M0 at t = {t}");
        assert!(
            (m.m2[k] / (2.0 * t).exp() - 1.0).abs() < 5e-4,
            "M2 at t = {t}"
        );
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run.save(Some(&dir), false).unwrap();
    let mut back = RunData::load(&dir).unwrap();
    // the directory's run.json records its tables' digests, the run in
    // memory has written none
    assert_eq!(
        back.meta.files.keys().collect::<Vec<_>>(),
        ["distribution.csv", "moments.csv"]
    );
    back.meta.files.clear();
    assert_eq!(back.meta, run.meta);
    // the files print 13 significant digits
    for (a, b) in back.moments.m2.iter().zip(&run.moments.m2) {
        assert!((a / b - 1.0).abs() < 1e-12);
    }
    assert_eq!(back.distribution.len(), run.distribution.len());
    // the analysis of the run in memory equals that of the directory
    let w = Windows::default();
    let (a, b) = (analyze(&run, &w).unwrap(), analyze(&back, &w).unwrap());
    // every number of exponents.json to 1e-9 (the files print 13 digits;
    // measured ≤ 6e-14), a standard error to 1e-6 (a difference of nearly
    // equal sums: measured 5e-8), the rest equal
    let (a, b) = (
        serde_json::to_value(&a.exponents).unwrap(),
        serde_json::to_value(&b.exponents).unwrap(),
    );
    assert_eq!(same_numbers(&a, &b, 1e-9), 0, "{a}\n{b}");
    assert!(a["lambda_growth"].is_number(), "{a}");
}

/// The values of `a` and `b` that differ (numbers beyond `rel` relative,
/// 1000 `rel` under a key ending in `_err`), counted over the whole JSON
/// tree; 0 when they agree.
fn same_numbers(a: &serde_json::Value, b: &serde_json::Value, rel: f64) -> usize {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            usize::from((x - y).abs() > rel * x.abs().max(y.abs()))
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            x.iter().zip(y).map(|(p, q)| same_numbers(p, q, rel)).sum()
        }
        (Value::Object(x), Value::Object(y)) if x.len() == y.len() => x
            .iter()
            .map(|(k, v)| {
                let r = if k.ends_with("_err") { 1e3 * rel } else { rel };
                y.get(k).map_or(1, |w| same_numbers(v, w, r))
            })
            .sum(),
        _ => usize::from(a != b),
    }
}

#[test]
fn options_that_do_not_apply_are_refused_by_name() {
    let with_particles = RunOptions {
        particles: Some(1000),
        ..Default::default()
    };
    match OdeProblem::resolve(&with_particles) {
        Err(StudyError::InvalidParameter { param, message }) => {
            assert_eq!(param, "particles");
            assert!(message.starts_with("particles does not apply"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    let bad_mass = RunOptions {
        max_mass: Some(1.0),
        ..Default::default()
    };
    match OdeProblem::resolve(&bad_mass) {
        Err(StudyError::InvalidParameter { param, .. }) => assert_eq!(param, "max_mass"),
        other => panic!("{other:?}"),
    }
    let few = RunOptions {
        particles: Some(1),
        ..Default::default()
    };
    assert!(matches!(
        McProblem::resolve(&few),
        Err(StudyError::InvalidParameter {
            param: "particles",
            ..
        })
    ));
    let rosettes_mc = RunOptions {
        monomer: Some("rosettes".into()),
        ..Default::default()
    };
    assert!(McProblem::resolve(&rosettes_mc).is_err());
    assert!(ParticleProblem::resolve(&sum_kernel()).is_err());
}

/// α = ½ with d_f = 2: the kernel vanishes and the run is refused as a
/// usage error (the scan records such a point instead of failing).
#[test]
fn a_vanishing_kernel_is_a_usage_error() {
    let o = RunOptions {
        alpha: Some(0.5),
        s_values: Some(vec![20.0]),
        ..Default::default()
    };
    let p = OdeProblem::resolve(&o).unwrap();
    match smolsed_study::run_ode(&p, vec![], |_, _| {}) {
        Err(StudyError::Usage(m)) => assert!(m.contains("collision rate is zero"), "{m}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_monte_carlo_run_in_memory_has_standard_errors() {
    let o = RunOptions {
        particles: Some(5000),
        runs: Some(3),
        s_values: Some(vec![5.0, 10.0]),
        ..Default::default()
    };
    let p = McProblem::resolve(&o).unwrap();
    let run = smolsed_study::run_mc(&p, vec![], &|_, _| {}).unwrap();
    let se = run.moments.se.as_ref().unwrap();
    assert_eq!(run.moments.len(), 2);
    assert!(se.t.iter().all(|&v| v > 0.0 && v.is_finite()));
    match &run.meta.engine {
        EngineMeta::Mc(m) => assert_eq!(m.parameters.runs, 3),
        other => panic!("{other:?}"),
    }
}

/// A spectrum start's system as built, against counts by hand: rosettes
/// of arm k (three rods of length k, mass 3k in rod length, k in monomer
/// units) from `exponential:3`, each whole mass within one primary of its
/// share N p_k, p_k = q^{k−1}(1 − q), q = e^{−1/3}: the built system's s
/// (its clusters' own M2/M1 over the mass unit 3) is the hand s0 to
/// rounding, and the primaries' speeds differ, so it can run. A rosette
/// of mass k instead of 3k would give s0/3. A dimensionless table of
/// numbers per unit volume sets n0 (the volume N/n0), as for the MC.
#[test]
fn a_spectrum_start_builds_the_primaries_it_counts() {
    use smolsed_study::engines::particles::RunState;
    let n = 5000usize;
    let o = RunOptions {
        monomers: Some(n as i64),
        monomer: Some("rosettes".into()),
        init: Some("exponential:3".into()),
        s_values: Some(vec![20.0]),
        ..Default::default()
    };
    let plan = ParticleProblem::resolve(&o).unwrap();
    let q = (-1.0f64 / 3.0).exp();
    let shares: Vec<f64> = (1..=200)
        .map(|k| n as f64 * q.powi(k - 1) * (1.0 - q))
        .collect();
    let mut counts: Vec<usize> = shares.iter().map(|s| s.floor() as usize).collect();
    let mut order: Vec<usize> = (0..shares.len()).collect();
    order.sort_by(|&a, &b| {
        (shares[b] - shares[b].floor())
            .total_cmp(&(shares[a] - shares[a].floor()))
            .then(b.cmp(&a))
    });
    let left = n - counts.iter().sum::<usize>();
    for &k in order.iter().take(left) {
        counts[k] += 1;
    }
    let (m1, m2) = counts
        .iter()
        .enumerate()
        .fold((0.0, 0.0), |(a, b), (k, &c)| {
            let m = (k + 1) as f64;
            (a + c as f64 * m, b + c as f64 * m * m)
        });
    let state = RunState::new(&plan, 0).unwrap();
    assert!(
        (plan.s0() / (m2 / m1) - 1.0).abs() < 1e-14,
        "{} {}",
        plan.s0(),
        m2 / m1
    );
    assert!(
        (state.s(&plan) / (m2 / m1) - 1.0).abs() < 1e-12,
        "built s {} against {}",
        state.s(&plan),
        m2 / m1
    );
    assert_eq!(plan.total_mass(), m1);
    // numbers per unit volume summing to 4: n0 = 4, the volume N/4
    let tmp = tempfile::tempdir().unwrap();
    let table = tmp.path().join("start.csv");
    std::fs::write(&table, "m,n\n1,2\n3,2\n").unwrap();
    let o = RunOptions {
        monomers: Some(1000),
        init_file: Some(smolsed_study::options::PathOption(table)),
        s_values: Some(vec![5.0]),
        ..Default::default()
    };
    let plan = ParticleProblem::resolve(&o).unwrap();
    assert_eq!(plan.n0, 4.0);
    assert_eq!(plan.volume(), 250.0);
    assert_eq!(plan.initial_counts(), vec![(1, 500), (3, 500)]);
}

/// The mass–dimension relation fitted on a rosette run's projections
/// (`physical::size_from_particle_run`, what `--size-from` reads) is a
/// least-squares line of ln m on ln D with m in monomer masses (a rosette
/// of arm k is k monomer masses, 3k rod lengths): so its sizes of the
/// projected clusters' own masses have the mean ln(size/D_max) of zero that
/// the normal equations give, to round-off. A mass left in rod lengths, or
/// scaled the wrong way, moves it by ln 3 / b or ln 9 / b (0.5–1.1).
#[test]
fn the_size_fitted_on_rosettes_reproduces_their_projections_on_average() {
    let o = RunOptions {
        monomers: Some(3000),
        monomer: Some("rosettes".into()),
        s_values: Some(vec![4.0, 10.0]),
        ..Default::default()
    };
    let run = crate::particles_in_memory(&o);
    let tmp = tempfile::tempdir().unwrap();
    let dir = run.save(Some(&tmp.path().join("r")), false).unwrap();
    let size = smolsed_study::physical::size_from_particle_run(&dir).unwrap();
    let p = &run.particles.as_ref().unwrap().projections;
    let logs: Vec<f64> = (0..p.len())
        .filter(|&k| p.d_max[k] > 0.0)
        .map(|k| (size.size(p.mass[k] / 3.0) / p.d_max[k]).ln())
        .collect();
    assert!(logs.len() > 50, "{} projections", logs.len());
    let mean = logs.iter().sum::<f64>() / logs.len() as f64;
    eprintln!(
        "mean ln(size/D_max) = {mean:e} over {} projections",
        logs.len()
    );
    assert!(mean.abs() < 1e-11, "mean ln(size/D_max) = {mean:e}");
    // and the relation is not the model's: it was fitted (b is the slope)
    assert!(matches!(
        size,
        smolsed_study::physical::SizeOfMass::Fitted { .. }
    ));
}
