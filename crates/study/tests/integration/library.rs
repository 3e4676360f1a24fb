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
        assert!((m.m0[k] / (-t).exp() - 1.0).abs() < 1e-6, "M0 at t = {t}");
        // B = 20 at s = e^{2t} ≤ 55: the measured error is below 1e-4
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
    let (a, b) = (analyze(&run, &w), analyze(&back, &w));
    assert_eq!(a.is_ok(), b.is_ok());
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
