//! `smolsed particles`: files, reproducibility, bad input.

#[cfg(unix)]
use crate::common::sigterm_once;
use crate::common::{assert_refused, column, smolsed, smolsed_with_threads};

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
    // the analysis reads it: d_f over the two runs (errors from the residuals:
    // a bootstrap needs four)
    let o = smolsed_with_threads(tmp.path(), &["analyze", "a", "--df-window", "10:300"], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("a/exponents.json")).unwrap(),
    )
    .unwrap();
    let df = e["df"].as_f64().unwrap();
    // against 1 / the least-squares slope of ln R_g on ln m (R_g scatters
    // at a given m, m does not) over the same window's clusters straight
    // from clusters.csv, each factor-2 mass bin weighted equally as the
    // analysis's fit of the bins' means is
    let mut pts: Vec<(f64, f64, i32)> = Vec::new();
    for l in clusters.lines().skip(1) {
        let f: Vec<f64> = l
            .split(',')
            .map(|v| v.parse().unwrap_or(f64::NAN))
            .collect();
        if (10.0..=300.0).contains(&f[2]) {
            pts.push((f[2].ln(), f[4].ln(), f[2].log2().floor() as i32));
        }
    }
    let mut per_bin = std::collections::HashMap::new();
    for p in &pts {
        *per_bin.entry(p.2).or_insert(0.0) += 1.0;
    }
    let w: Vec<f64> = pts.iter().map(|p| 1.0 / per_bin[&p.2]).collect();
    let sw: f64 = w.iter().sum();
    let mx = pts.iter().zip(&w).map(|(p, w)| w * p.0).sum::<f64>() / sw;
    let my = pts.iter().zip(&w).map(|(p, w)| w * p.1).sum::<f64>() / sw;
    let sxy: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.0 - mx) * (p.1 - my))
        .sum();
    let sxx: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.0 - mx).powi(2))
        .sum();
    let direct = sxx / sxy;
    // measured 2.3489 against 2.3504
    assert!((df - direct).abs() < 0.01, "d_f = {df}, directly {direct}");
    assert_eq!(e["df_runs"], 2);
    let aspect = e["aspect_ratio"].as_f64().unwrap();
    // against the mean of D_w/D over the projections with D ≥ 5 rod
    // lengths, recomputed from projections.csv's two lengths
    let projections = std::fs::read_to_string(tmp.path().join("a/projections.csv")).unwrap();
    let mut head = projections.lines().next().unwrap().split(',');
    let col = |name: &str| {
        projections
            .lines()
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == name)
            .unwrap()
    };
    let (dm, dw) = (col("d_max"), col("d_width"));
    assert!(head.any(|c| c == "aspect"));
    let ratios: Vec<f64> = projections
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<f64> = l
                .split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect();
            (f[dm] >= 5.0).then(|| f[dw] / f[dm])
        })
        .collect();
    let direct = ratios.iter().sum::<f64>() / ratios.len() as f64;
    // measured 4.8e-12 (the CSV's 10 digits)
    assert!(
        (aspect - direct).abs() < 1e-10,
        "aspect ratio {aspect}, directly {direct}"
    );
    assert_eq!(
        e["aspect_ratio_clusters"].as_u64(),
        Some(ratios.len() as u64),
        "{e}"
    );
    assert!(tmp.path().join("a/aspect.csv").is_file());
}

#[test]
fn particles_bad_input_gets_one_line_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    assert_refused(
        tmp.path(),
        "particles",
        &[
            (&["--alpha", "-0.1"], "alpha"),
            (&["--alpha", "1.5"], "alpha"),
            (&["--alpha", "nan"], "alpha"),
            (&["--monomers", "0"], "monomers"),
            (&["--monomers", "-3"], "monomers"),
            (&["--runs", "0"], "runs"),
            (&["--monomer", "plates"], "unknown monomer"),
            (&["--monomers", "1000", "--s-values", "400"], "too few"),
            (&["--s-values", "1"], "below the initial s"),
            (&["--s-values", "50,20"], "increasing"),
            (&["--checkpoint-every", "-1"], "checkpoint-every"),
            (&["--time-limit", "nan"], "time-limit"),
            (&["--threads", "0"], "threads"),
            (&["--alpha", "1"], "same speed"),
        ],
    );
}

