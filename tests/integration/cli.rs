//! End-to-end tests of the `smolsed` binary: the default run, the file
//! contract, and the answer to bad input (one line, exit code 2, nothing
//! written).

use crate::common::smolsed;
use std::process::Output;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn default_run_twice_writes_two_run_directories() {
    let tmp = tempfile::tempdir().unwrap();
    for k in 1..=2 {
        let o = smolsed(tmp.path(), &[]);
        assert!(o.status.success(), "{}", stderr(&o));
        let dir = tmp.path().join(format!("runs/run-{k:04}"));
        for f in ["run.json", "moments.csv", "distribution.csv"] {
            assert!(dir.join(f).is_file(), "{f} missing in {}", dir.display());
        }
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(stdout.contains(&format!("run-{k:04}")));
    }
    let dir = tmp.path().join("runs/run-0001");
    let moments = std::fs::read_to_string(dir.join("moments.csv")).unwrap();
    let mut lines = moments.lines();
    assert!(lines.next().unwrap().starts_with("t,m0,m1,m2,s"));
    let s: Vec<f64> = lines
        .map(|l| l.split(',').nth(4).unwrap().parse().unwrap())
        .collect();
    let expect = [20.0, 50.0, 150.0, 400.0, 1000.0];
    assert_eq!(s.len(), expect.len());
    for (a, b) in s.iter().zip(expect) {
        assert!((a / b - 1.0).abs() < 1e-9, "s = {a}, wanted {b}");
    }
    let dist = std::fs::read_to_string(dir.join("distribution.csv")).unwrap();
    assert!(dist.starts_with("t,bin,m_lo,m_hi,m,count,density"));
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(meta["engine"], "ode");
    assert!(
        meta["conservation"]["max_relative_mass_drift"]
            .as_f64()
            .unwrap()
            < 1e-10
    );
    assert!(meta["solver"]["stats"]["steps"].as_u64().unwrap() > 0);
    // the explicit steps leave round-off negatives at the growing front (75
    // counts of the 460 written, the most negative −3.4e-18): each is
    // written as 0 and counted; every bin the run reached is filled, so a
    // written 0 is a clipped count and no count is negative
    let c = &meta["conservation"];
    let clipped = c["clipped_counts"].as_u64().unwrap();
    let worst = c["most_negative_count"].as_f64().unwrap();
    // (a count at round-off is what the bound allows; none is fine too)
    assert!(worst <= 0.0 && worst > -1e-16, "{c}");
    assert_eq!(clipped == 0, worst == 0.0, "{c}");
    let counts: Vec<f64> = dist
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap().parse().unwrap())
        .collect();
    assert!(counts.iter().all(|&n| n >= 0.0));
    assert_eq!(
        counts.iter().filter(|&&n| n == 0.0).count() as u64,
        clipped,
        "the zeros of distribution.csv against run.json's clipped_counts"
    );
    // no temporary files left behind
    assert!(
        std::fs::read_dir(&dir).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with('.'))
    );
}

#[test]
fn config_file_is_read_and_a_flag_beats_it() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("c.toml"),
        "kernel = \"sum\"\ninit = \"monodisperse\"\ntimes = [0.5, 1.0]\nbins-per-decade = 10\n",
    )
    .unwrap();
    let o = smolsed(
        tmp.path(),
        &["run", "--config", "c.toml", "--times", "0.25", "--out", "o"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let moments = std::fs::read_to_string(tmp.path().join("o/moments.csv")).unwrap();
    assert_eq!(moments.lines().count(), 2, "one output at t = 0.25");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("o/run.json")).unwrap())
            .unwrap();
    assert_eq!(meta["kernel"]["name"], "sum");
    assert_eq!(meta["grid"]["bins_per_decade"], 10);
}

#[test]
fn existing_output_is_refused_without_force_and_kept_intact() {
    let tmp = tempfile::tempdir().unwrap();
    let args = ["run", "--s-values", "5", "--out", "o"];
    assert!(smolsed(tmp.path(), &args).status.success());
    let before = std::fs::read(tmp.path().join("o/moments.csv")).unwrap();
    let o = smolsed(tmp.path(), &args);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not empty"));
    assert_eq!(
        std::fs::read(tmp.path().join("o/moments.csv")).unwrap(),
        before
    );
    let mut forced = args.to_vec();
    forced.push("--force");
    assert!(smolsed(tmp.path(), &forced).status.success());
}

