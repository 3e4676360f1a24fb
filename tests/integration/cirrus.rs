//! Physical units and the crossover fall speed through the command line:
//! a physical run is its dimensionless twin with SI columns beside, the
//! crossover kernel's ODE and Monte Carlo agree, every cloud option refuses
//! bad values in one line.

use crate::common::{assert_one_line_refusal, assert_refused, column, columns, smolsed};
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

/// The cirrus options with the power law: the cloud sets the units only.
const CLOUD: [&str; 12] = [
    "--temperature",
    "-45C",
    "--pressure",
    "300hPa",
    "--monomer",
    "rosettes",
    "--monomer-length",
    "100um",
    "--monomer-width",
    "30um",
    "--number",
    "10/L",
];

/// With the power law a physical run is its dimensionless twin, in all
/// three engines: the same dimensionless columns to the last digit (and the
/// particles' clusters.csv and projections.csv), t_s = t × units.time_s,
/// and the SI tables consistent with the moments (N and the ice water
/// content are M0 and M1 in SI).
#[test]
fn a_physical_run_is_its_dimensionless_twin_with_si_beside() {
    let tmp = tempfile::tempdir().unwrap();
    for (engine, extra) in [
        ("run", &[][..]),
        (
            "mc",
            &["--particles", "20000", "--runs", "2", "--seed", "5"][..],
        ),
        (
            "particles",
            &["--monomers", "20000", "--runs", "2", "--seed", "5"][..],
        ),
    ] {
        let plain = format!("{engine}-plain");
        let cloud = format!("{engine}-cloud");
        let mut a = vec![engine, "--s-values", "20,50,150", "--out", &plain];
        a.extend_from_slice(extra);
        if engine == "particles" {
            // the particles' monomers are the cloud's crystal
            a.extend_from_slice(&["--monomer", "rosettes"]);
        }
        ok(&smolsed(tmp.path(), &a));
        let mut b = vec![
            engine,
            "--s-values",
            "20,50,150",
            "--fall-speed",
            "power",
            "--out",
            &cloud,
        ];
        b.extend_from_slice(extra);
        b.extend_from_slice(&CLOUD);
        let run = smolsed(tmp.path(), &b);
        ok(&run);
        let said = String::from_utf8_lossy(&run.stdout).to_string();
        let (p, c) = (tmp.path().join(&plain), tmp.path().join(&cloud));
        assert!(
            std::fs::read(p.join("distribution.csv")).unwrap()
                == std::fs::read(c.join("distribution.csv")).unwrap(),
            "{engine}: distribution.csv differs"
        );
        if engine == "particles" {
            for f in ["clusters.csv", "projections.csv"] {
                assert!(
                    std::fs::read(p.join(f)).unwrap() == std::fs::read(c.join(f)).unwrap(),
                    "{engine}: {f} differs"
                );
            }
        }
        let (mp, mc) = (
            columns(&p.join("moments.csv")),
            columns(&c.join("moments.csv")),
        );
        for (name, col) in &mp {
            let other = &mc.iter().find(|x| x.0 == *name).unwrap().1;
            assert_eq!(col, other, "{engine}: moments.csv {name}");
        }
        let units = json(&c.join("run.json"))["units"].clone();
        let time_s = units["time_s"].as_f64().unwrap();
        let t = column(&c.join("moments.csv"), "t");
        let t_s = column(&c.join("moments.csv"), "t_s");
        for (a, b) in t.iter().zip(&t_s) {
            assert!(
                (b / (a * time_s) - 1.0).abs() < 1e-12,
                "{engine}: t_s {b} against t {a}"
            );
            // the terminal's table gives each output's time in seconds too
            assert!(
                said.contains(&format!("{b:.2} ")),
                "{engine}: t_s {b:.2} not in\n{said}"
            );
        }
        assert!(
            said.contains("t [s]") && said.contains(&format!("time {time_s:.4e} s")),
            "{engine}: no physical units in\n{said}"
        );
        assert!(!said.contains("NaN"), "{engine}: {said}");
        let n_m3 = column(&c.join("bulk.csv"), "n_m3");
        let iwc = column(&c.join("bulk.csv"), "iwc_kg_m3");
        let m0 = column(&c.join("moments.csv"), "m0");
        let m1 = column(&c.join("moments.csv"), "m1");
        let (n_unit, m_unit) = (
            units["number_per_m3"].as_f64().unwrap(),
            units["mass_kg"].as_f64().unwrap(),
        );
        for k in 0..t.len() {
            // N and the ice water content are M0 and M1 in SI, to the
            // files' thirteen digits
            assert!(
                (n_m3[k] / (m0[k] * n_unit) - 1.0).abs() < 1e-11,
                "{engine}: N"
            );
            assert!(
                (iwc[k] / (m1[k] * m_unit * n_unit) - 1.0).abs() < 1e-11,
                "{engine}: IWC"
            );
        }
        // 10/L of rosettes of 100 µm arms: N = 10⁴ m⁻³ at the start
        assert!(p.join("fall_speed.csv").is_file() && !p.join("bulk.csv").exists());
        let fs = columns(&c.join("fall_speed.csv"));
        assert!(fs.iter().any(|c| c.0 == "v_m_s"));
    }
}