/// The ends of α: v = 1/R_g (α = 0) with rods, and α = 1, where rods all
/// fall at one speed, with the mixed monomer; the `--threads` flag gives
/// the same files for 1 and 2 threads, and the mass of the mixed monomer
/// (1.5 a primary) is in its moments.
#[test]
fn alpha_0_and_1_run_and_the_threads_flag_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    for (alpha, monomer) in [("0", "rods"), ("1", "mixed")] {
        for threads in ["1", "2"] {
            let out = format!("a{alpha}-t{threads}");
            let o = smolsed(
                tmp.path(),
                &[
                    "particles",
                    "--alpha",
                    alpha,
                    "--monomer",
                    monomer,
                    "--monomers",
                    "20000",
                    "--s-values",
                    "10,30",
                    "--threads",
                    threads,
                    "--out",
                    &out,
                ],
            );
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        for f in DATA {
            let read =
                |t: &str| std::fs::read(tmp.path().join(format!("a{alpha}-t{t}/{f}"))).unwrap();
            assert!(
                read("1") == read("2"),
                "alpha {alpha}: {f} differs between 1 and 2 threads"
            );
        }
        let moments =
            std::fs::read_to_string(tmp.path().join(format!("a{alpha}-t1/moments.csv"))).unwrap();
        let header: Vec<_> = moments.lines().next().unwrap().split(',').collect();
        let m1 = header.iter().position(|h| *h == "m1").unwrap();
        for line in moments.lines().skip(1) {
            let v: f64 = line.split(',').nth(m1).unwrap().parse().unwrap();
            // counts per unit volume (n0 = 1): M1 = 1.5; measured to 1e-15
            assert!((v - 1.5).abs() < 1e-9, "alpha {alpha}: M1 = {v}");
        }
    }
}

/// The data files of a finished particle run.
const DATA: [&str; 5] = [
    "moments.csv",
    "distribution.csv",
    "clusters.csv",
    "projections.csv",
    "samples.csv",
];

fn assert_same_results(a: &std::path::Path, b: &std::path::Path) {
    for f in DATA {
        let read = |d: &std::path::Path| std::fs::read(d.join(f)).unwrap();
        assert!(read(a) == read(b), "{f} differs after a resume");
    }
    let images = |d: &std::path::Path| {
        let mut v: Vec<_> = std::fs::read_dir(d.join("images"))
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                (e.file_name(), std::fs::read(e.path()).unwrap())
            })
            .collect();
        v.sort();
        v
    };
    let ia = images(a);
    assert!(!ia.is_empty(), "no sample images");
    assert!(ia == images(b), "sample images differ after a resume");
}

const RESUMABLE: [&str; 6] = ["particles", "--monomers", "60000", "--runs", "2", "--seed"];

#[test]
fn a_run_stopped_by_its_time_limit_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let mut straight = RESUMABLE.to_vec();
    straight.extend(["5", "--out", "straight"]);
    let o = smolsed_with_threads(tmp.path(), &straight, Some("2"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!tmp.path().join("straight/checkpoint").exists());

    // a limit already past at the run's first look at the clock (after
    // 2¹⁴ proposals, far fewer than the run needs), whatever the machine's
    // speed: every run stops there with a checkpoint
    let mut stopped = RESUMABLE.to_vec();
    stopped.extend(["5", "--out", "stopped", "--time-limit", "1e-6"]);
    let o = smolsed_with_threads(tmp.path(), &stopped, Some("2"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("--resume"), "{err}");
    assert!(tmp.path().join("stopped/checkpoint/run-1.bin").is_file());
    assert!(!tmp.path().join("stopped/moments.csv").exists());
    // resumed on one thread, with checkpoints on the way
    let o = smolsed_with_threads(
        tmp.path(),
        &[
            "particles",
            "--resume",
            "stopped",
            "--checkpoint-every",
            "0.2",
        ],
        Some("1"),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!tmp.path().join("stopped/checkpoint").exists());
    assert_same_results(&tmp.path().join("straight"), &tmp.path().join("stopped"));
}

#[cfg(unix)]
#[test]
fn sigterm_writes_a_checkpoint_and_the_resumed_run_matches() {
    let tmp = tempfile::tempdir().unwrap();
    let mut straight = RESUMABLE.to_vec();
    straight.extend(["6", "--out", "straight"]);
    assert!(smolsed(tmp.path(), &straight).status.success());

    let mut signalled = RESUMABLE.to_vec();
    signalled.extend(["6", "--out", "signalled"]);
    // signalled as soon as the run is under way (its checkpoint plan
    // exists): the stop handler is installed before the plan is written,
    // and the run takes far longer than the wait for the signal
    let plan = tmp.path().join("signalled/checkpoint/plan.json");
    let (code, err) = sigterm_once(tmp.path(), &signalled, &|| plan.exists());
    assert_eq!(code, Some(130), "{err}");
    let o = smolsed(tmp.path(), &["particles", "--resume", "signalled"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_results(&tmp.path().join("straight"), &tmp.path().join("signalled"));
}

#[test]
fn resume_refuses_what_it_cannot_continue() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("empty")).unwrap();
    std::fs::create_dir_all(tmp.path().join("bad/checkpoint")).unwrap();
    std::fs::write(tmp.path().join("bad/checkpoint/plan.json"), "{ not json").unwrap();
    for (args, needle) in [
        (vec!["--resume", "missing"], "no checkpoint"),
        (vec!["--resume", "empty"], "no checkpoint"),
        (vec!["--resume", "bad"], "damaged"),
        (
            vec!["--resume", "empty", "--alpha", "0.6"],
            "--alpha cannot be given",
        ),
    ] {
        let mut full = vec!["particles"];
        full.extend(args.iter().copied());
        let o = smolsed(tmp.path(), &full);
        crate::common::assert_one_line_refusal(&o, needle, &args);
    }
}

#[test]
fn rosettes_count_mass_in_monomer_units() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "particles",
            "--monomer",
            "rosettes",
            "--monomers",
            "6000",
            "--s-values",
            "4,8",
            "--out",
            "r",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("r/run.json")).unwrap())
            .unwrap();
    assert_eq!(meta["parameters"]["mass_unit"], 3.0);
    // M1 = 1.5 per unit volume (half of mass 1, half of mass 2), as for rods
    let moments = std::fs::read_to_string(tmp.path().join("r/moments.csv")).unwrap();
    let first: Vec<f64> = moments
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((first[2] - 1.5).abs() < 1e-12, "M1 = {}", first[2]);
    // every integer bin 1 … 6 is occupied at s = 4: no comb of threes
    let dist = std::fs::read_to_string(tmp.path().join("r/distribution.csv")).unwrap();
    let t0 = first[0];
    for m in 1..=6 {
        let count: f64 = dist
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|v| v.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .find(|r| (r[0] - t0).abs() < 1e-9 * t0 && (r[4] - m as f64).abs() < 1e-9)
            .map(|r| r[5])
            .unwrap();
        assert!(count > 0.0, "no clusters of mass {m}");
    }
}

