//! `validate`: one check per claim of the paper and of the design, each
//! run through the same library calls a user's commands make, each
//! writing its verdicts (reference, ours, error, tolerance, pass/fail),
//! the figures behind them and the data they were read from.
//!
//! The cases live one per file in `cases/`; [`CASES`] is the only list of
//! them. Results go to `RESULTS/NAME/` (the CLI's default is
//! `validation/results`, `validation/results-quick` with `--quick`), heavy
//! run directories to a work root, which later calls reuse: the particle
//! scan is shared by the d_f, τ, aspect-ratio and appendix cases and is
//! resumable like every scan.

mod cases;
pub mod expected;
mod judge;
pub mod stamp;
mod work;

/// What every case file uses.
pub(crate) mod prelude {
    pub(crate) use super::judge::*;
    pub(crate) use super::work::*;
    pub(crate) use super::{Ctx, Verdict};
    pub(crate) use crate::figures::{read_columns, render_figure};
    pub(crate) use smolsed_plot::{Figure, Mark, Series};
    pub(crate) use smolsed_study::IoContext;
    pub(crate) use smolsed_study::problem::{McProblem, RunOptions};
    pub(crate) use smolsed_study::scan::{Axes, Engine, Scan};
    pub(crate) use smolsed_study::{Result, Windows, usage};
    pub(crate) use std::path::{Path, PathBuf};
}

use expected::{Expected, Size};
use serde::{Deserialize, Serialize};
use smolsed_study::IoContext;
use smolsed_study::run_dir::{write_atomic, write_json_ordered};
use smolsed_study::{Result, usage};
use stamp::Build;
use std::path::{Path, PathBuf};

/// A case: its name and what it runs and judges (its results directory is
/// the second argument).
#[derive(Debug)]
pub struct Case {
    /// The name `smolsed validate NAME` takes.
    pub name: &'static str,
    run: fn(&Ctx, &Path) -> Result<Vec<Verdict>>,
}

/// The cases, in the order `all` runs them: the only list of them.
pub const CASES: [Case; 15] = [
    Case {
        name: "exact",
        run: cases::exact::exact,
    },
    Case {
        name: "convergence",
        run: cases::convergence::convergence,
    },
    Case {
        name: "ode-vs-mc",
        run: cases::ode_vs_mc::ode_vs_mc,
    },
    Case {
        name: "df-alpha",
        run: cases::df_alpha::df_alpha,
    },
    Case {
        name: "tau-alpha",
        run: cases::tau_alpha::tau_alpha,
    },
    Case {
        name: "phi-shape",
        run: cases::phi_shape::phi_shape,
    },
    Case {
        name: "aspect",
        run: cases::aspect::aspect,
    },
    Case {
        name: "rods-rosettes",
        run: cases::rods_rosettes::rods_rosettes,
    },
    Case {
        name: "appendix",
        run: cases::appendix::appendix,
    },
    Case {
        name: "tau-s",
        run: cases::tau_s::tau_s,
    },
    Case {
        name: "finite-size",
        run: cases::finite_size::finite_size,
    },
    Case {
        name: "bell",
        run: cases::bell::bell,
    },
    Case {
        name: "alpha-above-two-thirds",
        run: cases::alpha_above::alpha_above_two_thirds,
    },
    Case {
        name: "alpha-below-half",
        run: cases::alpha_below::alpha_below_half,
    },
    Case {
        name: "asymptote",
        run: cases::asymptote::asymptote,
    },
];

/// One checked claim.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// The case.
    pub case: String,
    /// Its stable id, `case/key` (by which `validation/expected.toml`
    /// finds it).
    pub id: String,
    /// What is checked.
    pub claim: String,
    /// The reference value, as the table shows it.
    pub reference: String,
    /// Our value, as the table shows it.
    pub ours: String,
    /// The difference, as the table shows it.
    pub error: String,
    /// The tolerance, as the table shows it.
    pub tolerance: String,
    /// Whether the claim holds against its reference; `None`: reported,
    /// not judged (no independent reference).
    pub pass: Option<bool>,
    /// The number judged (ours; the difference for a comparison of two
    /// measurements).
    pub value: Option<f64>,
    /// Its standard error.
    pub sigma: Option<f64>,
    /// The reference as a number.
    pub reference_value: Option<f64>,
    /// The largest |value − reference| allowed, in the value's units.
    pub tolerance_value: Option<f64>,
    /// Our result when it is a category (a small-x shape).
    pub outcome: Option<String>,
    /// Why the claim does not hold at this size, when it is a recorded
    /// known failure (the reason of `expected`).
    pub known_fail: Option<String>,
    /// The recorded known failure and whether this run still matches it.
    pub expected: Option<Expected>,
}

