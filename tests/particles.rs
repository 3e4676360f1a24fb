//! `smolsed particles`: files, reproducibility, bad input.

mod common;
use common::{assert_refused, smolsed_with_threads};

#[test]
fn particle_runs_are_reproducible_and_complete() {
    let tmp = tempfile::tempdir().unwrap();
    let args = |out: &'static str, seed: &'static str| {
        vec![
            "particles",
            "--monomers",
            "20000",
            "--runs",
            "2",
            "--s-values",
            "20,50,100",
            "--seed",
            seed,
            "--out",
            out,
        ]
    };
    for (out, seed, threads) in [("a", "3", "1"), ("b", "3", "2"), ("c", "4", "2")] {
        let o = smolsed_with_threads(tmp.path(), &args(out, seed), Some(threads));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in [
        "moments.csv",
        "distribution.csv",
        "clusters.csv",
        "projections.csv",
    ] {
        let read = |d: &str| std::fs::read(tmp.path().join(d).join(f)).unwrap();
        assert_eq!(read("a"), read("b"), "{f} differs between 1 and 2 threads");
        assert_ne!(read("a"), read("c"), "{f} is the same for two seeds");
    }
    let clusters = std::fs::read_to_string(tmp.path().join("a/clusters.csv")).unwrap();
    assert!(clusters.starts_with("run,t,mass,rods,rg,r_enc,parent_a,parent_b"));
    assert!(clusters.lines().count() > 1000);
    // the analysis reads it: d_f with bootstrap errors over the two runs
    let o = smolsed_with_threads(tmp.path(), &["analyze", "a", "--df-window", "10:300"], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("a/exponents.json")).unwrap(),
    )
    .unwrap();
    let df = e["df"].as_f64().unwrap();
    assert!(df > 1.8 && df < 3.0, "d_f = {df}");
    assert_eq!(e["df_runs"], 2);
    let aspect = e["aspect_ratio"].as_f64().unwrap();
    assert!(aspect > 0.3 && aspect < 1.0, "aspect ratio {aspect}");
    assert!(tmp.path().join("a/aspect.csv").is_file());
}

#[test]
fn particles_bad_input_gets_one_line_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    assert_refused(
        tmp.path(),
        "particles",
        &[
            (&["--alpha", "0"], "alpha"),
            (&["--alpha", "1.5"], "alpha"),
            (&["--alpha", "nan"], "alpha"),
            (&["--monomers", "0"], "monomers"),
            (&["--monomers", "-3"], "monomers"),
            (&["--runs", "0"], "runs"),
            (&["--monomer", "plates"], "unknown monomer"),
            (&["--monomers", "1000", "--s-values", "400"], "too few"),
            (&["--s-values", "1"], "below the initial s"),
            (&["--s-values", "50,20"], "increasing"),
        ],
    );
}
