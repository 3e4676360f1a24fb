//! `smolsed run`, `smolsed mc` and `smolsed particles`: options to a
//! problem, the engine, the run directory, a summary on stdout.

use crate::args::{McArgs, ParticlesArgs, RunArgs};
use crate::progress::{Throttle, spinner};
use smolsed_study::engines::particles::{Control, Progress, Start, particles_into_dir};
use smolsed_study::run_dir::{EngineMeta, check_out_dir};
use smolsed_study::{McProblem, OdeProblem, ParticleProblem, RunData, StudyError, usage};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A library warning on stderr, its options spelled as flags.
fn warn(w: &str) {
    eprintln!("warning: {}", smolsed_study::options::spell(w, crate::flag));
}

fn command_line() -> Vec<String> {
    std::env::args().collect()
}

/// Says what `--force` will remove from a taken output directory (the
/// files of an earlier run, its analysis and figures, a checkpoint), once
/// the new run has finished (a run that fails leaves the earlier one), or
/// `at_start` (the particles, whose checkpoint lives in the directory).
fn warn_force(out: Option<&Path>, force: bool, at_start: bool) {
    let Some(dir) = out.filter(|_| force) else {
        return;
    };
    let owned = smolsed_study::run_dir::owned_entries(dir);
    if owned.is_empty() {
        return;
    }
    let checkpoint = if owned.iter().any(|n| n == "checkpoint") {
        " (the checkpoint is discarded: --resume would have continued it)"
    } else {
        ""
    };
    let (list, dir) = (owned.join(", "), dir.display());
    if at_start {
        // the particles keep their checkpoint in the directory from the start
        eprintln!(
            "warning: --force replaces the earlier run in {dir}: removing {list} now{checkpoint}"
        );
    } else {
        eprintln!(
            "warning: --force replaces the earlier run in {dir} once this run has finished: {list} will be removed then (a run that fails leaves them){checkpoint}"
        );
    }
}

/// Runs the rate equations and writes the run directory.
pub fn run(args: RunArgs) -> Result<(), StudyError> {
    let (options, extras) = args.common.with_config(args.options.options()?)?;
    let problem = OdeProblem::resolve(&options)?;
    smolsed_study::engines::check_startable(&problem)?;
    let (out, force) = args.common.out(&extras);
    let early: Vec<String> = problem
        .setup
        .warnings()
        .into_iter()
        .chain(problem.accuracy_warnings())
        .collect();
    early.iter().for_each(|w| warn(w));
    check_out_dir(out.as_deref(), force)?;
    warn_force(out.as_deref(), force, false);
    let bar = spinner();
    let mut throttle = Throttle::new(Instant::now());
    let data = smolsed_study::run_ode(&problem, command_line(), |t, s| {
        if throttle.due(Instant::now()) {
            bar.set_message(format!("t = {t:.4}  s = {s:.4e}"));
            bar.tick();
        }
    });
    bar.finish_and_clear();
    // the directory is made only now, so a failed run leaves nothing behind
    let data = data?;
    if let EngineMeta::Ode(meta) = &data.meta.engine {
        // what the run found (mass lost past a capped grid) after what was
        // known before it started
        meta.warnings
            .iter()
            .filter(|w| !early.contains(w))
            .for_each(|w| warn(w));
    }
    let dir = data.save(out.as_deref(), force)?;
    print_ode(&dir, &problem, &data);
    Ok(())
}

/// The start in a few words: its name, or the number of point masses and
/// their mean mass (a named spectrum or a start from a file, whose points
/// run.json lists).
fn init_words(init: &smolsed_study::problem::Init) -> String {
    use smolsed_study::problem::Init;
    match init {
        Init::Rods => "rods".into(),
        Init::Monodisperse => "monodisperse".into(),
        Init::Points(p) => {
            let mean: f64 = p.iter().map(|&(m, f)| m * f).sum();
            format!("{}-mass (mean mass {mean:.4})", p.len())
        }
    }
}

