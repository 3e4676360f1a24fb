//! `smolsed mc`: agreement with `smolsed run`, reproducibility, bad input.

use crate::common::smolsed_with_threads as smolsed;
use std::path::Path;

fn csv(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// ODE and MC for diffsed (α = 0.55 and 0.45, self-consistent d_f, rods):
/// t(s), M0 and the binned distribution agree within the MC's standard
/// errors up to s = 10³. With 10⁵ clusters × 8 runs the SE of t is 0.45% at
/// s = 20, so |z| < 4 lets through at most 1.8% in t there (a kernel off by
/// 2.7% fails with 97% probability); the quick validation's ode-vs-mc case,
/// with 2·10⁵ × 8, is the 2% detector.
#[test]
fn ode_and_mc_agree_for_diffsed() {
    let tmp = tempfile::tempdir().unwrap();
    for alpha in ["0.55", "0.45"] {
        let s = "20,50,150,400,1000";
        let common = ["--alpha", alpha, "--s-values", s];
        let ode = format!("ode-{alpha}");
        let mc = format!("mc-{alpha}");
        let mut a = vec!["run", "--out", &ode];
        a.extend(common);
        assert!(smolsed(tmp.path(), &a, None).status.success());
        let mut a = vec!["mc", "--out", &mc];
        a.extend(common);
        let o = smolsed(tmp.path(), &a, None);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let m_ode = csv(&tmp.path().join(&ode).join("moments.csv"));
        let m_mc = csv(&tmp.path().join(&mc).join("moments.csv"));
        assert_eq!(m_ode.len(), 5);
        assert_eq!(m_mc.len(), 5);
        for (o, m) in m_ode.iter().zip(&m_mc) {
            // columns: t,m0,m1,m2,s,m0_se,m1_se,m2_se,s_se,t_se
            let z_t = (o[0] - m[0]) / m[9];
            let z_m0 = (o[1] - m[1]) / m[5];
            assert!(
                z_t.abs() < 4.0 && z_m0.abs() < 4.0,
                "α={alpha} s={}: z(t) = {z_t:.2}, z(M0) = {z_m0:.2}",
                o[4]
            );
            // M2 = s·M1 at equal s is fixed by the output, not a test; the
            // conservation of mass is: the same M1 in both engines, in every run
            assert!(
                (o[2] / m[2] - 1.0).abs() < 1e-9 && m[6] <= 1e-12 * m[2],
                "M1: ODE {}, MC {} ± {}",
                o[2],
                m[2],
                m[6]
            );
        }
        let d_ode = csv(&tmp.path().join(&ode).join("distribution.csv"));
        let d_mc = csv(&tmp.path().join(&mc).join("distribution.csv"));
        let (mut compared, mut outliers) = (0, 0);
        for m in &d_mc {
            // t,bin,m_lo,m_hi,m,count,density,count_se — match by output index and bin
            let se = m[7];
            if se <= 0.0 || m[5] <= 0.0 {
                continue;
            }
            let out_index = m_mc.iter().position(|r| r[0] == m[0]).unwrap();
            let t_ode = m_ode[out_index][0];
            if let Some(o) = d_ode.iter().find(|o| o[0] == t_ode && o[1] == m[1]) {
                compared += 1;
                if ((o[5] - m[5]) / se).abs() > 5.0 {
                    outliers += 1;
                }
            }
        }
        assert!(compared > 100, "α={alpha}: only {compared} bins compared");
        assert!(
            outliers * 50 <= compared,
            "α={alpha}: {outliers} of {compared} bins beyond 5 SE"
        );
    }
}

#[test]
fn same_seed_same_files_whatever_the_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let args = |out: &'static str, seed: &'static str| {
        vec![
            "mc",
            "--particles",
            "20000",
            "--runs",
            "4",
            "--s-values",
            "20,50",
            "--seed",
            seed,
            "--out",
            out,
        ]
    };
    assert!(
        smolsed(tmp.path(), &args("a", "5"), Some("1"))
            .status
            .success()
    );
    assert!(
        smolsed(tmp.path(), &args("b", "5"), Some("2"))
            .status
            .success()
    );
    assert!(
        smolsed(tmp.path(), &args("c", "6"), Some("2"))
            .status
            .success()
    );
    for f in ["moments.csv", "distribution.csv"] {
        let a = std::fs::read(tmp.path().join("a").join(f)).unwrap();
        let b = std::fs::read(tmp.path().join("b").join(f)).unwrap();
        let c = std::fs::read(tmp.path().join("c").join(f)).unwrap();
        assert_eq!(a, b, "{f} differs between 1 and 2 threads");
        assert_ne!(a, c, "{f} is the same for two seeds");
    }
}

#[test]
fn mc_bad_input_gets_one_line_exit_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--particles", "0"], "particles"),
        // it once returned t = 0 and M0/n0 = 0.96 at s = 20 with exit 0
        (&["--n0", "1e306"], "n0 = 1e306 is outside"),
        (&["--n0", "1e-305"], "n0 = 1e-305 is outside"),
        (&["--particles", "-5"], "particles"),
        (&["--runs", "0"], "runs"),
        (&["--runs", "-1"], "runs"),
        (&["--runs", "1000000000"], "runs"),
        (&["--particles", "10000000000"], "particles"),
        (
            &["--particles", "1000", "--s-values", "2000"],
            "cannot exceed the total mass",
        ),
        (&["--method", "rodas4"], "does not apply to smolsed mc"),
        (&["--max-mass", "100"], "does not apply to smolsed mc"),
        (&["--alpha", "nan"], "alpha"),
        (&["--kernel", "nope"], "unknown kernel"),
        (&["--s-values", "1.0"], "below the initial s"),
        (&["--init", "monodisperse"], "never evolves"),
    ];
    crate::common::assert_refused(tmp.path(), "mc", cases);
    // the run command refuses the Monte Carlo's flags
    let o = smolsed(
        tmp.path(),
        &["run", "--particles", "10", "--out", "never"],
        None,
    );
    assert_eq!(o.status.code(), Some(2));
}

/// Too few particles for the last s-value: the runs stop cleanly below 100
/// clusters, the outputs reached are written, run.json says why, and the
/// exit status says the run is incomplete (3) unless `--allow-partial`.
#[test]
fn too_few_clusters_stop_cleanly_with_a_message() {
    let tmp = tempfile::tempdir().unwrap();
    let args = |out: &'static str| {
        vec![
            "mc",
            "--particles",
            "1000",
            "--s-values",
            "20,500",
            "--out",
            out,
        ]
    };
    let o = smolsed(tmp.path(), &args("few"), None);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("fell below 100 clusters") && err.contains("incomplete"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("few/run.json")).unwrap())
            .unwrap();
    assert_eq!(meta["stop_reason"], "too-few-clusters");
    assert_eq!(meta["outputs"], 1);
    let moments = std::fs::read_to_string(tmp.path().join("few/moments.csv")).unwrap();
    assert_eq!(moments.lines().count(), 2);
    let mut accepted = args("accepted");
    accepted.push("--allow-partial");
    let o = smolsed(tmp.path(), &accepted, None);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("fell below 100 clusters"));
}