impl Verdict {
    /// A verdict that fails the validation: a judged claim that did not
    /// hold and is no recorded known failure, or a known failure whose
    /// value left its band. With `strict`, also a known failure whose claim
    /// now holds: the record is stale.
    pub fn is_failure(&self, strict: bool) -> bool {
        match &self.expected {
            Some(e) => !e.holds || (strict && self.pass == Some(true)),
            None => self.pass == Some(false),
        }
    }
}

/// The verdicts that fail the validation ([`Verdict::is_failure`]).
pub fn failures(verdicts: &[Verdict], strict: bool) -> Vec<&Verdict> {
    verdicts.iter().filter(|v| v.is_failure(strict)).collect()
}

/// `verdicts.json`: the build that judged and every verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdicts {
    /// The program's build.
    pub build: Build,
    /// The sizes run.
    pub size: Size,
    /// Every verdict, in case order.
    pub verdicts: Vec<Verdict>,
}

pub(crate) struct Ctx {
    pub(crate) quick: bool,
    results: PathBuf,
    work: PathBuf,
}

impl Ctx {
    fn work_dir(&self, name: &str) -> PathBuf {
        self.work.join(name)
    }

    /// A fresh run directory under the work root (cleared first).
    fn fresh(&self, name: &str) -> Result<PathBuf> {
        let d = self.work_dir(name);
        if d.exists() {
            std::fs::remove_dir_all(&d).io(|| format!("cannot clear {}", d.display()))?;
        }
        if let Some(p) = d.parent() {
            std::fs::create_dir_all(p).io(|| format!("cannot create {}", p.display()))?;
        }
        Ok(d)
    }
}

fn write_case(res: &Path, name: &str, verdicts: &Verdicts) -> Result<()> {
    write_atomic(res, "verdict.json", |w| {
        serde_json::to_writer_pretty(&mut *w, verdicts)?;
        writeln!(w)?;
        Ok(())
    })?;
    let verdicts = &verdicts.verdicts;
    write_atomic(res, "verdict.md", |w| {
        writeln!(w, "# {name}\n")?;
        write_table(w, verdicts)?;
        Ok(())
    })
}

fn write_table(w: &mut dyn std::io::Write, verdicts: &[Verdict]) -> std::io::Result<()> {
    writeln!(
        w,
        "| case | claim | reference | ours | error | tolerance | verdict |"
    )?;
    writeln!(w, "|---|---|---|---|---|---|---|")?;
    for v in verdicts {
        let mark = match (v.pass, &v.expected) {
            (Some(true), None) => "pass".to_string(),
            (Some(false), None) => "**fail**".to_string(),
            (None, None) => "reported".to_string(),
            (pass, Some(e)) => {
                let band = format!(
                    "{} ± {:.3} (measured at {})",
                    e.outcome
                        .as_ref()
                        .map_or(format!("{:.3}", e.value), |o| format!(
                            "{o}, {:.3}",
                            e.value
                        )),
                    e.band,
                    e.measured_at.chars().take(7).collect::<String>()
                );
                match (pass, e.holds) {
                    (_, false) => format!("**fail**: left its recorded band {band}: {}", e.reason),
                    (Some(true), true) => {
                        format!("pass (recorded as a known failure, {band}: stale)")
                    }
                    (_, true) => format!("known-fail, within {band}: {}", e.reason),
                }
            }
        };
        writeln!(
            w,
            "| {} | {} | {} | {} | {} | {} | {mark} |",
            v.case, v.claim, v.reference, v.ours, v.error, v.tolerance
        )?;
    }
    Ok(())
}