/// The crossover kernel's ODE and Monte Carlo at equal times: M0 within
/// four standard errors of the MC (as for the paper's kernel, ode-vs-mc),
/// M2 too before the viscous small masses (α_local ≈ 1, degree 1.5 > 1)
/// run away — at t = 0.3 the MC's M2 of 10⁵ clusters lags the ODE's by
/// 3.9 σ, a finite-size effect that shrinks with N (t at s = 20: 0.428 at
/// 10⁵ clusters, 0.405 at 4·10⁵, ODE 0.4096) — and the ODE's
/// fall_speed.csv the law of the drag curve: α_local from 1 (viscous)
/// towards ½ (inertial).
#[test]
fn the_crossover_kernel_in_both_mean_field_engines_agrees() {
    let tmp = tempfile::tempdir().unwrap();
    let law = [
        "--fall-speed",
        "crossover",
        "--best-number",
        "1",
        "--times",
        "0.1,0.2,0.3",
    ];
    let mut a = vec!["run", "--out", "ode"];
    a.extend_from_slice(&law);
    ok(&smolsed(tmp.path(), &a));
    let mut b = vec![
        "mc",
        "--particles",
        "100000",
        "--runs",
        "8",
        "--seed",
        "11",
        "--out",
        "mc",
    ];
    b.extend_from_slice(&law);
    ok(&smolsed(tmp.path(), &b));
    let meta = json(&tmp.path().join("ode/run.json"));
    assert_eq!(meta["parameters"]["kernel"]["name"], "crossover");
    assert_eq!(
        meta["solver"]["sums"], "tables",
        "a kernel that is not homogeneous"
    );
    let (o, m) = (
        tmp.path().join("ode/moments.csv"),
        tmp.path().join("mc/moments.csv"),
    );
    for (q, se, outputs) in [("m0", "m0_se", 3), ("m2", "m2_se", 2)] {
        let (a, b, e) = (column(&o, q), column(&m, q), column(&m, se));
        assert_eq!(a.len(), 3);
        for k in 0..outputs {
            let z = (b[k] - a[k]) / e[k];
            assert!(
                z.abs() <= 4.0,
                "{q} at output {k}: ODE {} MC {} ± {} (z = {z:.2})",
                a[k],
                b[k],
                e[k]
            );
        }
    }
    let f = tmp.path().join("ode/fall_speed.csv");
    let alpha = column(&f, "alpha_local");
    assert!(alpha[0] > 0.9 && alpha[0] <= 1.0, "{alpha:?}");
    assert!(alpha.windows(2).all(|w| w[1] <= w[0] + 1e-12));
    assert!(*alpha.last().unwrap() < 0.75, "{alpha:?}");
}

/// Every cloud option refuses NaN, negative, zero, out-of-range and
/// wrong-unit values, and an incomplete cloud, in one line with exit 2,
/// writing nothing.
#[test]
fn bad_cloud_values_are_refused_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let base = [
        "--temperature",
        "-45C",
        "--pressure",
        "300hPa",
        "--monomer-length",
        "100um",
        "--number",
        "10/L",
    ];
    let with = |flag: &str, value: &str| -> Vec<String> {
        let mut v: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        match v.iter().position(|a| a == flag) {
            Some(k) => v[k + 1] = value.to_string(),
            None => v.extend([flag.to_string(), value.to_string()]),
        }
        v
    };
    let flags = [
        "--temperature",
        "--pressure",
        "--monomer-length",
        "--monomer-width",
        "--number",
        "--duration",
        "--ice-density",
        "--air-density",
        "--air-viscosity",
    ];
    let mut cases: Vec<(Vec<String>, String)> = Vec::new();
    for flag in flags {
        for bad in ["nan", "-1", "0", "1e30", "3furlongs"] {
            cases.push((with(flag, bad), flag.to_string()));
        }
    }
    cases.push((
        with("--number", "10/L").into_iter().take(6).collect(),
        "--number".into(),
    ));
    cases.push((with("--best-number", "5"), "--best-number".into()));
    for (args, flag) in &cases {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_refused(tmp.path(), "run", &[(&refs, flag)]);
    }
}

