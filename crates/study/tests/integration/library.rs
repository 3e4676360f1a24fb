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
