//! `smolsed scan` and `smolsed merge`: a scan split into three shards and
//! merged equals the scan run whole; a scan run again skips finished points
//! and redoes half-written ones; a particle scan split or stopped by a
//! signal and resumed gives the whole scan's bytes; bad input is refused.

#[cfg(unix)]
use crate::common::sigterm_once;
use crate::common::smolsed;
use std::path::Path;

const SCAN: [&str; 7] = [
    "scan",
    "--engine",
    "mc",
    "--alpha",
    "0.55:0.65:0.05,0.8",
    "--particles",
    "20000",
];

fn scan_into(dir: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    let mut args = SCAN.to_vec();
    args.extend(["--runs", "2", "--seed", "4", "--out", out]);
    args.extend_from_slice(extra);
    smolsed(dir, &args)
}

/// summary.csv without the wall-time column (before `note` and `doubtful`).
fn summary(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    assert!(
        text.lines()
            .next()
            .unwrap()
            .ends_with(",wall_seconds,note,doubtful")
    );
    // the wall time is the 17th field, before `note` (which may be quoted
    // and hold commas)
    let wall = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "wall_seconds")
        .unwrap();
    text.lines()
        .map(|l| {
            let mut cols: Vec<&str> = l.splitn(wall + 2, ',').collect();
            cols.remove(wall);
            cols.join(",")
        })
        .collect()
}

