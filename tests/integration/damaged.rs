//! Nothing wrong exits 0: lossy and coarse runs warn, impossible tolerances
//! are refused, damaged or mixed run directories are refused or their fits
//! absent with the reason, and the documented units hold.

use crate::common::{assert_one_line_refusal, assert_refused, smolsed};
use serde_json::Value;
use std::path::Path;

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn ok(o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{err}");
    err
}

/// A capped grid that loses mass says so on stderr and in run.json: the sum
/// kernel to t = 5 under a largest mass of 1000 loses most of its mass
/// (M2 = e^{2t} would reach s = 2·10⁴ past the cap).
#[test]
fn mass_lost_past_a_capped_grid_is_warned_of() {
    let tmp = tempfile::tempdir().unwrap();
    let err = ok(&smolsed(
        tmp.path(),
        &[
            "run",
            "--kernel",
            "sum",
            "--init",
            "monodisperse",
            "--times",
            "1,3,5",
            "--max-mass",
            "1000",
            "--out",
            "sum",
        ],
    ));
    assert!(
        err.contains("of the mass had left the grid past its largest mass 1000")
            && err.contains("--max-mass"),
        "{err}"
    );
    let meta = json(&tmp.path().join("sum/run.json"));
    let lost = meta["conservation"]["mass_past_top_fraction"]
        .as_f64()
        .unwrap();
    assert!(lost > 0.3, "{lost}");
    let warnings = meta["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("`max_mass`")),
        "{warnings:?}"
    );
    // a run that keeps its mass says nothing
    let err = ok(&smolsed(
        tmp.path(),
        &[
            "run",
            "--kernel",
            "sum",
            "--init",
            "monodisperse",
            "--times",
            "1",
            "--out",
            "whole",
        ],
    ));
    assert!(!err.contains("warning"), "{err}");
}

/// Grids and tolerances far outside the validated range warn with the
/// measured error of the nearest validated case, or are refused.
#[test]
fn coarse_grids_warn_and_impossible_tolerances_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let err = ok(&smolsed(
        tmp.path(),
        &[
            "run",
            "--bins-per-decade",
            "2",
            "--s-values",
            "20,50",
            "--out",
            "b2",
        ],
    ));
    assert!(
        err.contains("2 bins per decade is below the coarsest grid the report card validates")
            && err.contains("+0.70%")
            && err.contains("--bins-per-decade"),
        "{err}"
    );
    assert_refused(
        tmp.path(),
        "run",
        &[
            (&["--atol", "1"], "--atol"),
            (&["--atol", "0.01", "--n0", "2"], "comparable to the counts"),
        ],
    );
    let err = ok(&smolsed(
        tmp.path(),
        &[
            "run",
            "--atol",
            "1e-6",
            "--s-values",
            "20",
            "--out",
            "loose",
        ],
    ));
    assert!(err.contains("--atol") && err.contains("far above"), "{err}");
}

/// A directory whose distribution lost or repeated a bin row, or whose
/// files come from two runs, is refused naming what is wrong.
#[test]
fn damaged_or_mixed_run_directories_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    ok(&smolsed(
        tmp.path(),
        &["run", "--s-values", "20,50,150", "--out", "ode"],
    ));
    ok(&smolsed(
        tmp.path(),
        &[
            "mc",
            "--particles",
            "20000",
            "--runs",
            "2",
            "--s-values",
            "20,50",
            "--seed",
            "3",
            "--out",
            "mc",
        ],
    ));
    let dist = std::fs::read_to_string(tmp.path().join("ode/distribution.csv")).unwrap();
    let lines: Vec<&str> = dist.lines().collect();
    let damaged = [
        // a row deleted from the middle of an output
        [&lines[..40], &lines[41..]].concat().join("\n") + "\n",
        // a row repeated
        [&lines[..41], &lines[40..]].concat().join("\n") + "\n",
    ];
    for (k, text) in damaged.iter().enumerate() {
        let dir = tmp.path().join(format!("d{k}"));
        std::fs::create_dir_all(&dir).unwrap();
        for f in ["run.json", "moments.csv"] {
            std::fs::copy(tmp.path().join("ode").join(f), dir.join(f)).unwrap();
        }
        std::fs::write(dir.join("distribution.csv"), text).unwrap();
        let o = smolsed(tmp.path(), &["analyze", dir.to_str().unwrap()]);
        assert_one_line_refusal(&o, "distribution.csv", &k);
        assert!(!dir.join("exponents.json").exists());
    }
    // run.json records the digests of its tables: an edited row is seen
    // even where it keeps the bins whole
    let dir = tmp.path().join("edited");
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["run.json", "moments.csv"] {
        std::fs::copy(tmp.path().join("ode").join(f), dir.join(f)).unwrap();
    }
    std::fs::write(
        dir.join("distribution.csv"),
        dist.replacen("e-1,", "e-2,", 1),
    )
    .unwrap();
    let o = smolsed(tmp.path(), &["analyze", dir.to_str().unwrap()]);
    assert_one_line_refusal(&o, "is not the file this run wrote", &"edited");
    // the MC's run.json beside the ODE's tables
    let dir = tmp.path().join("mixed");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(tmp.path().join("mc/run.json"), dir.join("run.json")).unwrap();
    for f in ["moments.csv", "distribution.csv"] {
        std::fs::copy(tmp.path().join("ode").join(f), dir.join(f)).unwrap();
    }
    let o = smolsed(tmp.path(), &["analyze", dir.to_str().unwrap()]);
    assert_one_line_refusal(&o, "different runs", &"mixed");
    // without recorded digests (an older run), the engine's columns tell
    let meta = json(&dir.join("run.json"));
    let mut meta = meta.as_object().unwrap().clone();
    meta.remove("files");
    std::fs::write(dir.join("run.json"), serde_json::to_string(&meta).unwrap()).unwrap();
    let o = smolsed(tmp.path(), &["analyze", dir.to_str().unwrap()]);
    assert_one_line_refusal(&o, "different runs", &"mixed, no digests");
}