#[test]
fn bad_input_gets_one_line_exit_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("bad.toml"), "kernel = \n").unwrap();
    std::fs::write(tmp.path().join("typo.toml"), "bins_per_decade = 20\n").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--alpha", "NaN"], "alpha"),
        (&["--alpha", "-0.5"], "alpha"),
        (&["--df", "1.0"], "fractal dimension"),
        (&["--df", "0.5"], "fractal dimension"),
        (&["--n0", "0"], "n0"),
        (&["--n0", "-1"], "n0"),
        (&["--kernel", "brownian"], "unknown kernel"),
        (&["--method", "euler"], "unknown method"),
        (&["--scheme", "magic"], "unknown scheme"),
        (&["--init", "spheres"], "unknown init"),
        (
            &[
                "--kernel",
                "sum",
                "--init",
                "monodisperse",
                "--times",
                "1,0.5",
            ],
            "increasing",
        ),
        (
            &["--kernel", "sum", "--init", "monodisperse", "--times", ""],
            "times",
        ),
        (&["--s-values", "1.2,20"], "below the initial s"),
        (&["--s-values", "20,10"], "increasing"),
        (
            &["--max-mass", "100", "--s-values", "200"],
            "cannot be reached",
        ),
        (
            &[
                "--kernel",
                "product",
                "--init",
                "monodisperse",
                "--times",
                "1.5",
            ],
            "gels",
        ),
        (&["--init", "monodisperse"], "never evolves"),
        (&["--alpha", "0.5"], "can never be reached"),
        (&["--rtol", "0"], "rtol"),
        (&["--atol", "-1"], "atol"),
        // n0 within 1e±150 (the default atol underflowed at 1e-320)
        (&["--n0", "1e-320"], "n0 = 1e-320 is outside"),
        (&["--n0", "1e151"], "n0 = 1e151 is outside"),
        // one threshold, the integrator's: at most 1e-5 × n0
        (&["--atol", "1e-4"], "give atol at most 1e-5 × n0"),
        (&["--atol", "1"], "give atol at most 1e-5 × n0"),
        (&["--bins-per-decade", "0"], "bins-per-decade"),
        (&["--exact-below", "0"], "exact-below"),
        (&["--exact-below", "100000000"], "exact-below"),
        (
            &["--exact-below", "4000", "--bins-per-decade", "1000"],
            "bins, more than the limit",
        ),
        (&["--bins-per-decade", "5000"], "bins-per-decade"),
        // named as itself, not as the exact-below it would imply
        (
            &["--bins-per-decade", "10000000"],
            "bins-per-decade must be between 1 and 1000",
        ),
        (&["--times", "nan"], "times"),
        (&["--s-values", "inf"], "s-values"),
        (&["--max-mass", "1"], "max-mass"),
        (&["--config", "missing.toml"], "cannot read config"),
        (&["--config", "bad.toml"], "malformed config"),
        (&["--config", "typo.toml"], "unknown field"),
        (
            &["--kernel", "sum", "--alpha", "0.5"],
            "diffsed kernel only",
        ),
    ];
    crate::common::assert_refused(tmp.path(), "run", cases);
}

/// `--force` into a directory that was analysed and plotted leaves only the
/// new run: the old analysis and figures are removed (and named), a file
/// smolsed did not write stays, and a later plot draws the new run.
#[test]
fn force_leaves_only_the_new_run() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let ok = |args: &[&str]| {
        let o = smolsed(p, args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        o
    };
    ok(&["run", "--s-values", "20,50,150", "--out", "d"]);
    ok(&["plot", "d"]);
    assert!(p.join("d/exponents.json").is_file() && p.join("d/figures").is_dir());
    std::fs::write(p.join("d/notes.txt"), "mine").unwrap();
    let o = ok(&[
        "run",
        "--s-values",
        "20,50,150,400",
        "--out",
        "d",
        "--force",
    ]);
    let err = stderr(&o);
    assert!(
        err.contains("--force replaces") && err.contains("exponents.json"),
        "{err}"
    );
    for gone in ["exponents.json", "scaling.csv", "figures"] {
        assert!(!p.join("d").join(gone).exists(), "{gone} survived --force");
    }
    assert_eq!(
        std::fs::read_to_string(p.join("d/notes.txt")).unwrap(),
        "mine"
    );
    ok(&["plot", "d"]);
    let e: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("d/exponents.json")).unwrap())
            .unwrap();
    assert_eq!(e["output_times"], 4, "the plot drew the old run");
}