/// A physical run's units on one line (run.json's `units`), nothing for a
/// dimensionless run.
fn print_units(units: Option<&smolsed_cloud::Units>) {
    if let Some(u) = units {
        println!(
            "physical units: time {:.4e} s, mass {:.4e} kg, length {:.4e} m, number {:.4e} m^-3, speed {:.4e} m/s; monomer Best number X1 = {:.4e}",
            u.time_s, u.mass_kg, u.length_m, u.number_per_m3, u.speed_m_per_s, u.best_number
        );
    }
}

/// `x` with `digits` decimals, or in scientific notation where the fixed
/// form would show no digit or too many (|x| below 10⁻³ or from 10⁷ on,
/// as at n0 = 10¹⁰ or 10⁻³⁰⁰).
fn readable(x: f64, digits: usize) -> String {
    if x != 0.0 && !(1e-3..1e7).contains(&x.abs()) {
        format!("{x:.digits$e}")
    } else {
        format!("{x:.digits$}")
    }
}

/// The heading of the time-in-seconds column of a physical run.
fn seconds_head(m: &smolsed_study::run_dir::Moments) -> String {
    m.t_s
        .as_ref()
        .map_or(String::new(), |_| format!("{:>12} ", "t [s]"))
}

/// Output `k`'s time in seconds, for a physical run.
fn seconds_cell(m: &smolsed_study::run_dir::Moments, k: usize) -> String {
    m.t_s
        .as_ref()
        .map_or(String::new(), |t| format!("{:>12.2} ", t[k]))
}

fn print_ode(dir: &Path, p: &OdeProblem, data: &RunData) {
    let EngineMeta::Ode(meta) = &data.meta.engine else {
        return;
    };
    let kernel = match p.setup.kernel.builtin() {
        Some(smolsed_kernel::BuiltinKernel::Diffsed { alpha, df }) => {
            format!("diffsed (alpha = {alpha}, d_f = {df:.4})")
        }
        _ => p.setup.kernel.name().to_string(),
    };
    println!(
        "smolsed run: {kernel}, {} start, n0 = {}",
        init_words(&p.setup.init),
        p.setup.n0
    );
    print_units(meta.units.as_ref());
    println!(
        "grid: {} exact bins + {} per decade, {} bins at the end (top {:.3e})",
        p.setup.grid.exact_below, p.setup.grid.bins_per_decade, meta.grid.final_bins, meta.grid.top
    );
    let m = &data.moments;
    println!(
        "{}{:>14} {:>14} {:>14} {:>14}",
        seconds_head(m),
        "t",
        "s",
        "M0",
        "M2"
    );
    for k in 0..m.len() {
        println!(
            "{}{:>14} {:>14.6} {:>14.6e} {:>14.6e}",
            seconds_cell(m, k),
            readable(m.t[k], 6),
            m.m2[k] / m.m1[k],
            m.m0[k],
            m.m2[k]
        );
    }
    let st = &meta.solver.stats;
    println!(
        "{}: {} steps ({} rejected), {} RHS, {} Jacobians, {} LU; {:.3} s ({:.3} s tables); mass drift {:.1e}",
        meta.solver.method,
        st.steps,
        st.rejected_steps,
        st.rhs_evals,
        st.jacobian_evals,
        st.lu_factorisations,
        st.wall_seconds,
        st.table_seconds,
        meta.conservation.max_relative_mass_drift
    );
    println!("files written to {}", dir.display());
}