/// A particle directory without clusters.csv (or projections.csv) is
/// analysed with d_f (the aspect ratio) absent and the reason in its trust
/// record, and no table of an earlier analysis is left to be drawn;
/// projections with an aspect ratio above 1 are refused.
#[test]
fn missing_particle_tables_leave_their_fits_absent_with_the_reason() {
    let tmp = tempfile::tempdir().unwrap();
    ok(&smolsed(
        tmp.path(),
        &[
            "particles",
            "--monomers",
            "20000",
            "--runs",
            "2",
            "--s-values",
            "10,20,40",
            "--seed",
            "2",
            "--out",
            "p",
        ],
    ));
    let p = tmp.path().join("p");
    ok(&smolsed(
        tmp.path(),
        &["analyze", "p", "--df-window", "5:200"],
    ));
    assert!(p.join("fractal.csv").is_file() && p.join("aspect.csv").is_file());
    let projections = std::fs::read_to_string(p.join("projections.csv")).unwrap();
    std::fs::remove_file(p.join("clusters.csv")).unwrap();
    std::fs::remove_file(p.join("projections.csv")).unwrap();
    let err = ok(&smolsed(tmp.path(), &["analyze", "p"]));
    assert!(err.contains("not trusted"), "{err}");
    let e = json(&p.join("exponents.json"));
    assert!(e["df"].is_null() && e["aspect_ratio"].is_null());
    for key in ["df_trust", "aspect_ratio_trust"] {
        assert_eq!(e[key]["fitted"], false, "{key}");
        let why = e[key]["reasons"][0].as_str().unwrap();
        assert!(why.contains("is missing from the run directory"), "{why}");
    }
    assert!(!p.join("fractal.csv").exists() && !p.join("aspect.csv").exists());
    // plot draws from this analysis: no d_f figure comes from the removed table
    std::fs::remove_dir_all(p.join("figures")).ok();
    ok(&smolsed(tmp.path(), &["plot", "p"]));
    assert!(!p.join("figures/local_df.png").exists());
    // an aspect ratio above 1 cannot be a projection's
    let bad: String = projections
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if k == 1 {
                let mut f: Vec<String> = l.split(',').map(String::from).collect();
                let n = f.len();
                f[n - 1] = "1.92".into();
                f.join(",")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(p.join("projections.csv"), bad + "\n").unwrap();
    let o = smolsed(tmp.path(), &["analyze", "p"]);
    assert_one_line_refusal(&o, "projections.csv", &"aspect 1.92");
}

/// A scan's summary.csv that is not the summary of its points is refused
/// by plot, naming the point.
#[test]
fn an_edited_scan_summary_is_not_drawn() {
    let tmp = tempfile::tempdir().unwrap();
    ok(&smolsed(
        tmp.path(),
        &[
            "scan",
            "--engine",
            "ode",
            "--alpha",
            "0.55,0.6",
            "--s-values",
            "20,50,150",
            "--out",
            "s",
        ],
    ));
    ok(&smolsed(tmp.path(), &["plot", "s"]));
    let path = tmp.path().join("s/summary.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // a point's row gone
    std::fs::write(&path, lines[..2].join("\n") + "\n").unwrap();
    let o = smolsed(tmp.path(), &["plot", "s"]);
    assert_one_line_refusal(&o, "is not the summary of the scan's points", &"row gone");
    // a value edited
    std::fs::write(&path, text.replacen("0.55,", "0.57,", 1)).unwrap();
    let o = smolsed(tmp.path(), &["plot", "s"]);
    assert_one_line_refusal(&o, "alpha-0.550", &"value edited");
}

/// An output directory that cannot be made is refused before anything is
/// computed, with exit 2: a run's, a scan's, and validate's two roots.
#[test]
fn an_output_under_a_file_is_refused_before_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("afile"), "x").unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["run", "--out", "afile/sub"], "is not a directory"),
        (
            &[
                "scan",
                "--alpha",
                "0.55,0.6",
                "--s-values",
                "20",
                "--out",
                "afile/sub",
            ],
            "is not a directory",
        ),
        (
            &["validate", "exact", "--quick", "--out", "afile/sub"],
            "--out afile/sub: cannot be used as a directory: afile is not a directory",
        ),
        (
            &["validate", "exact", "--quick", "--work", "afile/sub"],
            "--work afile/sub: cannot be used as a directory: afile is not a directory",
        ),
    ];
    for (args, needle) in cases {
        let o = smolsed(tmp.path(), args);
        // one line on stderr: no progress or heading before the refusal
        assert_one_line_refusal(&o, needle, &args);
        assert!(
            String::from_utf8_lossy(&o.stdout).is_empty(),
            "{args:?}: it computed first"
        );
    }
}

