//! `smolsed validate --quick`, split in two so that the cores share it:
//! every case writes its verdicts and figures; every judged claim holds or
//! is a recorded known failure (validation/expected.toml) whose value stays
//! in its band — the particle claims included, none excused — and every
//! case but the particles' d_f and τ has a judged claim that holds.

use crate::common::smolsed;

use smolsed_report::validate::CASES;

/// The cases that share the particle scan of the quick validation, and the
/// others: the two halves of the quick validation.
const WITH_PARTICLE_SCAN: &str =
    "ode-vs-mc,df-alpha,tau-alpha,phi-shape,aspect,rods-rosettes,appendix,tau-s";
const WITHOUT: &str =
    "exact,convergence,finite-size,bell,alpha-above-two-thirds,alpha-below-half,asymptote";

fn quick_validation_holds(names: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "validate", names, "--quick", "--out", "res", "--work", "work",
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let res = tmp.path().join("res");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(res.join("verdicts.json")).unwrap()).unwrap();
    assert_eq!(file["size"], "quick");
    assert_eq!(file["build"]["version"], env!("CARGO_PKG_VERSION"));
    let all = file["verdicts"].as_array().unwrap();
    let cases: Vec<&str> = names.split(',').collect();
    for case in &cases {
        assert!(CASES.iter().any(|c| c.name == *case), "{case}");
        assert!(res.join(case).join("verdict.md").is_file(), "{case}");
        let pngs = std::fs::read_dir(res.join(case).join("figures"))
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "png")
            })
            .count();
        assert!(pngs > 0, "{case} has no figure");
        let verdicts: Vec<_> = all.iter().filter(|v| v["case"] == *case).collect();
        assert!(!verdicts.is_empty(), "{case} has no verdict");
        let mut held = 0;
        for v in &verdicts {
            let pass = &v["pass"];
            assert!(pass.is_boolean() || pass.is_null(), "{v}");
            assert!(
                v["id"].as_str().unwrap().starts_with(&format!("{case}/")),
                "{v}"
            );
            if !pass.is_null() {
                assert!(
                    v["value"].is_number() || v["outcome"].is_string(),
                    "a judged claim without its number: {v}"
                );
            }
            match v["expected"].as_object() {
                None => {
                    assert!(v["known_fail"].is_null(), "{v}");
                    assert_ne!(
                        pass, false,
                        "a claim that is no recorded known failure fails: {v}"
                    );
                    held += usize::from(pass == true);
                }
                Some(e) => {
                    assert_eq!(
                        e["holds"], true,
                        "a known failure left its recorded band: {v}"
                    );
                    assert_eq!(
                        pass, false,
                        "a recorded known failure holds (stale record): {v}"
                    );
                    assert!(!e["reason"].as_str().unwrap().trim().is_empty(), "{v}");
                }
            }
        }
        // at quick size (30 000 rods to s = 100) no particle d_f and no τ
        // of df-alpha and tau-alpha holds, nor d_f = 2 below α = ½ (2.15–2.46
        // there): each is a recorded known failure
        if !["df-alpha", "tau-alpha", "alpha-below-half"].contains(case) {
            assert!(held > 0, "{case}: no judged claim holds");
        }
    }
    let table = std::fs::read_to_string(res.join("verdicts.md")).unwrap();
    assert_eq!(
        table.lines().filter(|l| l.starts_with("| ")).count(),
        all.len() + 1
    );
}

#[test]
fn quick_validation_of_the_cases_on_the_particle_scan() {
    quick_validation_holds(WITH_PARTICLE_SCAN);
}

#[test]
fn quick_validation_of_the_other_cases() {
    quick_validation_holds(WITHOUT);
    // the two halves are every case
    let mut both: Vec<&str> = WITH_PARTICLE_SCAN
        .split(',')
        .chain(WITHOUT.split(','))
        .collect();
    both.sort();
    let mut all: Vec<&str> = CASES.iter().map(|c| c.name).collect();
    all.sort();
    assert_eq!(both, all);
}

/// A work directory another build made is emptied, and said so, before its
/// runs could be judged.
#[test]
fn runs_of_another_build_are_not_reused() {
    let tmp = tempfile::tempdir().unwrap();
    let work = tmp.path().join("work");
    std::fs::create_dir_all(work.join("exact/sum")).unwrap();
    std::fs::write(
        work.join("build.json"),
        r#"{"version": "0.0.1", "commit": "0000000000000000000000000000000000000000", "changes": null}"#,
    )
    .unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "validate", "exact", "--quick", "--out", "res", "--work", "work",
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("holds runs of 0.0.1 (0000000") && err.contains("re-run"),
        "{err}"
    );
    let stamp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(work.join("build.json")).unwrap()).unwrap();
    assert_eq!(stamp["version"], env!("CARGO_PKG_VERSION"));
}

#[test]
fn unknown_validation_case_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(tmp.path(), &["validate", "everything"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown validation case"));
    assert!(!tmp.path().join("validation").exists());
}