/// `smolsed theory --fall-speed crossover` against an independent
/// evaluation: Re(X) by bisection on C0 (√Re + δ0)² Re = X (Böhm's δ0 = 9.06,
/// C0 = 0.292), α_local as the centred difference of ln Re in ln m (to 1e-6;
/// the difference's error is ~1e-9 at a step of 1e-4), and d_f* of eq. 11.
#[test]
fn theory_of_the_crossover_is_the_drag_curve_along_the_masses() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "theory",
            "--fall-speed",
            "crossover",
            "--best-number",
            "2.5",
            "--masses",
            "1e-3:1e7:10",
            "--json",
        ],
    );
    ok(&o);
    let rows: Vec<Value> = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(rows.len(), 11);
    let reynolds = |x: f64| {
        let (mut lo, mut hi) = (1e-30f64, 1e30f64);
        for _ in 0..300 {
            let mid = (lo * hi).sqrt();
            if 0.292 * (mid.sqrt() + 9.06).powi(2) * mid < x {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (lo * hi).sqrt()
    };
    for r in &rows {
        let m = r["m"].as_f64().unwrap();
        let re = reynolds(2.5 * m);
        assert!(
            (r["reynolds"].as_f64().unwrap() / re - 1.0).abs() < 1e-9,
            "{r}"
        );
        let h: f64 = 1e-4;
        let alpha =
            (reynolds(2.5 * m * h.exp()).ln() - reynolds(2.5 * m * (-h).exp()).ln()) / (2.0 * h);
        let a = r["alpha_local"].as_f64().unwrap();
        assert!((a - alpha).abs() < 1e-6, "m = {m}: {a} against {alpha}");
        let df = if a > 2.0 / 3.0 {
            3.0
        } else {
            (1.0 / (1.0 - a)).max(2.0)
        };
        assert!((r["df_self_consistent"].as_f64().unwrap() - df).abs() < 1e-12);
    }
    let o = smolsed(tmp.path(), &["theory", "--fall-speed", "crossover"]);
    assert_one_line_refusal(&o, "--best-number", &"no X₁");
}

/// The mass–dimension relation of `exponents.json` (particles): b is the
/// least-squares slope of ln m on ln D_max over the last output's
/// projections with m ≥ 10 monomer masses, refitted here from
/// projections.csv (to 1e-9), ρ_e's exponent is b − 3, and a physical
/// twin's a is the model's a × mass_kg / length_m^b (to 1e-9).
#[test]
fn the_mass_dimension_fit_is_the_projections_regression_in_either_units() {
    let tmp = tempfile::tempdir().unwrap();
    let base = [
        "particles",
        "--monomers",
        "20000",
        "--runs",
        "2",
        "--seed",
        "3",
        "--s-values",
        "10,40",
        "--fall-speed",
        "power",
    ];
    let mut a = base.to_vec();
    a.extend_from_slice(&["--out", "model"]);
    ok(&smolsed(tmp.path(), &a));
    let mut b = base.to_vec();
    b.extend_from_slice(&["--out", "si", "--monomer", "rods"]);
    b.extend_from_slice(&CLOUD[..4]);
    b.extend_from_slice(&CLOUD[6..]);
    ok(&smolsed(tmp.path(), &b));
    for d in ["model", "si"] {
        ok(&smolsed(tmp.path(), &["analyze", d]));
    }
    let e = json(&tmp.path().join("model/exponents.json"));
    let p = tmp.path().join("model/projections.csv");
    let (run, t, m, dmax) = (
        column(&p, "run"),
        column(&p, "t"),
        column(&p, "mass"),
        column(&p, "d_max"),
    );
    // the last output of each run is its largest t
    let last = |r: f64| {
        (0..t.len())
            .filter(|&k| run[k] == r)
            .map(|k| t[k])
            .fold(f64::MIN, f64::max)
    };
    let pts: Vec<(f64, f64)> = (0..t.len())
        .filter(|&k| t[k] == last(run[k]) && m[k] >= 10.0 && dmax[k] > 0.0)
        .map(|k| (dmax[k].ln(), m[k].ln()))
        .collect();
    let n = pts.len() as f64;
    let (xb, yb) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - xb) * (p.1 - yb)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - xb).powi(2)).sum();
    let slope = sxy / sxx;
    let md_b = e["md_b"].as_f64().unwrap();
    assert_eq!(e["md_samples"].as_u64().unwrap() as usize, pts.len());
    assert!((md_b - slope).abs() < 1e-9, "{md_b} against {slope}");
    assert!((e["rho_e_exponent"].as_f64().unwrap() - (md_b - 3.0)).abs() < 1e-12);
    assert_eq!(e["md_units"], "model");
    let si = json(&tmp.path().join("si/exponents.json"));
    let units = json(&tmp.path().join("si/run.json"))["units"].clone();
    assert_eq!(si["md_units"], "si");
    assert_eq!(si["md_b"], e["md_b"]);
    let expect = e["md_a"].as_f64().unwrap() * units["mass_kg"].as_f64().unwrap()
        / units["length_m"].as_f64().unwrap().powf(md_b);
    assert!((si["md_a"].as_f64().unwrap() / expect - 1.0).abs() < 1e-9);
}