#[test]
fn three_shards_merged_equal_the_whole_scan() {
    let tmp = tempfile::tempdir().unwrap();
    let o = scan_into(tmp.path(), "whole", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let whole = summary(&tmp.path().join("whole"));
    assert_eq!(whole.len(), 5, "{whole:?}");
    assert!(
        whole[1].starts_with("alpha-0.550,0.55,2.222"),
        "{}",
        whole[1]
    );
    for i in 0..3 {
        let shard = format!("{i}/3");
        let o = scan_into(tmp.path(), &format!("shard{i}"), &["--shard", &shard]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // an incomplete set of shards is refused
    let o = smolsed(tmp.path(), &["merge", "shard0", "shard2", "--out", "bad"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!tmp.path().join("bad").exists());
    let o = smolsed(
        tmp.path(),
        &["merge", "shard2", "shard0", "shard1", "--out", "merged"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary(&tmp.path().join("merged")), whole);
    for point in ["alpha-0.550", "alpha-0.800"] {
        for f in ["moments.csv", "distribution.csv", "exponents.json"] {
            let read = |d: &str| std::fs::read(tmp.path().join(d).join(point).join(f)).unwrap();
            assert!(read("whole") == read("merged"), "{point}/{f} differs");
        }
    }
    // shards of another scan are refused
    let mut other = SCAN.to_vec();
    other.extend(["--runs", "3", "--out", "other", "--shard", "0/3"]);
    assert!(smolsed(tmp.path(), &other).status.success());
    let o = smolsed(
        tmp.path(),
        &["merge", "other", "shard1", "shard2", "--out", "mixed"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("different scan"), "{err}");
    assert!(!tmp.path().join("mixed").exists());

    // the other refusals, each one line, nothing written: a scan that was
    // not split, a shard given twice, a point not finished in its shard,
    // a damaged point.json
    copy_dir(&tmp.path().join("shard1"), &tmp.path().join("unfinished"));
    let point = std::fs::read_dir(tmp.path().join("unfinished"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.join("point.json").is_file())
        .expect("shard 1 has a point");
    std::fs::remove_file(point.join("point.json")).unwrap();
    copy_dir(&tmp.path().join("shard1"), &tmp.path().join("damaged"));
    let name = point.file_name().unwrap();
    std::fs::write(
        tmp.path().join("damaged").join(name).join("point.json"),
        "{ \"alpha\": ",
    )
    .unwrap();
    for (shards, needle) in [
        (["whole", "shard1", "shard2"], "not a shard"),
        (["shard0", "shard1", "shard1"], "given twice"),
        (["shard0", "unfinished", "shard2"], "not complete"),
        (["shard0", "damaged", "shard2"], "damaged"),
    ] {
        let mut args = vec!["merge"];
        args.extend(shards);
        args.extend(["--out", "refused"]);
        let o = smolsed(tmp.path(), &args);
        crate::common::assert_one_line_refusal(&o, needle, &shards);
        assert!(
            !tmp.path().join("refused").exists(),
            "{shards:?} wrote output"
        );
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let dest = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &dest);
        } else {
            std::fs::copy(&p, &dest).unwrap();
        }
    }
}

#[test]
fn a_scan_run_again_skips_done_points_and_redoes_half_written_ones() {
    let tmp = tempfile::tempdir().unwrap();
    assert!(scan_into(tmp.path(), "s", &[]).status.success());
    let before = summary(&tmp.path().join("s"));
    let done = tmp.path().join("s/alpha-0.600/point.json");
    let stamp = std::fs::metadata(&done).unwrap().modified().unwrap();
    // half-written: the run finished but the analysis did not
    let half = tmp.path().join("s/alpha-0.650");
    std::fs::remove_file(half.join("point.json")).unwrap();
    std::fs::remove_file(half.join("exponents.json")).unwrap();
    std::fs::write(half.join("moments.csv"), "garbage").unwrap();
    let o = scan_into(tmp.path(), "s", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::metadata(&done).unwrap().modified().unwrap(), stamp);
    assert!(half.join("point.json").is_file());
    assert_eq!(summary(&tmp.path().join("s")), before);
    // the same directory with other parameters is refused
    let mut other = SCAN.to_vec();
    other.extend(["--runs", "3", "--out", "s"]);
    let o = smolsed(tmp.path(), &other);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different scan"));
}

#[test]
fn scan_bad_input_gets_one_line_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["--engine", "fem", "--alpha", "0.5"], "unknown engine"),
        (vec!["--alpha", "0.2:0.1:0.05"], "--alpha"),
        (vec!["--alpha", "1.5"], "(0, 1]"),
        (vec!["--alpha", "0.5", "--shard", "3/3"], "--shard"),
        (vec!["--alpha", "0.5", "--force"], "--force"),
        (vec!["--alpha", "0.5", "--rtol", "-1"], "rtol"),
        (
            vec!["--engine", "mc", "--alpha", "0.55", "--particles", "1"],
            "--particles",
        ),
        (vec!["--alpha", "0.5", "--kernels", "sum"], "engine flag"),
        (
            vec!["--engine", "particles", "--alpha", "0.5", "--df", "2"],
            "--df",
        ),
        (vec!["--alpha", "0.5", "--tau-window", "3"], "tau-window"),
        (
            vec!["--engine", "ode"],
            "required arguments were not provided: --alpha",
        ),
    ] {
        let mut full = vec!["scan"];
        full.extend(args.iter().copied());
        full.extend(["--out", "never"]);
        let o = smolsed(tmp.path(), &full);
        crate::common::assert_one_line_refusal(&o, needle, &args);
        assert!(!tmp.path().join("never").exists(), "{args:?} wrote output");
    }
}

#[test]
fn scan_and_merge_leave_a_taken_directory_alone() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("taken")).unwrap();
    std::fs::write(tmp.path().join("taken/notes.txt"), "mine").unwrap();
    assert!(
        scan_into(tmp.path(), "s", &["--shard", "0/1"])
            .status
            .success()
    );
    for args in [
        vec!["scan", "--alpha", "0.55", "--out", "taken"],
        vec!["merge", "s", "--out", "taken"],
    ] {
        let o = smolsed(tmp.path(), &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("choose another output directory"),
            "{args:?}: {err}"
        );
    }
    let kept: Vec<_> = std::fs::read_dir(tmp.path().join("taken"))
        .unwrap()
        .collect();
    assert_eq!(kept.len(), 1);
    assert_eq!(
        std::fs::read_to_string(tmp.path().join("taken/notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn scan_help_lists_the_scan_flags() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(tmp.path(), &["scan", "--help"]);
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    for flag in [
        "--engine",
        "--alpha",
        "--df",
        "--bins-per-decade",
        "--shard",
        "--out",
    ] {
        assert!(help.contains(flag), "scan --help does not list {flag}");
    }
}

#[test]
fn df_and_bins_per_decade_are_swept_too() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "scan",
            "--alpha",
            "0.6",
            "--df",
            "2.6,2.8",
            "--bins-per-decade",
            "10,20",
            "--out",
            "map",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows: Vec<Vec<String>> = std::fs::read_to_string(tmp.path().join("map/summary.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let got: Vec<(&str, &str, &str)> = rows
        .iter()
        .map(|r| (r[0].as_str(), r[2].as_str(), r[4].as_str()))
        .collect();
    assert_eq!(
        got,
        [
            ("alpha-0.600-df-2.600-b10", "2.6", "10"),
            ("alpha-0.600-df-2.600-b20", "2.6", "20"),
            ("alpha-0.600-df-2.800-b10", "2.8", "10"),
            ("alpha-0.600-df-2.800-b20", "2.8", "20"),
        ]
    );
    // each point ran with its own d_f and grid (both d_f keep
    // nu = max(alpha + 1/d_f, 2/d_f) below 1: an instantly gelling point
    // would be recorded as one that cannot run without --max-mass)
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("map/alpha-0.600-df-2.800-b10/run.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(meta["parameters"]["kernel"]["df"], 2.8);
    assert_eq!(meta["parameters"]["grid"]["bins_per_decade"], 10);
}

/// A point whose run warns (a capped grid that lost 74% of its mass) has
/// the warning on stderr and in the summary's `note`, and the fits its
/// analysis doubts in `doubtful`.
#[test]
fn a_points_warnings_reach_the_terminal_and_the_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "scan",
            "--engine",
            "ode",
            "--alpha",
            "0.55",
            "--max-mass",
            "200",
            "--s-values",
            "20,50,100",
            "--out",
            "cap",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: point alpha-0.550:") && err.contains("left the grid"),
        "{err}"
    );
    let text = std::fs::read_to_string(tmp.path().join("cap/summary.csv")).unwrap();
    let row = text.lines().nth(1).unwrap();
    assert!(row.contains("73.768% by the last"), "{row}");
    assert!(
        row.ends_with("tau;small_x_shape;tail;growth;tau_predicted;collapse"),
        "{row}"
    );
}

const PARTICLE_SCAN: [&str; 11] = [
    "scan",
    "--engine",
    "particles",
    "--alpha",
    "0.55,0.6",
    "--monomers",
    "60000",
    "--runs",
    "2",
    "--seed",
    "3",
];

/// The files of a particle point that must not depend on how the scan was
/// run (split, interrupted): the data and the analysis.
const PARTICLE_FILES: [&str; 5] = [
    "moments.csv",
    "clusters.csv",
    "projections.csv",
    "distribution.csv",
    "exponents.json",
];

fn same_particle_points(a: &Path, b: &Path) {
    assert_eq!(summary(a), summary(b));
    for point in ["alpha-0.550", "alpha-0.600"] {
        for f in PARTICLE_FILES {
            let read = |d: &Path| std::fs::read(d.join(point).join(f)).unwrap();
            assert!(read(a) == read(b), "{point}/{f} differs");
        }
    }
}

/// A particle scan split into two shards and merged, and a particle scan
/// stopped by SIGTERM mid-run and run again (its points resumed from their
/// checkpoints), each give the files of the scan run whole, to the byte.
#[cfg(unix)]
#[test]
fn a_particle_scan_split_or_interrupted_gives_the_whole_scans_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |out: &str, extra: &[&str]| {
        let mut args = PARTICLE_SCAN.to_vec();
        args.extend(["--out", out]);
        args.extend_from_slice(extra);
        let o = smolsed(tmp.path(), &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run("whole", &[]);
    run("shard0", &["--shard", "0/2"]);
    run("shard1", &["--shard", "1/2"]);
    let o = smolsed(
        tmp.path(),
        &["merge", "shard1", "shard0", "--out", "merged"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    same_particle_points(&tmp.path().join("whole"), &tmp.path().join("merged"));

    let mut args = PARTICLE_SCAN.to_vec();
    args.extend(["--out", "stopped"]);
    // signalled as soon as a point's run is under way (its plan written):
    // the stop handler is installed before, and a point runs far longer
    let plan = |p: &str| {
        tmp.path()
            .join("stopped")
            .join(p)
            .join("checkpoint/plan.json")
    };
    let (code, err) = sigterm_once(tmp.path(), &args, &|| {
        plan("alpha-0.550").exists() || plan("alpha-0.600").exists()
    });
    assert_eq!(code, Some(130), "{err}");
    assert!(
        plan("alpha-0.550").exists() || plan("alpha-0.600").exists(),
        "no checkpoint kept: {err}"
    );
    // run again: the point with a plan resumes from it (a point directory
    // without one would be cleared and run afresh), and ends without it
    let had_plan: Vec<&str> = ["alpha-0.550", "alpha-0.600"]
        .into_iter()
        .filter(|p| plan(p).exists())
        .collect();
    run("stopped", &[]);
    assert!(!plan("alpha-0.550").exists() && !plan("alpha-0.600").exists());
    for p in had_plan {
        let meta: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(tmp.path().join("stopped").join(p).join("run.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(meta["resumed"], true, "{p} was run afresh, not resumed");
    }
    same_particle_points(&tmp.path().join("whole"), &tmp.path().join("stopped"));
}
