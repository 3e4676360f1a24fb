//! `smolsed plot`: every figure as PNG, SVG and the CSV of what is drawn,
//! for run and scan directories; bad input refused.

use crate::common::smolsed;
use std::path::Path;

fn assert_figure(dir: &Path, name: &str) -> String {
    let png = std::fs::read(dir.join(format!("figures/{name}.png"))).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png is not a PNG");
    let svg = std::fs::read_to_string(dir.join(format!("figures/{name}.svg"))).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("</svg>"),
        "{name}.svg"
    );
    std::fs::read_to_string(dir.join(format!("figures/{name}.csv"))).unwrap()
}

/// The `(x, y, err)` rows of the series of a figure's CSV labelled
/// `label` (err NaN when empty).
fn drawn_rows(csv: &str, label: &str) -> Vec<[f64; 3]> {
    csv.lines()
        .skip(1)
        .filter_map(|l| {
            // the label may be quoted and hold commas; the numbers never do
            let mut f = l.rsplitn(4, ',');
            let (err, y, x, series) = (f.next()?, f.next()?, f.next()?, f.next()?);
            (series.trim_matches('"') == label).then(|| {
                let num = |v: &str| v.parse::<f64>().unwrap_or(f64::NAN);
                [num(x), num(y), num(err)]
            })
        })
        .collect()
}

/// The columns `names` of a data CSV (no quoted fields).
fn columns(path: &Path, names: &[&str]) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| head.iter().position(|h| h == n).unwrap())
        .collect();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            idx.iter()
                .map(|&i| f[i].parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

/// `a` and `b` agree to `rel` relative (both NaN counts as agreement).
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn run_and_scan_directories_get_their_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let ok = |args: &[&str]| {
        let o = smolsed(p, args);
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    ok(&[
        "particles",
        "--monomers",
        "20000",
        "--s-values",
        "20,50,100",
        "--out",
        "pa",
    ]);
    ok(&["run", "--out", "ode"]);
    ok(&["mc", "--particles", "50000", "--out", "mc"]);
    // a run this small has too few clusters for the default d_f window:
    // plot draws the rest, and exponents.json says why d_f is missing
    ok(&[
        "particles",
        "--monomers",
        "3000",
        "--s-values",
        "10,20,30",
        "--out",
        "tiny",
    ]);
    ok(&["plot", "tiny"]);
    assert_figure(&p.join("tiny"), "phi_collapse");
    assert_figure(&p.join("tiny"), "rg_mass");
    let e: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("tiny/exponents.json")).unwrap())
            .unwrap();
    assert!(e["df"].is_null(), "{e}");
    assert_eq!(e["df_trust"]["fitted"], false, "{e}");
    assert!(
        e["df_trust"]["reasons"][0]
            .as_str()
            .unwrap()
            .contains("factor-2 mass bins from m = 10 up with 1000 clusters"),
        "{e}"
    );
    ok(&["analyze", "pa", "--df-window", "5:300"]);
    ok(&["plot", "pa", "--with", "ode", "mc"]);
    for name in [
        "phi_collapse",
        "phi_cumulative",
        "rg_mass",
        "local_df",
        "aspect_ratio",
        "linear_size",
        "engines_phi",
        "engines_growth",
    ] {
        assert_figure(&p.join("pa"), name);
    }
    // the collapse CSV holds exactly the scaling points drawn: every
    // (x, φ) of scaling.csv with φ ≥ 1e-7, per output
    let csv = assert_figure(&p.join("pa"), "phi_collapse");
    let drawn = csv
        .lines()
        .filter(|l| l.starts_with("\"s = ") || l.starts_with("s = "))
        .count();
    let scaling = std::fs::read_to_string(p.join("pa/scaling.csv")).unwrap();
    let expected = scaling
        .lines()
        .skip(1)
        .filter(|l| l.rsplit(',').next().unwrap().parse::<f64>().unwrap() >= 1e-7)
        .count();
    assert_eq!(drawn, expected);
    // the values drawn are the analysis's (the figure CSVs print 10
    // significant digits, the data files 7 to 13): the local d_f of
    // fractal.csv, every point, and φ(x) of scaling.csv at s = 20
    let local = drawn_rows(
        &assert_figure(&p.join("pa"), "local_df"),
        "local, between factor-2 mass bins",
    );
    let fractal = columns(&p.join("pa/fractal.csv"), &["m", "df", "df_err"]);
    assert!(!fractal.is_empty());
    assert_eq!(local.len(), fractal.len());
    for (d, f) in local.iter().zip(&fractal) {
        assert!(
            (0..3).all(|k| close(d[k], f[k], 1e-9)),
            "{d:?} against {f:?}"
        );
    }
    let first = drawn_rows(&csv, "s = 20");
    let at_20: Vec<Vec<f64>> = columns(&p.join("pa/scaling.csv"), &["s", "x", "phi"])
        .into_iter()
        .filter(|r| (r[0] - 20.0).abs() < 0.5 && r[2] >= 1e-7)
        .collect();
    assert!(!first.is_empty());
    assert_eq!(first.len(), at_20.len());
    for (d, r) in first.iter().zip(&at_20) {
        assert!(
            close(d[0], r[1], 1e-9) && close(d[1], r[2], 1e-9),
            "{d:?} against {r:?}"
        );
    }
    // engines: one φ curve and one s(t) series per directory
    let engines = assert_figure(&p.join("pa"), "engines_growth");
    for label in ["particles (rods)", "ode, α = 0.55", "mc, α = 0.55"] {
        assert!(engines.contains(label), "no {label} in engines_growth.csv");
    }

    ok(&[
        "scan",
        "--engine",
        "mc",
        "--alpha",
        "0.55,0.6",
        "--particles",
        "20000",
        "--out",
        "sc",
    ]);
    ok(&["plot", "sc"]);
    let tau = assert_figure(&p.join("sc"), "tau_alpha");
    // τ drawn against α is summary.csv's, fitted and predicted
    let rows = columns(
        &p.join("sc/summary.csv"),
        &["alpha", "tau", "tau_err", "tau_predicted"],
    );
    let fitted = drawn_rows(&tau, "mc: fitted τ");
    let predicted = drawn_rows(&tau, "τ predicted (2 ∓ p_λ / w)");
    assert_eq!((fitted.len(), predicted.len()), (2, 2));
    for ((f, q), r) in fitted.iter().zip(&predicted).zip(&rows) {
        assert!(
            close(f[0], r[0], 1e-9) && close(f[1], r[1], 1e-9) && close(f[2], r[2], 1e-9),
            "{f:?} against {r:?}"
        );
        assert!(
            close(q[0], r[0], 1e-9) && close(q[1], r[3], 1e-9),
            "{q:?} against {r:?}"
        );
    }
    // and every point of the scan its own run figures
    for point in ["alpha-0.550", "alpha-0.600"] {
        assert_figure(&p.join("sc").join(point), "phi_collapse");
    }
}

#[test]
fn plot_refuses_what_it_cannot_draw() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("empty")).unwrap();
    for (args, needle) in [
        (vec!["plot", "missing"], "not a directory"),
        (vec!["plot", "empty"], "neither a run directory"),
        (
            vec!["plot", "empty", "--with", "missing"],
            "not a run directory",
        ),
    ] {
        let o = smolsed(tmp.path(), &args);
        crate::common::assert_one_line_refusal(&o, needle, &args);
    }
}