/// The commands of `# Snowflakes in a cirrus cloud` (docs/guide/snowflakes.md)
/// run as written, and the numbers the guide quotes are what they print:
/// N after 30 minutes and the particles' m–D exponent.
#[test]
fn the_snowflake_guide_runs_as_written() {
    let tmp = tempfile::tempdir().unwrap();
    let guide = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/guide/snowflakes.md"),
    )
    .unwrap();
    // the spectrum the guide starts from: exponential in D from the
    // monomer's 100 µm, 1/λ = 300 µm, 10 per litre
    let mut table = String::from("D [um],dNdD [L^-1 um^-1]\n");
    for k in 0..=290 {
        let d = 100.0 + 10.0 * k as f64;
        table.push_str(&format!(
            "{d},{:e}\n",
            10.0 / 300.0 * (-(d - 100.0) / 300.0).exp()
        ));
    }
    std::fs::write(tmp.path().join("spectrum.csv"), table).unwrap();
    assert_eq!(run_guide(tmp.path(), &guide), 8);
    // its mean mass: mean D 400 µm (less the tail past 3 mm), 4 monomers
    let m1 = column(&tmp.path().join("cirrus-spectrum/moments.csv"), "m1");
    assert!((m1[0] - 4.0).abs() < 0.01, "{}", m1[0]);
    // the particles from the same table: the same mean mass to the
    // rounding of 10⁵ primaries (each whole mass within one of its share)
    let p1 = column(
        &tmp.path().join("cirrus-spectrum-particles/moments.csv"),
        "m1",
    );
    assert!(
        (p1[0] / m1[0] - 1.0).abs() < 1e-4,
        "{} against {}",
        p1[0],
        m1[0]
    );
    let n = column(&tmp.path().join("cirrus-ode/bulk.csv"), "n_m3");
    assert!(guide.contains("9.42·10³ m⁻³"));
    assert_eq!(format!("{:.2e}", n.last().unwrap()), "9.42e3");
    let e = json(&tmp.path().join("cirrus-particles/exponents.json"));
    assert!(guide.contains("m ∝ D^{2.049 ± 0.007}"));
    assert_eq!(format!("{:.3}", e["md_b"].as_f64().unwrap()), "2.049");
    assert!(
        tmp.path()
            .join("cirrus-particles/figures/effective_density.png")
            .is_file()
    );
}

/// One level of a synthetic spectrum: its name, its size λ and dN/dD.
type Level<'a> = (&'a str, f64, &'a dyn Fn(f64) -> f64);

/// Writes spectra `level,D,dNdD` of `levels` on 200 log sizes over
/// [10⁻² λ, 40 λ] of each level's λ.
fn spectra_file(path: &Path, levels: &[Level]) {
    let mut text = String::from("level,D,dNdD\n");
    for (name, lambda, f) in levels {
        for k in 0..200 {
            let d = lambda * 1e-2 * (k as f64 * 4e3f64.ln() / 200.0).exp();
            text.push_str(&format!("{name},{d:.12e},{:.12e}\n", f(d)));
        }
    }
    std::fs::write(path, text).unwrap();
}

