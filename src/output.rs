//! Run directories and files that are either complete or absent.

use crate::usage;
use anyhow::Context;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Checks that `out` can take a run: absent, an empty directory, or any
/// directory with `force`. Creates nothing, so a run can refuse bad input
/// before it writes anything.
pub fn check_out_dir(out: Option<&Path>, force: bool) -> anyhow::Result<()> {
    let Some(dir) = out else { return Ok(()) };
    if !dir.exists() {
        return Ok(());
    }
    if !dir.is_dir() {
        return Err(usage(format!(
            "output path {} exists and is not a directory",
            dir.display()
        )));
    }
    let non_empty = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .next()
        .is_some();
    if non_empty && !force {
        return Err(usage(format!(
            "output directory {} is not empty (use --force to overwrite)",
            dir.display()
        )));
    }
    Ok(())
}

/// Creates the output directory: `out` if given (checked again by
/// [`check_out_dir`]), else a new `runs/run-NNNN` that no earlier run used.
pub fn prepare_run_dir(out: Option<&Path>, force: bool) -> anyhow::Result<PathBuf> {
    check_out_dir(out, force)?;
    match out {
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            Ok(dir.to_path_buf())
        }
        None => {
            let root = Path::new("runs");
            std::fs::create_dir_all(root).context("cannot create runs/")?;
            for k in 1..1_000_000 {
                let dir = root.join(format!("run-{k:04}"));
                match std::fs::create_dir(&dir) {
                    Ok(()) => return Ok(dir),
                    Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                    Err(e) => return Err(e).context(format!("cannot create {}", dir.display())),
                }
            }
            anyhow::bail!("no free run directory under runs/")
        }
    }
}

/// Writes `name` in `dir` through a hidden temporary file renamed into place,
/// so an interrupted run never leaves a half-written file under the real name.
pub fn write_atomic(
    dir: &Path,
    name: &str,
    fill: impl FnOnce(&mut dyn Write) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let tmp = dir.join(format!(".{name}.partial"));
    let path = dir.join(name);
    {
        let file = std::fs::File::create(&tmp)
            .with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        w.flush()?;
        w.get_ref().sync_all().ok();
    }
    std::fs::rename(&tmp, &path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// `moments.csv` (`t,m0,m1,m2,s` then the standard errors
/// `m0_se,m1_se,m2_se,s_se,t_se`) and `distribution.csv` (the ODE's columns
/// then `count_se`) of an ensemble of stochastic runs (MC or particles).
pub fn write_ensemble_tables(
    dir: &Path,
    grid: &smolsed_kernel::MassGrid,
    outputs: &[smolsed_mc::OutputStats],
) -> anyhow::Result<()> {
    write_atomic(dir, "moments.csv", |w| {
        writeln!(w, "t,m0,m1,m2,s,m0_se,m1_se,m2_se,s_se,t_se")?;
        for o in outputs {
            let [m0, m1, m2] = o.moments;
            writeln!(
                w,
                "{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}",
                o.t.0, m0.0, m1.0, m2.0, o.s.0, m0.1, m1.1, m2.1, o.s.1, o.t.1
            )?;
        }
        Ok(())
    })?;
    write_atomic(dir, "distribution.csv", |w| {
        writeln!(w, "t,bin,m_lo,m_hi,m,count,density,count_se")?;
        for o in outputs {
            for (b, (bin, &(c, se))) in grid.bins().iter().zip(&o.counts).enumerate() {
                writeln!(
                    w,
                    "{:.12e},{b},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.6e}",
                    o.t.0,
                    bin.lo,
                    bin.hi,
                    bin.pivot,
                    c,
                    c / bin.width(),
                    se
                )?;
            }
        }
        Ok(())
    })
}

/// `run.json`'s common head — program, version, engine and command line —
/// merged with an engine's own entries.
pub fn run_metadata(
    engine: &str,
    command_line: &[String],
    rest: serde_json::Value,
) -> serde_json::Value {
    let mut meta = serde_json::json!({
        "program": "smolsed",
        "version": env!("CARGO_PKG_VERSION"),
        "engine": engine,
        "command_line": command_line,
    });
    if let (Some(head), serde_json::Value::Object(body)) = (meta.as_object_mut(), rest) {
        head.extend(body);
    }
    meta
}

/// A progress spinner (`{spinner} {elapsed} {msg}`) on stderr. All spinners
/// of one process share a `MultiProgress`, so the points of a scan running
/// in parallel each keep their own line; like every indicatif bar they hide
/// themselves when stderr is not a terminal.
pub fn spinner() -> indicatif::ProgressBar {
    static MULTI: std::sync::OnceLock<indicatif::MultiProgress> = std::sync::OnceLock::new();
    let bar = MULTI
        .get_or_init(indicatif::MultiProgress::new)
        .add(indicatif::ProgressBar::new_spinner());
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {elapsed} {msg}")
            .expect("a valid template"),
    );
    bar
}