/// The particles' absolute rate, against paper eq. 1 by hand: at the start
/// only unlike monomers approach (rods of length 1 and 2: r_enc = ½ and 1,
/// R_g = L/√12, v = L^α/R_g), at Γ = π (1.5)² √12 |1 − 2^{α−1}| per pair,
/// (N/2)² pairs in the volume V = N, so the close approaches by t are at
/// most R0 t = (N/4) π 2.25 √12 |1 − 2^{α−1}| t, and fewer by the clusters
/// already joined (1.2% at s = 1.7). Measured 0.9992 of R0 t (21 417
/// approaches, a Poisson σ of 0.0068); a rate × 1.05 or an exponent × 1.05
/// (each tried: the ratio 1.049) fails it.
#[test]
fn close_approaches_come_at_the_rate_of_paper_eq_1() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "particles",
            "--monomers",
            "200000",
            "--runs",
            "1",
            "--s-values",
            "1.7",
            "--out",
            "early",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("early/run.json")).unwrap())
            .unwrap();
    let approaches = meta["counters"]["close_approaches"].as_f64().unwrap();
    let moments = std::fs::read_to_string(tmp.path().join("early/moments.csv")).unwrap();
    let t: f64 = moments
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let (n, alpha) = (200_000.0, 0.55f64);
    let r0 =
        n / 4.0 * std::f64::consts::PI * 2.25 * 12f64.sqrt() * (1.0 - 2f64.powf(alpha - 1.0)).abs();
    let ratio = approaches / (r0 * t);
    assert!(
        (0.95..=1.02).contains(&ratio),
        "{approaches} approaches by t = {t}: {ratio} of R0 t"
    );
}

