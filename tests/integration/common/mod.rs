//! Helpers shared by the end-to-end tests of the binary.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// Runs `smolsed args…` in `dir`, with `RAYON_NUM_THREADS` set if given.
pub fn smolsed_with_threads(dir: &Path, args: &[&str], threads: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_smolsed"));
    c.args(args).current_dir(dir);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t);
    }
    c.output().expect("the binary runs")
}

/// Runs `smolsed args…` in `dir`.
pub fn smolsed(dir: &Path, args: &[&str]) -> Output {
    smolsed_with_threads(dir, args, None)
}

/// A refusal: exit code 2 and one line on stderr that contains `needle`.
pub fn assert_one_line_refusal(o: &Output, needle: &str, what: &dyn std::fmt::Debug) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{what:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{what:?}: not one line: {err}"
    );
    assert!(
        err.to_lowercase().contains(&needle.to_lowercase()),
        "{what:?}: '{err}' does not mention '{needle}'"
    );
}

/// Every case `(flags, word)` of `smolsed command flags… --out never` must
/// fail with exit code 2 and one line on stderr that contains `word`, and
/// write nothing.
pub fn assert_refused(dir: &Path, command: &str, cases: &[(&[&str], &str)]) {
    for (args, needle) in cases {
        let mut full = vec![command];
        full.extend_from_slice(args);
        full.extend_from_slice(&["--out", "never"]);
        let o = smolsed(dir, &full);
        assert_one_line_refusal(&o, needle, args);
        assert!(!dir.join("never").exists(), "{args:?} wrote output");
        assert!(!dir.join("runs").exists(), "{args:?} wrote output");
    }
}

/// Removes the digests of a run directory's tables from its run.json, as
/// a run written before they were recorded has none: a test that writes
/// tables by hand reaches the readers' checks behind the digests.
pub fn forget_digests(dir: &Path) {
    let path = dir.join("run.json");
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    meta.as_object_mut().unwrap().remove("files");
    std::fs::write(&path, serde_json::to_string_pretty(&meta).unwrap()).unwrap();
}

/// Starts `smolsed ARGS` in `dir`, waits (at most a minute) until
/// `under_way` holds — the run has written its plan, so its stop handler is
/// installed — sends it SIGTERM and returns its exit code and stderr.
#[cfg(unix)]
pub fn sigterm_once(
    dir: &Path,
    args: &[&str],
    under_way: &dyn Fn() -> bool,
) -> (Option<i32>, String) {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_smolsed"))
        .args(args)
        .current_dir(dir)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let waited = std::time::Instant::now();
    while !under_way() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it was under way");
        }
        if waited.elapsed() > std::time::Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("not under way after 60 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let kill = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The numeric columns of a CSV file, by name.
pub fn columns(path: &Path) -> Vec<(String, Vec<f64>)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    names
        .iter()
        .enumerate()
        .map(|(k, n)| (n.clone(), rows.iter().map(|r| r[k]).collect()))
        .collect()
}

/// One numeric column of a CSV file, by name.
pub fn column(path: &Path, name: &str) -> Vec<f64> {
    columns(path)
        .into_iter()
        .find(|c| c.0 == name)
        .unwrap_or_else(|| panic!("{} has no column {name}", path.display()))
        .1
}