/// Where a validation writes: results and the reusable run directories.
#[derive(Debug, Clone)]
pub struct ValidateOptions {
    /// Reduced sizes (what CI runs).
    pub quick: bool,
    /// Results root (`NAME/verdict.{md,json}`, `NAME/figures/`).
    pub results: PathBuf,
    /// Where the run directories go.
    pub work: PathBuf,
}

/// The cases `names` asks for: `all`, one name, or names separated by
/// commas, in the order of [`CASES`].
fn cases_named(names: &str) -> Result<Vec<&'static Case>> {
    if names == "all" {
        return Ok(CASES.iter().collect());
    }
    let asked: Vec<&str> = names.split(',').map(str::trim).collect();
    if let Some(bad) = asked.iter().find(|n| !CASES.iter().any(|c| c.name == **n)) {
        return Err(usage(format!(
            "unknown validation case '{bad}' (expected all or one of {}, or several separated by commas)",
            CASES.map(|c| c.name).join(", ")
        )));
    }
    Ok(CASES.iter().filter(|c| asked.contains(&c.name)).collect())
}

/// Runs the cases `names` asks for (`all`, one, or a comma-separated list)
/// in order, judges every verdict against the recorded known failures,
/// writes each case's verdicts and `verdicts.{md,json}` of those run into
/// the results root. A work root that holds another build's runs is
/// emptied first and `say` is told so. `report(case, verdicts, seconds)` is
/// called after each case.
pub fn validate(
    names: &str,
    opts: &ValidateOptions,
    say: &dyn Fn(&str),
    report: &dyn Fn(&str, &[Verdict], f64),
) -> Result<Verdicts> {
    let cases = cases_named(names)?;
    let ctx = Ctx {
        quick: opts.quick,
        results: opts.results.clone(),
        work: opts.work.clone(),
    };
    let build = Build::this();
    stamp::claim_work_root(&ctx.work, &build, say)?;
    let size = if ctx.quick { Size::Quick } else { Size::Full };
    let table = expected::table();
    let mut all = Verdicts {
        build: build.clone(),
        size,
        verdicts: Vec::new(),
    };
    for case in cases {
        let started = std::time::Instant::now();
        let res = ctx.results.join(case.name);
        std::fs::create_dir_all(res.join("figures"))
            .io(|| format!("cannot create {}", res.display()))?;
        let mut verdicts = (case.run)(&ctx, &res)
            .map_err(|e| e.context(format!("validation case {}", case.name)))?;
        expected::apply(&mut verdicts, size, &table);
        let one = Verdicts {
            build: build.clone(),
            size,
            verdicts,
        };
        write_case(&res, case.name, &one)?;
        report(case.name, &one.verdicts, started.elapsed().as_secs_f64());
        all.verdicts.extend(one.verdicts);
    }
    write_summary(&ctx, names, &all)?;
    Ok(all)
}

/// `verdicts.md` and `verdicts.json` of the cases run.
fn write_summary(ctx: &Ctx, names: &str, all: &Verdicts) -> Result<()> {
    let quick = if ctx.quick { " --quick" } else { "" };
    write_atomic(&ctx.results, "verdicts.md", |w| {
        writeln!(
            w,
            "# Verdicts{}\n\nBuild {}. Regenerate with `cargo run --release -- validate {names}{quick}`.\n",
            if ctx.quick { " (quick sizes)" } else { "" },
            all.build.describe()
        )?;
        writeln!(
            w,
            "A claim that does not hold at the size run is a recorded known failure \
             (validation/expected.toml: the value measured, a band of at least three standard \
             errors and the stated systematic, the reason, the build that measured it), judged \
             every run: `smolsed validate` exits 1 when a claim that is no known failure fails \
             or a known failure leaves its band (`--strict`: also when a known failure holds, \
             so that the record is stale).\n"
        )?;
        write_table(w, &all.verdicts)
    })?;
    write_json_ordered(&ctx.results, "verdicts.json", all)
}