#[test]
fn validate_needs_a_case_name() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(tmp.path(), &["validate"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("NAME") || stderr(&o).contains("required"));
    assert!(!tmp.path().join("validation").exists());
}

/// Negative numbers reach the real checks instead of clap's "unexpected
/// argument '-3'".
#[test]
fn negative_values_get_the_real_check() {
    let tmp = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["run", "--times", "-1,2"], "times"),
        (vec!["run", "--exact-below", "-3"], "exact-below"),
        (vec!["mc", "--seed", "-1"], "seed"),
    ] {
        let o = smolsed(tmp.path(), &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = stderr(&o);
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// A run at n0 = 10¹⁰ comes at t/n0 of the run at n0 = 1 (t(s = 20) =
/// 4.662963), and the terminal shows it in scientific notation, not as
/// 0.000000.
#[test]
fn the_terminal_shows_small_times_in_scientific_notation() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &["run", "--n0", "1e10", "--s-values", "20", "--out", "n"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("4.662963e-10"), "{said}");
}

/// A named spectrum as the start (`--init exponential:20`): the whole
/// masses k get the spectrum's number in [k − ½, k + ½), a geometric start
/// of mean 1/(1 − e^{−1/20}) = 20.504166; the ODE holds that M1 to 10⁻⁹
/// and M0 = n0 to 10⁻⁸ at t = 10⁻⁹, the Monte Carlo's 50 000 particles (each mass
/// within one particle of its share) the M1 to 0.5% (measured −0.07%);
/// bad parameters are refused naming init.
#[test]
fn a_named_spectrum_starts_each_mean_field_engine() {
    let tmp = tempfile::tempdir().unwrap();
    let mean = 1.0 / (1.0 - (-1.0f64 / 20.0).exp());
    let first_row = |dir: &str| -> Vec<f64> {
        let text = std::fs::read_to_string(tmp.path().join(dir).join("moments.csv")).unwrap();
        text.lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let o = smolsed(
        tmp.path(),
        &[
            "run",
            "--init",
            "exponential:20",
            "--times",
            "1e-9",
            "--out",
            "ode",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = first_row("ode");
    // M0 has fallen by 4.2e-9 in that time (coagulation), M1 not at all
    assert!(
        (r[1] - 1.0).abs() < 1e-8 && (r[2] / mean - 1.0).abs() < 1e-9,
        "{r:?}"
    );
    let o = smolsed(
        tmp.path(),
        &[
            "mc",
            "--init",
            "exponential:20",
            "--particles",
            "50000",
            "--runs",
            "1",
            "--times",
            "1e-9",
            "--out",
            "mc",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = first_row("mc");
    assert!((r[2] / mean - 1.0).abs() < 5e-3, "{r:?} against {mean}");
    for bad in ["exponential:-3", "gamma:2", "lognormal:10:0", "weibull:2"] {
        let o = smolsed(tmp.path(), &["run", "--init", bad, "--out", "never"]);
        crate::common::assert_one_line_refusal(&o, "init", &bad);
    }
}

/// The README's exit codes are the ones the commands give: 0 for a run,
/// 2 for bad input, 1 for a run that cannot be computed (a kernel that gels
/// instantly on an uncapped grid), 3 for a Monte Carlo that stops before
/// its last output (130 for an interrupt: the Ctrl-C tests).
#[test]
fn the_readme_exit_codes_are_the_commands() {
    let readme =
        std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
            .unwrap();
    let line = readme.replace('\n', " ");
    assert!(
        line.contains("Exit codes: 0 done, 1 numerical failure or I/O, 2 bad input, 3 incomplete, 130 interrupted."),
        "the README's exit codes changed"
    );
    let tmp = tempfile::tempdir().unwrap();
    let cases: [(&[&str], i32); 4] = [
        (&["run", "--s-values", "20", "--out", "a"], 0),
        (&["run", "--alpha", "-1", "--out", "b"], 2),
        (
            &["run", "--alpha", "0.75", "--s-values", "5", "--out", "c"],
            1,
        ),
        (
            &[
                "mc",
                "--particles",
                "1000",
                "--runs",
                "1",
                "--times",
                "1,100000",
                "--out",
                "d",
            ],
            3,
        ),
    ];
    for (args, code) in cases {
        let o = smolsed(tmp.path(), args);
        assert_eq!(
            o.status.code(),
            Some(code),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}