/// The unit of time of docs/formats.md: the kernel engines integrate dn/dt with the
/// kernel as written, so t is in units of 1/K (the kernel's prefactor):
/// the constant kernel from n0 = 2 follows M0 = n0/(1 + n0 t/2) in plain t.
#[test]
fn the_time_unit_is_the_documented_one() {
    let tmp = tempfile::tempdir().unwrap();
    ok(&smolsed(
        tmp.path(),
        &[
            "run",
            "--kernel",
            "constant",
            "--init",
            "monodisperse",
            "--n0",
            "2",
            "--times",
            "0.5,1,4",
            "--out",
            "c",
        ],
    ));
    let m = std::fs::read_to_string(tmp.path().join("c/moments.csv")).unwrap();
    let rows: Vec<Vec<f64>> = m
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    for r in rows {
        let (t, m0) = (r[0], r[1]);
        let exact = 2.0 / (1.0 + t);
        // number is conserved by the scheme: M0 exact to the integrator's
        // rtol 1e-6 (measured 2e-9)
        assert!(
            (m0 - exact).abs() < 1e-7 * exact,
            "t = {t}: {m0} against {exact}"
        );
    }
}

/// The mean-field kernel vanishes where a = α − 1/d_f = 0 (every cluster
/// falls at one speed): the run is refused, and the theory says so rather
/// than naming a shape.
#[test]
fn a_kernel_that_vanishes_on_the_start_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    assert_refused(
        tmp.path(),
        "run",
        &[(&["--alpha", "0.5", "--df", "2"], "zero")],
    );
    let o = smolsed(
        tmp.path(),
        &["theory", "--alpha", "0.5", "--df", "2", "--json"],
    );
    let row: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(row["regime"], "K=0");
    assert_eq!(row["small_x_shape"], "none");
}

/// The second trial's findings: a kernel that vanishes warns with output
/// times too (the s-values are refused); `--force` removes every table of
/// the earlier analysis (tau_s.csv was left); a collapse of no rows or of
/// zero densities is bad input (exit 2), not a numerical failure; a
/// non-whole start mass where every whole mass has its own bin is refused.
#[test]
fn the_second_trial_findings_are_refused_or_warned() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "run", "--alpha", "0.5", "--df", "2", "--times", "1,2", "--out", "k0",
        ],
    );
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing evolves"));
    let meta = std::fs::read_to_string(tmp.path().join("k0/run.json")).unwrap();
    assert!(meta.contains("nothing evolves"));
    for args in [
        &["run", "--s-values", "20,50,150", "--out", "f"][..],
        &["analyze", "f"][..],
        &["run", "--s-values", "20", "--out", "f", "--force"][..],
    ] {
        assert!(smolsed(tmp.path(), args).status.success(), "{args:?}");
    }
    for stale in ["tau_s.csv", "exponents.json", "scaling.csv"] {
        assert!(
            !tmp.path().join("f").join(stale).exists(),
            "{stale} left by --force"
        );
    }
    std::fs::write(tmp.path().join("h.csv"), "level,D,dNdD\n").unwrap();
    std::fs::write(
        tmp.path().join("z.csv"),
        "level,D,dNdD\na,1,0\na,2,0\na,3,0\n",
    )
    .unwrap();
    std::fs::write(tmp.path().join("i.csv"), "m,n\n1.3,0.5\n2,0.5\n").unwrap();
    assert_refused(
        tmp.path(),
        "collapse",
        &[(&["h.csv"], "no data rows"), (&["z.csv"], "dNdD = 0")],
    );
    assert_refused(
        tmp.path(),
        "run",
        &[(&["--init-file", "i.csv"], "whole masses")],
    );
}