#[cfg(test)]
mod tests {
    use super::judge::*;
    use super::*;

    #[test]
    fn same_needs_the_difference_within_tolerance_and_error() {
        // 0.128 ± 0.013 (the rods against rosettes at full size): 10 σ
        assert!(!same_within(0.128, 0.013, 0.1));
        // within 0.1 but 6.8 σ: not the same
        assert!(!same_within(0.068, 0.01, 0.1));
        // within 3 σ but beyond the tolerance
        assert!(!same_within(0.15, 0.06, 0.1));
        assert!(same_within(0.05, 0.02, 0.1));
        assert!(same_within(-0.05, 0.02, 0.1));
        assert!(!same_within(f64::NAN, 0.02, 0.1));
        let v = same("c", "k", "claim".into(), (2.1, 0.01), (2.0, 0.01), 0.2);
        assert_eq!(v.pass, Some(false), "{v:?}");
        assert_eq!(
            (v.value, v.reference_value, v.tolerance_value),
            (Some(2.1 - 2.0), Some(0.0), Some(0.2))
        );
        let v = same("c", "k", "claim".into(), (2.01, 0.01), (2.0, 0.01), 0.2);
        assert_eq!(v.pass, Some(true), "{v:?}");
        assert_eq!(v.id, "c/k");
    }

    #[test]
    fn a_missing_number_is_an_error_naming_file_and_key() {
        let v: serde_json::Value = serde_json::json!({"df": 2.1, "tau": null, "shape": "bell"});
        let file = Path::new("run/exponents.json");
        assert_eq!(num(&v, "df", file).unwrap(), 2.1);
        for key in ["tau", "shape", "absent"] {
            let e = num(&v, key, file).unwrap_err().to_string();
            assert!(e.contains("run/exponents.json") && e.contains(key), "{e}");
        }
    }

    /// A claim that fails fails the run unless it is a recorded known
    /// failure still in its band; a known failure out of its band fails;
    /// with `strict` a known failure that holds (a stale record) fails too.
    #[test]
    fn failures_are_unexpected_fails_and_broken_expectations() {
        let expected = |holds| Expected {
            value: 1.0,
            sigma: 0.1,
            band: 0.3,
            outcome: None,
            reason: "measured".into(),
            measured_at: "abc".into(),
            holds,
        };
        let v = |pass: Option<bool>, e: Option<Expected>| {
            let v = claim("c", "k", "claim").ours("1", 1.0, None);
            let v = match pass {
                Some(p) => v.judged(p),
                None => v,
            };
            Verdict {
                known_fail: e.as_ref().map(|e| e.reason.clone()),
                expected: e,
                ..v
            }
        };
        let all = [
            v(Some(true), None),
            v(None, None),
            v(Some(false), Some(expected(true))),
        ];
        assert!(failures(&all, false).is_empty());
        assert!(failures(&all, true).is_empty());
        let stale = v(Some(true), Some(expected(true)));
        assert!(!stale.is_failure(false) && stale.is_failure(true));
        let left = v(Some(false), Some(expected(false)));
        assert!(left.is_failure(false));
        let plain = v(Some(false), None);
        assert!(plain.is_failure(false));
        let mut table = Vec::new();
        write_table(&mut table, &[all[2].clone(), stale, left, plain]).unwrap();
        let table = String::from_utf8(table).unwrap();
        assert!(
            table.contains("known-fail, within 1.000 ± 0.300 (measured at abc): measured"),
            "{table}"
        );
        assert!(
            table.contains("stale") && table.contains("**fail**: left its recorded band"),
            "{table}"
        );
    }

    #[test]
    fn cases_are_named_one_by_one_or_in_lists_and_unknown_names_refused() {
        assert_eq!(cases_named("all").unwrap().len(), CASES.len());
        let two: Vec<&str> = cases_named("bell,exact")
            .unwrap()
            .iter()
            .map(|c| c.name)
            .collect();
        assert_eq!(two, ["exact", "bell"], "in the order of CASES");
        let e = cases_named("exact,nope").unwrap_err().to_string();
        assert!(e.contains("'nope'"), "{e}");
    }
}