/// Runs the Monte Carlo and writes the run directory.
pub fn mc(args: McArgs) -> Result<(), StudyError> {
    let (options, extras) = args.common.with_config(args.options.options()?)?;
    let problem = McProblem::resolve(&options)?;
    let (out, force) = args.common.out(&extras);
    problem.warnings().iter().for_each(|w| warn(w));
    check_out_dir(out.as_deref(), force)?;
    warn_force(out.as_deref(), force, false);
    let bar = spinner();
    let started = Instant::now();
    let progress = |r: usize, p: &smolsed_mc::Process| {
        if started.elapsed().as_secs_f64() > 1.0 {
            bar.set_message(format!(
                "run {r}: t = {:.4}  s = {:.4e}  clusters = {}",
                p.t(),
                p.s(),
                p.clusters()
            ));
            bar.tick();
        }
    };
    let data = smolsed_study::run_mc(&problem, command_line(), &progress);
    bar.finish_and_clear();
    let data = data?;
    let EngineMeta::Mc(meta) = &data.meta.engine else {
        unreachable!("the Monte Carlo writes an MC run.json")
    };
    if let (Some(m), true) = (&meta.message, args.allow_partial) {
        eprintln!("warning: {m}");
    }
    let dir = data.save(out.as_deref(), force)?;
    println!(
        "smolsed mc: {}, {} start, {} particles × {} runs, seed {}",
        meta.kernel.name,
        init_words(&problem.setup.init),
        problem.particles,
        problem.runs,
        problem.seed
    );
    print_units(meta.units.as_ref());
    let m = &data.moments;
    println!("{}{:>14} {:>22} {:>22}", seconds_head(m), "t", "s", "M0");
    let se = m.se.as_ref().expect("an ensemble has standard errors");
    for k in 0..m.len() {
        println!(
            "{}{:>14} {:>14.6} ± {:<7.1e} {:>12.6e} ± {:<7.1e}",
            seconds_cell(m, k),
            readable(m.t[k], 6),
            m.s[k],
            se.s[k],
            m.m0[k],
            se.m0[k]
        );
    }
    let c = &meta.counters;
    println!(
        "{} events, {} proposals ({:.1}% accepted), {:.2} s, {:.3e} events/s",
        c.events,
        c.proposals,
        100.0 * c.acceptance_ratio,
        c.wall_seconds,
        c.events_per_second
    );
    println!("files written to {}", dir.display());
    match &meta.message {
        Some(m) if !args.allow_partial => Err(StudyError::Incomplete(format!(
            "{m}; the outputs reached are in {} (--allow-partial accepts them with exit 0)",
            dir.display()
        ))),
        _ => Ok(()),
    }
}

fn seconds(value: Option<f64>, param: &'static str) -> Result<Option<Duration>, StudyError> {
    match value {
        None => Ok(None),
        Some(v) if v.is_finite() && v > 0.0 && v < 1e9 => Ok(Some(Duration::from_secs_f64(v))),
        Some(v) => Err(smolsed_study::invalid(
            param,
            format!("must be a positive number of seconds, got {v}"),
        )),
    }
}

/// Set by SIGINT or SIGTERM: every run checkpoints at its next look.
static STOP: AtomicBool = AtomicBool::new(false);

/// Installs the SIGINT/SIGTERM handler that asks running particle
/// ensembles to checkpoint and stop (once per process; a failure to install
/// it, in tests, is not fatal).
pub fn install_stop_handler() -> &'static AtomicBool {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed));
    });
    &STOP
}

/// Makes the threads of every parallel part of this process `threads`
/// (rayon's global pool; the default is every core, or RAYON_NUM_THREADS).
fn set_threads(threads: Option<usize>) -> Result<(), StudyError> {
    let Some(n) = threads else {
        return Ok(());
    };
    if n == 0 || n > 4096 {
        return Err(smolsed_study::invalid(
            "threads",
            format!("must be a whole number from 1 to 4096, got {n}"),
        ));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| StudyError::Numerical(format!("cannot start {n} threads: {e}")))
}

