//! `smolsed analyze` on real solver output against the exact scaling
//! functions, and `smolsed theory` against the closed forms.

use crate::common::smolsed;
use std::path::Path;

fn exponents(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("exponents.json")).unwrap()).unwrap()
}

fn run_and_analyze(tmp: &Path, name: &str, kernel: &str) -> serde_json::Value {
    let o = smolsed(
        tmp,
        &[
            "run",
            "--kernel",
            kernel,
            "--init",
            "monodisperse",
            "--s-values",
            "10,100,1000,10000",
            "--out",
            name,
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = smolsed(tmp, &["analyze", name]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(tmp.join(name).join("scaling.csv").is_file());
    exponents(&tmp.join(name))
}

fn near(v: &serde_json::Value, key: &str, want: f64, tol: f64) {
    let got = v[key].as_f64().unwrap_or_else(|| panic!("{key} missing"));
    assert!(
        (got - want).abs() <= tol,
        "{key} = {got}, expected {want} ± {tol}"
    );
}

/// Sum kernel at s = 10⁴: φ → x^{−3/2} e^{−x/2}/√(2π), s grows exponentially.
#[test]
fn sum_kernel_output_gives_its_exponents() {
    let tmp = tempfile::tempdir().unwrap();
    let e = run_and_analyze(tmp.path(), "sum", "sum");
    // bounds 3-7× the measured errors (τ −2.3e-3, θ −7.8e-4, δ 3.7e-3,
    // λ −7.5e-6, w −2.0e-5, predicted τ −9.5e-6)
    near(&e, "tau", 1.5, 0.01);
    near(&e, "theta", 1.5, 0.003);
    near(&e, "delta", 0.5, 0.015);
    near(&e, "lambda_growth", 1.0, 5e-5);
    near(&e, "w", 2.0, 1e-4);
    near(&e, "tau_predicted", 1.5, 5e-5);
    assert_eq!(e["small_x_shape"], "power-law");
}

/// Constant kernel at s = 10⁴: φ → 4 e^{−2x}, s grows linearly.
#[test]
fn constant_kernel_output_gives_its_exponents() {
    let tmp = tempfile::tempdir().unwrap();
    let e = run_and_analyze(tmp.path(), "con", "constant");
    // bounds 3-7× the measured errors (τ 6.1e-3, θ −6.3e-4, δ 2.3e-4,
    // λ −4.6e-6, predicted τ 2.6e-4)
    near(&e, "tau", 0.0, 0.02);
    near(&e, "theta", 0.0, 0.003);
    near(&e, "delta", 2.0, 0.001);
    near(&e, "lambda_growth", 0.0, 3e-5);
    near(&e, "tau_predicted", 0.0, 0.001);
}

#[test]
fn analyze_refuses_data_that_cannot_support_a_fit() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("empty")).unwrap();
    let o = smolsed(tmp.path(), &["analyze", "empty"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a run directory"));
    let o = smolsed(tmp.path(), &["run", "--s-values", "50", "--out", "one"]);
    assert!(o.status.success());
    let o = smolsed(tmp.path(), &["analyze", "one"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("at least 2"));
    let o = smolsed(
        tmp.path(),
        &["run", "--s-values", "50,100,200", "--out", "three"],
    );
    assert!(o.status.success());
    // a window without bins: τ is null with its reason, the rest is fitted
    let o = smolsed(
        tmp.path(),
        &["analyze", "three", "--tau-window", "0.5:0.50001"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not trusted: tau"));
    let e = exponents(&tmp.path().join("three"));
    assert!(e["tau"].is_null() && e["theta"].as_f64().is_some(), "{e}");
    assert_eq!(e["tau_trust"]["fitted"], false);
    assert!(
        e["tau_trust"]["reasons"][0]
            .as_str()
            .unwrap()
            .contains("usable bins")
    );
    for (args, needle) in [
        (vec!["--tail-window", "2:1"], "tail-window"),
        (vec!["--collapse-window", "x"], "collapse-window"),
    ] {
        let mut full = vec!["analyze", "three"];
        full.extend(args);
        let o = smolsed(tmp.path(), &full);
        crate::common::assert_one_line_refusal(&o, needle, &full);
    }
}

/// The table for α = 0.3 … 0.7 against the closed forms of paper eqs. 9–11.
#[test]
fn theory_table_matches_the_closed_forms() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(tmp.path(), &["theory", "--alpha", "0.3:0.7:0.05", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(rows.len(), 9);
    for r in rows {
        let a = r["alpha"].as_f64().unwrap();
        let df = if a <= 2.0 / 3.0 {
            (1.0 / (1.0 - a)).max(2.0)
        } else {
            3.0
        };
        near(&r, "df", df, 1e-9);
        // above ⅔ no d_f ≤ 3 gives ν = 1 (ν ≥ α + ⅓ > 1): none, not 3
        if a > 2.0 / 3.0 {
            assert!(r["df_self_consistent"].is_null(), "alpha = {a}: {r}");
        } else {
            near(&r, "df_self_consistent", df, 1e-9);
        }
        near(&r, "mu", (a - 1.0 / df).min(0.0), 1e-12);
        near(&r, "nu", (a + 1.0 / df).max(2.0 / df), 1e-12);
        near(&r, "lambda", a + 1.0 / df, 1e-12);
        // at α = ½ the self-consistent d_f = 2 makes a = α − 1/d_f = 0:
        // every cluster falls at one speed and the kernel vanishes
        let vanishes = (a - 0.5).abs() < 1e-12;
        let want_regime = if a > 2.0 / 3.0 {
            "nu>1"
        } else if vanishes {
            "K=0"
        } else {
            "nu=1"
        };
        assert_eq!(r["regime"], want_regime, "alpha = {a}");
        let want_shape = if a > 2.0 / 3.0 {
            "instant-gelation"
        } else if vanishes {
            "none"
        } else if a < 0.5 - 1e-12 {
            "bell"
        } else {
            "power-law"
        };
        assert_eq!(r["small_x_shape"], want_shape, "alpha = {a}");
        // the kernel measured numerically agrees (μ ≈ 0⁻ near α = ½ converges slowly)
        if (a - 0.5).abs() > 0.06 {
            near(&r["numerical"], "mu", r["mu"].as_f64().unwrap(), 1e-6);
            near(&r["numerical"], "nu", r["nu"].as_f64().unwrap(), 1e-6);
        }
    }
    let o = smolsed(
        tmp.path(),
        &["theory", "--alpha", "0.55", "--df", "2.5", "--json"],
    );
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    near(&r, "nu", 0.95, 1e-12);
    assert_eq!(r["regime"], "nu<1");
    for bad in [
        ["--alpha", "nan"],
        ["--alpha", "0.7:0.3:0.1"],
        ["--alpha", "1.5"],
    ] {
        let o = smolsed(tmp.path(), &["theory", bad[0], bad[1]]);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
    }
}

/// With a `clusters.csv` (here: random walks, d_f = 2, in four runs, in
/// place of a particle run's own) the analysis adds d_f with bootstrap
/// errors, the local d_f and the linear-size collapse.
#[test]
fn cluster_records_give_the_fractal_dimension() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "particles",
            "--monomers",
            "4000",
            "--s-values",
            "5,10,20",
            "--runs",
            "4",
            "--seed",
            "1",
            "--out",
            "p",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut csv = String::from("run,t,mass,rods,rg,r_enc,parent_a,parent_b\n");
    for run in 0..4 {
        for k in 3..=11 {
            for j in 0..10 {
                let n = ((1usize << k) as f64 * (1.0 + j as f64 / 10.0)) as usize;
                let mut p = [0i64; 3];
                let mut pts = Vec::with_capacity(n);
                for _ in 0..n {
                    let r = next();
                    p[(r % 3) as usize] += if (r >> 8) & 1 == 0 { 1 } else { -1 };
                    pts.push(p);
                }
                let c: Vec<f64> = (0..3)
                    .map(|a| pts.iter().map(|q| q[a] as f64).sum::<f64>() / n as f64)
                    .collect();
                let rg = (pts
                    .iter()
                    .map(|q| (0..3).map(|a| (q[a] as f64 - c[a]).powi(2)).sum::<f64>())
                    .sum::<f64>()
                    / n as f64)
                    .sqrt();
                csv.push_str(&format!("{run},0,{n},{n},{rg},{rg},1,1\n"));
            }
        }
    }
    std::fs::write(tmp.path().join("p/clusters.csv"), csv).unwrap();
    crate::common::forget_digests(&tmp.path().join("p"));
    let o = smolsed(tmp.path(), &["analyze", "p", "--df-window", "32:4096"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = exponents(&tmp.path().join("p"));
    let (df, err) = (e["df"].as_f64().unwrap(), e["df_err"].as_f64().unwrap());
    assert!(
        err > 0.0 && err < 0.15 && (df - 2.0).abs() < 3.0 * err,
        "d_f = {df} ± {err}"
    );
    assert_eq!(e["df_runs"], 4);
    for f in [
        "fractal.csv",
        "linear_size.csv",
        "local_slope.csv",
        "cumulative.csv",
    ] {
        assert!(tmp.path().join("p").join(f).is_file(), "{f}");
    }
}

/// Impossible input data is refused with the file, the data row and the
/// column named; the ODE never writes a negative count.
#[test]
fn impossible_data_is_refused_by_row_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(tmp.path(), &["run", "--out", "d"]);
    assert!(o.status.success());
    let dist = std::fs::read_to_string(tmp.path().join("d/distribution.csv")).unwrap();
    let counts: Vec<f64> = dist
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap().parse().unwrap())
        .collect();
    assert!(
        counts.iter().all(|&c| c >= 0.0),
        "a negative count was written"
    );
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("d/run.json")).unwrap())
            .unwrap();
    assert!(meta["conservation"]["mass_past_top"].as_f64().unwrap() >= 0.0);
    for (bad, column) in [("NaN", "count"), ("-1e-3", "count")] {
        let mut lines: Vec<String> = dist.lines().map(String::from).collect();
        let mut cols: Vec<String> = lines[7].split(',').map(String::from).collect();
        cols[5] = bad.into();
        lines[7] = cols.join(",");
        std::fs::write(tmp.path().join("d/distribution.csv"), lines.join("\n")).unwrap();
        let o = smolsed(tmp.path(), &["analyze", "d"]);
        crate::common::assert_one_line_refusal(&o, &format!("row 7, column {column}"), &bad);
        assert!(String::from_utf8_lossy(&o.stderr).contains("distribution.csv"));
    }
    std::fs::write(tmp.path().join("d/distribution.csv"), &dist).unwrap();
    // an analysis that is not this run's (damaged, or another run's) is
    // redone before anything is drawn
    std::fs::write(tmp.path().join("d/exponents.json"), "{}").unwrap();
    let o = smolsed(tmp.path(), &["plot", "d"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = std::fs::read_to_string(tmp.path().join("d/exponents.json")).unwrap();
    assert!(e.contains("\"tau\""), "{e}");
    let o = smolsed(
        tmp.path(),
        &["run", "--s-values", "20,50,150", "--out", "other"],
    );
    assert!(o.status.success());
    assert!(smolsed(tmp.path(), &["analyze", "other"]).status.success());
    std::fs::copy(
        tmp.path().join("other/exponents.json"),
        tmp.path().join("d/exponents.json"),
    )
    .unwrap();
    assert!(smolsed(tmp.path(), &["plot", "d"]).status.success());
    let e: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("d/exponents.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(e["output_times"], 5, "plot drew another run's analysis");
}
