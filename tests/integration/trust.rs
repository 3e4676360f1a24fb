//! Every fit says whether it can be trusted; a fit that cannot be made does
//! not take the others with it; gelling parameter sets get one behaviour.

use crate::common::smolsed;
use serde_json::Value;
use std::path::Path;

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn ok(o: &std::process::Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn reasons(e: &Value, key: &str) -> String {
    e[key]["reasons"].to_string()
}

/// τ over x ∈ [100, 1000] of the default run lies in bins at round-off
/// (counts ~1e-18, below atol = 1e-12): it is fitted (τ ≈ 14.8 on 3 bins)
/// and flagged, while the default window's τ is trusted.
#[test]
fn tau_on_round_off_bins_is_flagged_and_the_default_window_is_not() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    ok(&smolsed(t, &["run", "--out", "d"]));
    let out = ok(&smolsed(t, &["analyze", "d"]));
    let e = json(&t.join("d/exponents.json"));
    assert_eq!(e["tau_trust"]["ok"], true, "{out}");
    assert_eq!(e["tail_trust"]["ok"], true, "{out}");
    assert_eq!(e["tau_predicted_regime"], "mu=0");
    let o = smolsed(t, &["analyze", "d", "--tau-window", "100:1000"]);
    let out = ok(&o);
    let e = json(&t.join("d/exponents.json"));
    assert_eq!(e["tau_trust"]["fitted"], true);
    assert_eq!(e["tau_trust"]["ok"], false);
    let r = reasons(&e, "tau_trust");
    assert!(r.contains("noise floor"), "{r}");
    assert!(r.contains("only 3 bins"), "{r}");
    assert!(r.contains("x ≪ 1"), "{r}");
    // said in the terminal too, and in one warning line
    assert!(out.contains("noise floor"), "{out}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("not trusted: tau"), "{err}");
}

/// A run that ends at s ≈ 11 (`--times 1,2,4`) has its default τ window at
/// x ∈ [0.55, 5.5] (m from 6 to 60): not small x, and said so.
#[test]
fn a_tau_window_outside_small_x_is_flagged() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    ok(&smolsed(t, &["run", "--times", "1,2,4", "--out", "y"]));
    ok(&smolsed(t, &["analyze", "y"]));
    let e = json(&t.join("y/exponents.json"));
    let w = e["tau_window"][1].as_f64().unwrap();
    assert!(w > 1.0, "window {w}");
    assert_eq!(e["tau_trust"]["ok"], false);
    assert!(reasons(&e, "tau_trust").contains("x ≪ 1"));
    // two intervals: λ without an error estimate, flagged as such
    assert_eq!(e["growth_trust"]["ok"], false);
}

/// Two outputs: the growth law (three needed) is null with its reason and
/// everything else is fitted; exit 0.
#[test]
fn two_outputs_give_every_fit_but_the_growth_law() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    ok(&smolsed(
        t,
        &["run", "--s-values", "50,100", "--out", "two"],
    ));
    let o = smolsed(t, &["analyze", "two"]);
    let out = ok(&o);
    let e = json(&t.join("two/exponents.json"));
    assert!(e["tau"].as_f64().is_some(), "{e}");
    assert!(e["theta"].as_f64().is_some(), "{e}");
    assert!(e["collapse_spread"].as_f64().is_some(), "{e}");
    assert!(e["lambda_growth"].is_null(), "{e}");
    assert!(e["tau_predicted"].is_null(), "{e}");
    assert_eq!(e["growth_trust"]["fitted"], false);
    assert!(reasons(&e, "growth_trust").contains("at least 3"));
    assert!(out.contains("lambda = none"), "{out}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("growth"));
    // and plot draws it
    ok(&smolsed(t, &["plot", "two"]));
    assert!(t.join("two/figures/phi_collapse.png").is_file());
}

/// A distribution.csv cut short is refused as truncated, naming the file.
#[test]
fn a_truncated_distribution_is_refused_as_such() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    ok(&smolsed(
        t,
        &["run", "--s-values", "50,100,200", "--out", "r"],
    ));
    let path = t.join("r/distribution.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // cut the file inside the last output (s = 200), at the bin of mass 200
    // (x = 1): the tail, a third of the mass, is gone
    let last_t = lines.last().unwrap().split(',').next().unwrap();
    let keep = lines
        .iter()
        .position(|l| {
            let c: Vec<&str> = l.split(',').collect();
            c[0] == last_t && c[4].parse::<f64>().unwrap() > 200.0
        })
        .unwrap();
    std::fs::write(&path, lines[..keep].join("\n") + "\n").unwrap();
    let o = smolsed(t, &["analyze", "r"]);
    crate::common::assert_one_line_refusal(&o, "distribution.csv is truncated", &"truncated");
    // an output missing altogether
    let first_t = lines[1].split(',').next().unwrap();
    let only_first: Vec<&str> = std::iter::once(lines[0])
        .chain(
            lines[1..]
                .iter()
                .copied()
                .filter(|l| l.starts_with(first_t)),
        )
        .collect();
    std::fs::write(&path, only_first.join("\n") + "\n").unwrap();
    let o = smolsed(t, &["analyze", "r"]);
    crate::common::assert_one_line_refusal(&o, "truncated", &"one output");
}