/// Runs the particle simulation (or resumes it) and writes the run directory.
pub fn particles(args: ParticlesArgs) -> Result<(), StudyError> {
    set_threads(args.threads)?;
    let (options, extras) = args.common.with_config(args.options.options()?)?;
    let every = seconds(
        args.checkpoint_every.or(extras.checkpoint_every),
        "checkpoint_every",
    )?;
    let time_limit = seconds(args.time_limit.or(extras.time_limit), "time_limit")?;
    let (out, force) = args.common.out(&extras);
    let start = match &args.resume {
        Some(dir) => {
            let typed = options
                .given()
                .first()
                .map(|name| crate::flag(name))
                .or_else(|| out.is_some().then(|| "--out".to_string()))
                .or_else(|| force.then(|| "--force".to_string()));
            if let Some(flag) = typed {
                return Err(usage(format!(
                    "--resume continues the run as it was started: {flag} cannot be given with it"
                )));
            }
            Start::Resume(dir.clone())
        }
        None => {
            let plan = ParticleProblem::resolve(&options)?;
            check_out_dir(out.as_deref(), force)?;
            print_memory(&plan)?;
            warn_force(out.as_deref(), force, true);
            Start::Fresh { plan, out, force }
        }
    };
    let stop = install_stop_handler();
    let bar = spinner();
    let started = Instant::now();
    let progress = |p: Progress| {
        bar.set_message(format!(
            "run {}: s = {:.1} of {}  clusters = {}  collisions/s = {:.0}",
            p.run, p.s, p.s_end, p.clusters, p.collisions_per_second
        ));
        bar.tick();
    };
    let ctl = Control {
        checkpoints: None,
        every,
        deadline: time_limit.map(|d| started + d),
        stop,
        progress: &progress,
        images: Some(&smolsed_report::images::cluster_image),
    };
    let result = particles_into_dir(start, ctl, command_line());
    bar.finish_and_clear();
    let (dir, data) = match result {
        Ok(r) => r,
        Err(StudyError::Interrupted(m)) => {
            let dir = args.resume.clone().or_else(|| {
                m.rsplit_once(" with a checkpoint in ")
                    .and_then(|(_, d)| Path::new(d).parent().map(Path::to_path_buf))
            });
            return Err(StudyError::Interrupted(match dir {
                Some(d) => format!(
                    "{m}; continue with: smolsed particles --resume {}",
                    d.display()
                ),
                None => m,
            }));
        }
        Err(e) => return Err(e),
    };
    print_particles(&dir, &data);
    Ok(())
}

/// The memory estimate of a particle ensemble, on stderr before it starts
/// (refused here, as the run would be, when one run at a time does not fit).
fn print_memory(plan: &ParticleProblem) -> Result<(), StudyError> {
    use smolsed_study::engines::particle_memory::gib;
    let e = smolsed_study::engines::particles::ensemble_memory(plan, rayon::current_num_threads())?;
    eprintln!(
        "memory estimate: {} resident at the peak ({} a run's system, {} run(s) at a time), {} of address space",
        gib(e.peak),
        gib(e.run.peak),
        e.at_once,
        gib(e.address_space)
    );
    Ok(())
}

fn print_particles(dir: &Path, data: &RunData) {
    let EngineMeta::Particles(meta) = &data.meta.engine else {
        return;
    };
    let p = &meta.parameters;
    let law = match &p.crossover {
        Some(smolsed_kernel::FallSpeed::Crossover { best_number, drag }) => format!(
            "crossover fall speed (X1 = {best_number:.4e}, drag {})",
            drag.name()
        ),
        _ => format!("alpha = {}", p.alpha),
    };
    println!(
        "smolsed particles: {law}, {} {:?} × {} runs, seed {}",
        p.monomers, p.monomer, p.runs, p.seed
    );
    print_units(meta.units.as_ref());
    let m = &data.moments;
    println!(
        "{}{:>12} {:>12} {:>14}",
        seconds_head(m),
        "t",
        "s",
        "clusters/V"
    );
    for k in 0..m.len() {
        println!(
            "{}{:>12} {:>12.3} {:>14.6e}",
            seconds_cell(m, k),
            readable(m.t[k], 5),
            m.s[k],
            m.m0[k]
        );
    }
    let c = &meta.counters;
    println!(
        "{} collisions from {} close approaches ({:.1}% hits), {:.1} s",
        c.collisions,
        c.close_approaches,
        100.0 * c.hit_fraction,
        c.wall_seconds_this_session,
    );
    println!("files written to {}", dir.display());
}