/// The memory estimate's share of clusters left at s
/// (`particle_memory::clusters_left`) bounds what runs leave: 40 000 rods
/// at α = 0.4, 0.6 and 0.65 to s = 200 (where the share falls slowest, at
/// α = 0.65), every output's clusters per initial cluster (M0 / n0, the
/// rods start has n0 = 1) below the bound, and the bound within 3× of the
/// largest share (it must not make the estimate useless either).
#[test]
fn the_clusters_left_bound_holds_for_the_runs() {
    use smolsed_study::engines::particle_memory::clusters_left;
    let tmp = tempfile::tempdir().unwrap();
    for alpha in ["0.4", "0.6", "0.65"] {
        let out = format!("a{alpha}");
        let o = smolsed(
            tmp.path(),
            &[
                "particles",
                "--alpha",
                alpha,
                "--monomers",
                "40000",
                "--runs",
                "1",
                "--seed",
                "9",
                "--s-values",
                "10,25,75,200",
                "--out",
                &out,
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(tmp.path().join(&out).join("moments.csv")).unwrap();
        let a: f64 = alpha.parse().unwrap();
        let mut nearest: f64 = 0.0;
        for line in text.lines().skip(1) {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            let (m0, s) = (v[1], v[4]);
            let bound = clusters_left(a, s);
            assert!(
                m0 <= bound,
                "alpha {alpha}: share {m0} at s = {s} above the bound {bound}"
            );
            nearest = nearest.max(m0 / bound);
        }
        eprintln!("alpha {alpha}: largest share / bound {nearest:.3}");
        assert!(
            nearest > 1.0 / 3.0,
            "alpha {alpha}: the bound is {:.1}x the share",
            1.0 / nearest
        );
    }
}

/// A spectrum start (`--init exponential:3`): each primary of whole mass k
/// is a rod of length k, counted by largest remainder from the binned
/// exponential p_k = q^{k−1} (1 − q), q = e^{−1/3} (computed here by hand:
/// each count within one of its share N p_k). M1 per unit volume is the
/// counts' mean mass exactly, and the close approaches by a time just past
/// the start come at paper eq. 1's rate for those rods (r_enc = k/2, R_g =
/// k/√12, v = k^α/R_g): R0 = (1/2V) Σ_kl c_k c_l π ((k + l)/2)² |v_k − v_l|,
/// V = N. Measured 1.006 of R0 t (6094 approaches, a Poisson σ of 0.013;
/// fewer by the clusters already joined, 1% at s = 1.01 s0); primaries of length 1
/// whatever their mass, or masses 1 and 2 only, would give another rate.
#[test]
fn a_spectrum_start_makes_rods_of_its_whole_masses() {
    let (n, alpha) = (100_000usize, 0.55f64);
    let q = (-1.0f64 / 3.0).exp();
    let shares: Vec<f64> = (1..=200)
        .map(|k| n as f64 * q.powi(k - 1) * (1.0 - q))
        .collect();
    let mut counts: Vec<usize> = shares.iter().map(|s| s.floor() as usize).collect();
    let mut order: Vec<usize> = (0..shares.len()).collect();
    order.sort_by(|&a, &b| {
        (shares[b] - shares[b].floor())
            .total_cmp(&(shares[a] - shares[a].floor()))
            .then(b.cmp(&a))
    });
    let left = n - counts.iter().sum::<usize>();
    for &k in order.iter().take(left) {
        counts[k] += 1;
    }
    let mass = |k: usize| (k + 1) as f64;
    let m1: f64 = counts
        .iter()
        .enumerate()
        .map(|(k, &c)| c as f64 * mass(k))
        .sum();
    let m2: f64 = counts
        .iter()
        .enumerate()
        .map(|(k, &c)| c as f64 * mass(k) * mass(k))
        .sum();
    let s0 = m2 / m1;
    let s = format!("{:.6}", 1.01 * s0);
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "particles",
            "--init",
            "exponential:3",
            "--monomers",
            "100000",
            "--runs",
            "1",
            "--s-values",
            &s,
            "--out",
            "spectrum",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("spectrum/run.json")).unwrap(),
    )
    .unwrap();
    let moments = tmp.path().join("spectrum/moments.csv");
    let (t, m1_run) = (column(&moments, "t")[0], column(&moments, "m1")[0]);
    assert!(
        (m1_run / (m1 / n as f64) - 1.0).abs() < 1e-14,
        "M1 {m1_run} against {}",
        m1 / n as f64
    );
    let speed = |k: f64| k.powf(alpha) / (k / 12f64.sqrt());
    let mut r0 = 0.0;
    for (a, &ca) in counts.iter().enumerate() {
        for (b, &cb) in counts.iter().enumerate() {
            let (ka, kb) = (mass(a), mass(b));
            r0 += ca as f64
                * cb as f64
                * std::f64::consts::PI
                * (0.5 * (ka + kb)).powi(2)
                * (speed(ka) - speed(kb)).abs();
        }
    }
    r0 /= 2.0 * n as f64;
    let approaches = meta["counters"]["close_approaches"].as_f64().unwrap();
    let ratio = approaches / (r0 * t);
    eprintln!("spectrum start: {approaches} approaches, {ratio:.4} of R0 t");
    assert!(
        (0.95..=1.02).contains(&ratio),
        "{approaches} approaches by t = {t}: {ratio} of R0 t"
    );
}