/// `smolsed collapse` (paper fig. 7 right): exponential spectra of three
/// levels, built to scale exactly, collapse with D* = 3λ to 1e-6 and ψ =
/// 13.5 e^{−3y} to 5e-4 below y = 5 (measured 1.7e-7 and 7.4e-5, the bins'
/// midpoint sums) and a spread of ln ψ below 1e-3 (printed 0.0000); gamma
/// spectra of shapes 0, 2, 5 (which do not scale together) spread by more
/// than 0.5 (measured 0.88); a run's ψ is drawn beside them; bad rows and
/// an existing output are refused in one line.
#[test]
fn measured_spectra_collapse_by_the_appendix_scaling() {
    let tmp = tempfile::tempdir().unwrap();
    let exp = |a: f64, l: f64| move |d: f64| a * (-d / l).exp();
    let (e0, e1, e2) = (exp(1e8, 1e-4), exp(5e7, 2e-4), exp(1e7, 5e-4));
    spectra_file(
        &tmp.path().join("exp.csv"),
        &[("t0", 1e-4, &e0), ("t1", 2e-4, &e1), ("t2", 5e-4, &e2)],
    );
    ok(&smolsed(
        tmp.path(),
        &["run", "--s-values", "20,50", "--out", "ode"],
    ));
    let o = smolsed(tmp.path(), &["collapse", "exp.csv", "--with", "ode"]);
    ok(&o);
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    let spread: f64 = out
        .split("spread of ln ψ across levels: ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{out}"));
    assert!(spread < 1e-3, "{out}");
    let c = tmp.path().join("exp-collapse/collapse.csv");
    let (d_star, y, psi) = (column(&c, "d_star"), column(&c, "y"), column(&c, "psi"));
    let level = std::fs::read_to_string(&c).unwrap();
    let first: Vec<&str> = level
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    for k in 0..y.len() {
        let lambda = match first[k] {
            "t0" => 1e-4,
            "t1" => 2e-4,
            _ => 5e-4,
        };
        assert!(
            (d_star[k] / (3.0 * lambda) - 1.0).abs() < 1e-6,
            "{}",
            d_star[k]
        );
        if y[k] < 5.0 {
            // ψ(y) = 13.5 e^{−3y} for every exponential
            assert!(
                (psi[k] / (13.5 * (-3.0 * y[k]).exp()) - 1.0).abs() < 5e-4,
                "y {}",
                y[k]
            );
        }
    }
    assert!(tmp.path().join("exp-collapse/psi_collapse.png").is_file());
    let gamma = |mu: i32| move |d: f64| 1e8 * (d / 1e-4).powi(mu) * (-d / 1e-4).exp();
    let (g0, g2, g5) = (gamma(0), gamma(2), gamma(5));
    spectra_file(
        &tmp.path().join("gam.csv"),
        &[("a", 1e-4, &g0), ("b", 1e-4, &g2), ("c", 1e-4, &g5)],
    );
    let o = smolsed(tmp.path(), &["collapse", "gam.csv"]);
    ok(&o);
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    let spread: f64 = out
        .split("spread of ln ψ across levels: ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap();
    assert!(spread > 0.5, "{out}");
    // refusals: an existing output, a negative density (its line named),
    // a level of two bins, a missing column
    let o = smolsed(tmp.path(), &["collapse", "gam.csv"]);
    assert_one_line_refusal(&o, "already holds", &"again");
    std::fs::write(
        tmp.path().join("neg.csv"),
        "level,D,dNdD\na,1,2\na,2,-1\na,3,1\n",
    )
    .unwrap();
    assert_one_line_refusal(
        &smolsed(tmp.path(), &["collapse", "neg.csv"]),
        "data line 2",
        &"neg",
    );
    std::fs::write(tmp.path().join("two.csv"), "level,D,dNdD\na,1,2\na,2,1\n").unwrap();
    assert_one_line_refusal(
        &smolsed(tmp.path(), &["collapse", "two.csv"]),
        "2 bins",
        &"two",
    );
    std::fs::write(tmp.path().join("col.csv"), "level,D\na,1\n").unwrap();
    assert_one_line_refusal(
        &smolsed(tmp.path(), &["collapse", "col.csv"]),
        "dNdD",
        &"col",
    );
}

/// The commands of docs/guide/paper.md run as written and draw the figures
/// its table names.
#[test]
fn the_paper_guide_runs_as_written() {
    let tmp = tempfile::tempdir().unwrap();
    let guide =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/guide/paper.md"))
            .unwrap();
    assert_eq!(run_guide(tmp.path(), &guide), 6);
    for f in [
        "paper/alpha-0.450/figures/phi_collapse.png",
        "paper/alpha-0.500/figures/rg_mass.png",
        "paper/alpha-0.500/figures/local_df.png",
        "paper/figures/df_alpha.png",
        "paper/figures/tau_alpha.png",
        "paper/alpha-0.500/figures/aspect_ratio.png",
        "paper/alpha-0.550/figures/linear_size.png",
        "mean-field/figures/engines_phi.png",
        "mean-field/figures/engines_growth.png",
        "mean-field/figures/tau_s.png",
    ] {
        assert!(tmp.path().join(f).is_file(), "{f}");
        assert!(guide.contains(f.rsplit('/').next().unwrap()), "{f}");
    }
}