/// A collapse window that misses the data says so (not "0 usable bins"),
/// and the other fits are written.
#[test]
fn a_collapse_window_that_misses_the_data_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    ok(&smolsed(
        t,
        &["run", "--s-values", "50,100,200", "--out", "r"],
    ));
    let o = smolsed(t, &["analyze", "r", "--collapse-window", "1e-300:1e300"]);
    ok(&o);
    let e = json(&t.join("r/exponents.json"));
    assert!(e["collapse_spread"].is_null());
    let r = reasons(&e, "collapse_trust");
    assert!(r.contains("misses the data"), "{r}");
    assert!(!r.contains("0 usable bins"), "{r}");
    assert!(e["tau"].as_f64().is_some());
}

/// A particle run too small for the default d_f window: the rest is
/// analysed, and the window is named as a mass.
#[test]
fn a_failed_df_fit_names_its_mass_window_and_spares_the_rest() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    ok(&smolsed(
        t,
        &[
            "particles",
            "--monomers",
            "3000",
            "--s-values",
            "5,10,20",
            "--out",
            "p",
        ],
    ));
    let out = ok(&smolsed(t, &["analyze", "p", "--df-window", "10:30.7"]));
    let e = json(&t.join("p/exponents.json"));
    assert!(e["tau"].as_f64().is_some(), "{e}");
    let r = reasons(&e, "df_trust");
    assert!(r.contains("m ∈ ["), "{r}");
    assert!(!r.contains("x ∈"), "{r}");
    assert!(out.contains("d_f = none"), "{out}");
    // the particle simulation has no kernel: its τ prediction says so
    assert_eq!(e["tau_predicted_trust"]["ok"], false);
}

/// ν > 1 (α = 1 at the default d_f = 3, or d_f = 1.5): without a cap the
/// ODE refuses in one line naming ν, the cause and
/// --max-mass (not "mass not conserved", not s = −3.37e3); with a cap it
/// runs, the warning in run.json; the MC warns that N is its cap; theory
/// has no d_f*.
#[test]
fn instantly_gelling_parameters_get_one_behaviour() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    for args in [
        &["run", "--alpha", "1", "--out", "never"][..],
        &["run", "--df", "1.5", "--out", "never"],
        &[
            "run", "--alpha", "1", "--method", "rodas4", "--out", "never",
        ],
    ] {
        let o = smolsed(t, args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        let last = err.lines().last().unwrap();
        assert!(
            last.contains("gel instantly") && last.contains("--max-mass"),
            "{err}"
        );
        assert!(!last.contains("s = -"), "{err}");
        // the refusal is the only line: it names ν itself, so the problem's
        // warnings (printed before a run that goes) are not repeated above it
        assert!(
            last.contains("nu = max(") && err.trim_end().lines().count() == 1,
            "{err}"
        );
        assert!(!t.join("never").exists());
    }
    let o = smolsed(
        t,
        &[
            "run",
            "--alpha",
            "1",
            "--max-mass",
            "1e4",
            "--s-values",
            "20,50",
            "--out",
            "capped",
        ],
    );
    ok(&o);
    let meta = json(&t.join("capped/run.json"));
    assert!(
        meta["warnings"].to_string().contains("gel instantly"),
        "{meta}"
    );
    let o = smolsed(
        t,
        &[
            "mc",
            "--alpha",
            "1",
            "--particles",
            "2000",
            "--runs",
            "2",
            "--s-values",
            "5,10",
            "--out",
            "mc",
        ],
    );
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("depend on N"));
    let meta = json(&t.join("mc/run.json"));
    assert!(
        meta["warnings"].to_string().contains("gel instantly"),
        "{meta}"
    );
    let o = smolsed(t, &["theory", "--alpha", "1", "--json"]);
    let r: Value = serde_json::from_slice(ok(&o).as_bytes()).unwrap();
    assert!(r["df_self_consistent"].is_null(), "{r}");
    let out = ok(&smolsed(t, &["theory", "--alpha", "1"]));
    assert!(
        out.contains("none") && out.contains("no d_f solves"),
        "{out}"
    );
}

/// A capped grid that lost 74% of its mass by the last output
/// (`--max-mass 200 --s-values 20,50,100`) gives fits of a truncated
/// system: the fits of the distribution and the growth law are doubtful,
/// naming the loss and the cap; the same run uncapped has no such doubt.
#[test]
fn fits_of_a_run_that_lost_its_mass_are_doubtful() {
    let tmp = tempfile::tempdir().unwrap();
    for (dir, cap) in [("capped", Some("200")), ("free", None)] {
        let mut args = vec!["run", "--s-values", "20,50,100", "--out", dir];
        if let Some(c) = cap {
            args.extend_from_slice(&["--max-mass", c]);
        }
        ok(&smolsed(tmp.path(), &args));
        ok(&smolsed(tmp.path(), &["analyze", dir]));
        let e = json(&tmp.path().join(dir).join("exponents.json"));
        for key in ["tail_trust", "collapse_trust", "growth_trust", "tau_trust"] {
            let why = reasons(&e, key);
            let doubted = why.contains("left the grid past its largest mass");
            if cap.is_some() {
                assert!(doubted && why.contains("73.8%"), "{dir} {key}: {why}");
                assert_eq!(e[key]["ok"], false, "{dir} {key}");
            } else {
                assert!(!doubted, "{dir} {key}: {why}");
            }
        }
    }
}
