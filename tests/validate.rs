//! `smolsed validate all --quick`: every case writes its verdicts and
//! figures; the cases whose references hold at reduced sizes (exact
//! solutions, grid convergence, ODE against MC) pass.

mod common;
use common::smolsed;

#[test]
fn quick_validation_writes_every_verdict() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(
        tmp.path(),
        &[
            "validate", "all", "--quick", "--out", "res", "--work", "work",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let res = tmp.path().join("res");
    let all: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(res.join("verdicts.json")).unwrap()).unwrap();
    let all = all.as_array().unwrap();
    for case in [
        "exact",
        "convergence",
        "ode-vs-mc",
        "df-alpha",
        "tau-alpha",
        "phi-shape",
        "aspect",
        "rods-rosettes",
        "appendix",
    ] {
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
        let verdicts: Vec<_> = all.iter().filter(|v| v["case"] == case).collect();
        assert!(!verdicts.is_empty(), "{case} has no verdict");
        if ["exact", "ode-vs-mc"].contains(&case) {
            for v in &verdicts {
                assert_eq!(v["pass"], true, "{v}");
            }
        }
    }
    // the judged convergence rows (B = 20 against the finest grid) pass
    let judged: Vec<_> = all
        .iter()
        .filter(|v| v["case"] == "convergence" && !v["pass"].is_null())
        .collect();
    assert_eq!(judged.len(), 3);
    assert!(judged.iter().all(|v| v["pass"] == true), "{judged:?}");
    let table = std::fs::read_to_string(res.join("verdicts.md")).unwrap();
    assert_eq!(
        table.lines().filter(|l| l.starts_with("| ")).count(),
        all.len() + 1
    );
}

#[test]
fn unknown_validation_case_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let o = smolsed(tmp.path(), &["validate", "everything"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown validation case"));
    assert!(!tmp.path().join("validation").exists());
}