/// Runs every command of a guide in `dir`, each to success; the number run.
fn run_guide(dir: &Path, guide: &str) -> usize {
    let commands = guide_commands(guide);
    for c in &commands {
        let words: Vec<&str> = c.split_whitespace().collect();
        assert_eq!(words[0], "smolsed", "{c}");
        let o = smolsed(dir, &words[1..]);
        assert!(
            o.status.success(),
            "{c}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    commands.len()
}

/// The commands of docs/guide/cluster.md run as written: two shards merged
/// into one finite-size scan whose figures the guide names.
#[test]
fn the_cluster_guide_runs_as_written() {
    let tmp = tempfile::tempdir().unwrap();
    let guide = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/guide/cluster.md"),
    )
    .unwrap();
    assert_eq!(run_guide(tmp.path(), &guide), 4);
    for f in [
        "finite_size_tau_s",
        "finite_size_largest",
        "finite_size_local_df",
    ] {
        assert!(
            tmp.path().join(format!("sizes/figures/{f}.png")).is_file(),
            "{f}"
        );
        assert!(guide.contains(f));
    }
}

/// The README's tour and cirrus commands run as written (its set-up,
/// install and build lines, which are not smolsed's, are left to CI).
#[test]
fn the_readme_commands_run_as_written() {
    let tmp = tempfile::tempdir().unwrap();
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let commands: Vec<String> = guide_commands(&readme)
        .into_iter()
        .filter(|c| c.starts_with("smolsed "))
        .collect();
    assert_eq!(commands.len(), 8, "{commands:?}");
    for c in &commands {
        let words: Vec<&str> = c.split('#').next().unwrap().split_whitespace().collect();
        let o = smolsed(tmp.path(), &words[1..]);
        assert!(
            o.status.success(),
            "{c}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(tmp.path().join("cirrus/bulk.csv").is_file());
    assert!(tmp.path().join("ode/figures/engines_phi.png").is_file());
}

/// The shell commands of a guide's ```sh blocks, continuation lines joined.
fn guide_commands(guide: &str) -> Vec<String> {
    let mut commands = Vec::new();
    let mut in_sh = false;
    let mut current = String::new();
    for line in guide.lines() {
        if line.starts_with("```") {
            in_sh = line == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        current.push_str(line.trim_end_matches('\\'));
        current.push(' ');
        if !line.ends_with('\\') {
            commands.push(std::mem::take(&mut current));
        }
    }
    commands
}

/// `--init-file`: a start of masses and numbers (`m,n`) or of numbers in
/// mass bins (`m_lo,m_hi,n`) that is the rods' 1 : 2 mixture gives the
/// default start's files byte for byte (ODE and MC); bad files are refused
/// in one line naming the line or the column.
#[test]
fn a_start_from_a_file_is_the_named_start_it_describes() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("points.csv"), "m,n\n1,0.5\n2,0.5\n").unwrap();
    std::fs::write(
        tmp.path().join("bins.csv"),
        "m_lo,m_hi,n\n0.5,1.5,0.5\n1.5,2.5,0.5\n",
    )
    .unwrap();
    for (engine, extra) in [
        ("run", &[][..]),
        (
            "mc",
            &["--particles", "20000", "--runs", "2", "--seed", "5"][..],
        ),
    ] {
        let mut base = vec![engine, "--s-values", "20,50"];
        base.extend_from_slice(extra);
        let mut a = base.clone();
        a.extend_from_slice(&["--out", "named"]);
        ok(&smolsed(tmp.path(), &a));
        for file in ["points.csv", "bins.csv"] {
            let out = format!("from-{file}");
            let mut b = base.clone();
            b.extend_from_slice(&["--init-file", file, "--out", &out]);
            ok(&smolsed(tmp.path(), &b));
            for f in ["distribution.csv", "moments.csv"] {
                assert!(
                    std::fs::read(tmp.path().join("named").join(f)).unwrap()
                        == std::fs::read(tmp.path().join(&out).join(f)).unwrap(),
                    "{engine} {file}: {f} differs"
                );
            }
        }
        std::fs::remove_dir_all(tmp.path().join("named")).unwrap();
        for file in ["points.csv", "bins.csv"] {
            std::fs::remove_dir_all(tmp.path().join(format!("from-{file}"))).unwrap();
        }
    }
    std::fs::write(
        tmp.path().join("gap.csv"),
        "m_lo,m_hi,n\n1.2,1.8,0.5\n2,3,0.5\n",
    )
    .unwrap();
    std::fs::write(tmp.path().join("neg.csv"), "m,n\n1,0.5\n2,-0.5\n").unwrap();
    std::fs::write(tmp.path().join("col.csv"), "mass,n\n1,0.5\n").unwrap();
    assert_refused(
        tmp.path(),
        "run",
        &[
            (&["--init-file", "gap.csv"], "data line 1"),
            (&["--init-file", "neg.csv"], "-0.5"),
            (&["--init-file", "col.csv"], "m_lo"),
            (&["--init-file", "missing.csv"], "missing.csv"),
            (
                &["--init-file", "points.csv", "--init", "rods"],
                "no named init",
            ),
            (&["--init-file", "points.csv", "--n0", "2"], "n0"),
        ],
    );
}

/// A crossover particle run names its law on the terminal (the monomer's
/// Best number and the drag curve of run.json), never "alpha = NaN".
#[test]
fn a_crossover_particle_run_says_its_law() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "particles",
            "--fall-speed",
            "crossover",
            "--best-number",
            "10",
            "--drag",
            "hw10",
            "--monomers",
            "5000",
            "--runs",
            "1",
            "--s-values",
            "5",
            "--out",
            "p",
        ],
    );
    ok(&o);
    let said = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        said.contains("crossover fall speed (X1 = 1.0000e1, drag hw10)") && !said.contains("NaN"),
        "{said}"
    );
}

/// A size spectrum in SI as the start of a physical run: a table in D of
/// columns from the monomer's 100 µm up (µm and L⁻¹ µm⁻¹ in the header),
/// linear between rows. Its number is the run's number unit (units.
/// number_per_m3 against the table's exact integral), its mass the run's
/// M1 in monomer masses (the columns' mass ∝ D) and the ice water content,
/// each to 1e-12 in the ODE; the Monte Carlo's M1 to its rounding of
/// 10⁵ particles, and the particle simulation's (10⁵ columns of the whole
/// masses the MC counts) equal to the MC's. Bad tables are refused in one
/// line, nothing written.
#[test]
fn a_size_spectrum_table_starts_a_physical_run_with_its_number_and_mass() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    // n(D) = N λ e^{−λ(D − D1)}, D1 = 100 µm, 1/λ = 300 µm, rows every 10 µm
    // to 3 mm; the reference integrals are those of the piecewise-linear
    // table (trapezoid for N, exact for ∫ D n dD on each linear piece)
    let (d1, lam) = (100.0, 1.0 / 300.0);
    let rows: Vec<(f64, f64)> = (0..=290)
        .map(|k| {
            let d = d1 + 10.0 * k as f64;
            (d, 10.0 * lam * (-lam * (d - d1)).exp())
        })
        .collect();
    let mut text = String::from("D [um],dNdD [L^-1 um^-1]\n");
    for (d, n) in &rows {
        text.push_str(&format!("{d},{n:e}\n"));
    }
    std::fs::write(p.join("spectrum.csv"), &text).unwrap();
    let (mut number, mut first) = (0.0, 0.0);
    for w in rows.windows(2) {
        let ((a, na), (b, nb)) = (w[0], w[1]);
        let h = b - a;
        number += 0.5 * (na + nb) * h;
        // ∫ D n over a linear piece: h (a na/3 + (a nb + b na)/6 + b nb/3)
        first += h * (a * na / 3.0 + (a * nb + b * na) / 6.0 + b * nb / 3.0);
    }
    let number_m3 = number * 1e3; // L⁻¹ → m⁻³ (the µm⁻¹ × µm cancel)
    let mean_mass = first / number / d1; // monomer masses, m ∝ D
    let cloud = [
        "--temperature",
        "-45C",
        "--pressure",
        "300hPa",
        "--monomer-length",
        "100um",
        "--init-file",
        "spectrum.csv",
        "--duration",
        "30min",
    ];
    let mut args = vec!["run"];
    args.extend(cloud);
    args.extend(["--out", "ode"]);
    ok(&smolsed(p, &args));
    let meta = json(&p.join("ode/run.json"));
    let units = &meta["units"];
    let per_m3 = units["number_per_m3"].as_f64().unwrap();
    assert!(
        (per_m3 / number_m3 - 1.0).abs() < 1e-12,
        "{per_m3} against {number_m3}"
    );
    // the projection's number: n0, the sum of the projected counts in the
    // table's number unit, is 1 (measured 1 + 7e-16)
    let n0 = meta["parameters"]["n0"].as_f64().unwrap();
    assert!((n0 - 1.0).abs() < 1e-12, "n0 = {n0}");
    let m1 = column(&p.join("ode/moments.csv"), "m1");
    assert!(
        (m1[0] / mean_mass - 1.0).abs() < 1e-12,
        "{} against {mean_mass}",
        m1[0]
    );
    let iwc = column(&p.join("ode/bulk.csv"), "iwc_kg_m3");
    let kg = units["mass_kg"].as_f64().unwrap();
    let expected_iwc = kg / (d1 * 1e-6) * first * 1e-6 * 1e3; // a ∫ D n dD in SI
    assert!(
        (iwc[0] / expected_iwc - 1.0).abs() < 1e-12,
        "{} against {expected_iwc}",
        iwc[0]
    );

    let mut args = vec!["mc"];
    args.extend(cloud);
    args.extend(["--particles", "100000", "--out", "mc"]);
    ok(&smolsed(p, &args));
    let mc = column(&p.join("mc/moments.csv"), "m1");
    // the largest-remainder rounding moves each whole mass's share by < 1
    // particle of 10⁵ (measured 1.2e-5 relative; the rounding is
    // deterministic, so the bound holds for this table, though the worst
    // case over ~30 masses is ~1e-3)
    assert!(
        (mc[0] / mean_mass - 1.0).abs() < 1e-4,
        "{} against {mean_mass}",
        mc[0]
    );

    // the particle simulation from the same table: its primaries are
    // columns of the whole masses the Monte Carlo counts (the same
    // rounding of the same projection), so with as many primaries as the
    // MC's particles its M1 is the MC's, and its ice water content the
    // table's to that rounding
    let mut args = vec!["particles"];
    args.extend(&cloud[..8]);
    args.extend([
        "--monomers",
        "100000",
        "--runs",
        "1",
        "--s-values",
        "20",
        "--out",
        "particles",
    ]);
    ok(&smolsed(p, &args));
    let particles = column(&p.join("particles/moments.csv"), "m1");
    assert!(
        (particles[0] / mc[0] - 1.0).abs() < 1e-12,
        "particles' M1 {} against the MC's {}",
        particles[0],
        mc[0]
    );
    let meta = json(&p.join("particles/run.json"));
    let start = meta["parameters"]["start"].as_array().unwrap();
    assert_eq!(start[0][0].as_u64(), Some(1), "{start:?}");
    let iwc = column(&p.join("particles/bulk.csv"), "iwc_kg_m3");
    assert!(
        (iwc[0] / expected_iwc - 1.0).abs() < 1e-4,
        "{} against {expected_iwc}",
        iwc[0]
    );

    // refused, naming the problem: the monomer's own size is the smallest
    // the model has; the table sets the number; a negative row
    let below: String = text.replacen(
        "D [um],dNdD [L^-1 um^-1]\n",
        "D [um],dNdD [L^-1 um^-1]\n50,0.01\n",
        1,
    );
    std::fs::write(p.join("below.csv"), below).unwrap();
    let negative = text.replacen("\n110,", "\n110,-", 1);
    std::fs::write(p.join("negative.csv"), negative).unwrap();
    let base = &cloud[..6];
    let with = |file: &'static str, extra: &[&'static str]| -> Vec<&'static str> {
        let mut v: Vec<&'static str> = base.to_vec();
        v.extend(["--init-file", file]);
        v.extend_from_slice(extra);
        v
    };
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (with("below.csv", &[]), "below the monomer's size"),
        (with("spectrum.csv", &["--number", "10/L"]), "not both"),
        (with("negative.csv", &[]), "row 2"),
        (with("spectrum.csv", &["--n0", "2"]), "n0"),
        (with("missing.csv", &[]), "missing.csv"),
    ];
    let cases: Vec<(&[&str], &str)> = cases.iter().map(|(a, n)| (a.as_slice(), *n)).collect();
    assert_refused(p, "run", &cases);
    assert_refused(p, "mc", &cases);
    // the size spectrum without the cloud options: said to be one, for
    // every engine; a size with a unit the same
    let plain: &[(&[&str], &str)] = &[
        (&["--init-file", "spectrum.csv"], "cloud options"),
        (&["--init", "exponential:300um"], "physical run"),
    ];
    for engine in ["run", "mc", "particles"] {
        assert_refused(p, engine, plain);
    }
}
