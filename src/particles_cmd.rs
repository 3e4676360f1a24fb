//! `smolsed particles`: the paper's 3-D rod-cluster simulation (§III).
//!
//! Each run of the ensemble is a [`RunState`]: the whole simulation plus what
//! it has recorded at the s-values passed. A run directory holds
//! `checkpoint/` (the plan and one state per run) while the ensemble is
//! running; a checkpoint is written every `--checkpoint-every` seconds, on
//! SIGINT or SIGTERM, and at `--time-limit`, and `--resume DIR` continues
//! from it. Because a state carries the random stream and every rounding
//! of the event trees, a resumed ensemble writes the same bytes as one that
//! was never stopped.

use crate::output::{check_out_dir, prepare_run_dir, write_atomic, write_ensemble_tables};
use crate::{Interrupted, usage};
use anyhow::Context;
use clap::Args;
use indicatif::ProgressBar;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;
use smolsed_kernel::{GridSpec, MassGrid};
use smolsed_mc::{RunOutput, summarise};
use smolsed_particles::{
    ClusterRecord, Counters, Monomer, ParticleError, Rod, Simulation, Vec3, projected_dimensions,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Flags of `smolsed particles` (a TOML `--config` takes the same keys).
#[derive(Debug, Clone, Default, Args, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct ParticlesArgs {
    /// Fall-speed exponent α in (0, 1] [default: 0.55].
    #[arg(long, allow_negative_numbers = true)]
    pub alpha: Option<f64>,
    /// Primary particles per run [default: 250000].
    #[arg(long, allow_negative_numbers = true)]
    pub monomers: Option<i64>,
    /// rods or rosettes [default: rods].
    #[arg(long)]
    pub monomer: Option<String>,
    /// Output when s = M2/M1 reaches s1,s2,… [default: 20,50,150,400].
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub s_values: Option<Vec<f64>>,
    /// Independent runs, in parallel [default: 1].
    #[arg(long, allow_negative_numbers = true)]
    pub runs: Option<i64>,
    /// Seed; run r uses the seed's xoshiro stream advanced by r jumps [default: 20040821].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output directory [default: a new runs/run-NNNN].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into a non-empty output directory.
    #[arg(long)]
    #[serde(default)]
    pub force: bool,
    /// Write a checkpoint into DIR/checkpoint every this many seconds.
    #[arg(long, allow_negative_numbers = true)]
    pub checkpoint_every: Option<f64>,
    /// Checkpoint and stop after this many seconds (for batch-queue limits); resume later.
    #[arg(long, allow_negative_numbers = true)]
    pub time_limit: Option<f64>,
    /// Continue the interrupted run in DIR from its checkpoint.
    #[arg(long)]
    #[serde(skip)]
    pub resume: Option<PathBuf>,
    /// TOML file with any of these keys.
    #[arg(long)]
    #[serde(skip)]
    pub config: Option<PathBuf>,
}

/// What an ensemble computes: everything that determines its results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    version: String,
    alpha: f64,
    monomers: usize,
    monomer: Monomer,
    s_values: Vec<f64>,
    runs: usize,
    seed: u64,
}

/// One random projection of a cluster present at an output.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Projection {
    t: f64,
    cluster: usize,
    mass: f64,
    d_max: f64,
    d_width: f64,
}

/// The rods of one of the largest clusters at an output, in the frame of its
/// projection in `projections.csv` (projection plane xy, depth z).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Sample {
    output: usize,
    t: f64,
    cluster: usize,
    mass: f64,
    rods: Vec<Rod>,
}

/// One run of the ensemble, complete enough to continue bit for bit.
#[derive(Serialize, Deserialize)]
struct RunState {
    sim: Simulation,
    outputs: Vec<RunOutput>,
    projections: Vec<Projection>,
    samples: Vec<Sample>,
    next: usize,
}

/// Clusters per run and output kept as geometry in `samples.csv`.
const SAMPLES_PER_OUTPUT: usize = 3;
/// Side of the sample images, in pixels.
const IMAGE_SIZE: u32 = 400;
/// Events between looks at the clock, the stop flag and the progress bar.
const CHECK_EVERY: u64 = 1 << 14;

/// Set by SIGINT or SIGTERM: every run checkpoints at its next look.
static STOP: AtomicBool = AtomicBool::new(false);

/// When runs look at the clock and where they write their checkpoints.
struct Control {
    checkpoints: PathBuf,
    every: Option<Duration>,
    deadline: Option<Instant>,
    started: Instant,
    bar: ProgressBar,
}

impl Plan {
    /// The mass of the monomers' mass unit, in rod length: 1 for rods, 3 for
    /// rosettes (three arms of length L make a rosette of mass L). Moments,
    /// distributions and s-values count mass in this unit, so that rods and
    /// rosettes start from the same 1:2 mixture, s0 = 5/3, and rosette
    /// masses fill the integer bins instead of every third one.
    fn mass_unit(&self) -> f64 {
        if self.monomer == Monomer::Rosettes {
            3.0
        } else {
            1.0
        }
    }

    /// Total mass in monomer units: half the monomers of mass 1, half of 2.
    fn total_mass(&self) -> f64 {
        1.5 * self.monomers as f64
    }

    /// s = M2/M1 of a simulation, in monomer units.
    fn s(&self, sim: &Simulation) -> f64 {
        sim.s() / self.mass_unit()
    }
}

impl RunState {
    fn new(plan: &Plan, r: usize) -> Result<Self, ParticleError> {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(plan.seed);
        for _ in 0..r {
            rng.jump();
        }
        let sim = Simulation::new(plan.monomer, plan.monomers, plan.alpha, 1.0, rng);
        sim.check_motion()?;
        Ok(RunState {
            sim,
            outputs: Vec::new(),
            projections: Vec::new(),
            samples: Vec::new(),
            next: 0,
        })
    }

    fn finished(&self, plan: &Plan) -> bool {
        self.next >= plan.s_values.len()
    }

    /// Records the distribution, one random projection of every cluster
    /// (paper §V) and the geometry of the largest clusters.
    fn record(&mut self, plan: &Plan, grid: &MassGrid) {
        // the rotations first: they draw from the run's stream
        let rotations: Vec<_> = (0..self.sim.clusters())
            .map(|_| self.sim.random_rotation())
            .collect();
        let sim = &self.sim;
        let live: Vec<_> = sim.live().collect();
        let v = sim.volume();
        let mut counts = vec![0.0; grid.len()];
        for c in &live {
            grid.deposit(c.mass / plan.mass_unit(), 1.0, &mut counts);
        }
        counts.iter_mut().for_each(|c| *c /= v);
        let mut largest: Vec<(f64, usize)> = Vec::new();
        for (k, (c, rot)) in live.iter().zip(&rotations).enumerate() {
            let (d_max, d_width) = projected_dimensions(c, rot);
            self.projections.push(Projection {
                t: sim.t(),
                cluster: k,
                mass: c.mass,
                d_max,
                d_width,
            });
            largest.push((c.mass, k));
        }
        largest.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        largest.truncate(SAMPLES_PER_OUTPUT);
        for &(mass, k) in &largest {
            self.samples.push(Sample {
                output: self.next,
                t: sim.t(),
                cluster: k,
                mass,
                rods: live[k].placed(&rotations[k], Vec3::default()),
            });
        }
        let total = plan.total_mass();
        self.outputs.push(RunOutput {
            t: sim.t(),
            clusters: sim.clusters(),
            moments: [
                sim.clusters() as f64 / v,
                total / v,
                plan.s(sim) * total / v,
            ],
            counts,
        });
        self.next += 1;
    }

    /// Runs to the last s-value, or until a stop is asked for. Returns
    /// whether it finished.
    fn advance(
        &mut self,
        r: usize,
        plan: &Plan,
        grid: &MassGrid,
        ctl: &Control,
    ) -> anyhow::Result<bool> {
        let mut steps = 0u64;
        let mut last_save = Instant::now();
        while !self.finished(plan) {
            if self.sim.step() {
                while !self.finished(plan) && plan.s(&self.sim) >= plan.s_values[self.next] {
                    self.record(plan, grid);
                }
            }
            steps += 1;
            if !steps.is_multiple_of(CHECK_EVERY) {
                continue;
            }
            if STOP.load(Ordering::Relaxed) || ctl.deadline.is_some_and(|d| Instant::now() >= d) {
                self.save(r, &ctl.checkpoints)?;
                return Ok(false);
            }
            if ctl.every.is_some_and(|e| last_save.elapsed() >= e) {
                self.save(r, &ctl.checkpoints)?;
                last_save = Instant::now();
            }
            let elapsed = ctl.started.elapsed().as_secs_f64();
            if elapsed > 1.0 && steps.is_multiple_of(CHECK_EVERY * 4) {
                ctl.bar.set_message(format!(
                    "run {r}: s = {:.1} of {}  clusters = {}  collisions/s = {:.0}",
                    plan.s(&self.sim),
                    plan.s_values.last().unwrap(),
                    self.sim.clusters(),
                    self.sim.counters().collisions as f64 / elapsed
                ));
                ctl.bar.tick();
            }
        }
        Ok(true)
    }

    fn save(&self, r: usize, dir: &Path) -> anyhow::Result<()> {
        let bytes = postcard::to_allocvec(self).context("cannot encode a checkpoint")?;
        write_atomic(dir, &format!("run-{r}.bin"), |w| Ok(w.write_all(&bytes)?))
    }

    fn load(r: usize, dir: &Path) -> anyhow::Result<Self> {
        let path = dir.join(format!("run-{r}.bin"));
        let bytes = std::fs::read(&path)
            .map_err(|e| usage(format!("cannot read checkpoint {}: {e}", path.display())))?;
        postcard::from_bytes(&bytes)
            .map_err(|e| usage(format!("checkpoint {} is damaged: {e}", path.display())))
    }
}

/// Validates the flags into a plan.
pub fn plan_from(args: &ParticlesArgs) -> anyhow::Result<Plan> {
    let alpha = args.alpha.unwrap_or(0.55);
    if !(alpha.is_finite() && alpha > 0.0 && alpha <= 1.0) {
        return Err(usage(format!(
            "alpha must be a finite number in (0, 1], got {alpha}"
        )));
    }
    let monomers = args.monomers.unwrap_or(250_000);
    if !(2..=crate::mc_cmd::MAX_PARTICLES as i64).contains(&monomers) {
        return Err(usage(format!(
            "--monomers must be between 2 and {}, got {monomers}",
            crate::mc_cmd::MAX_PARTICLES
        )));
    }
    let runs = args.runs.unwrap_or(1);
    if !(1..=crate::mc_cmd::MAX_RUNS as i64).contains(&runs) {
        return Err(usage(format!(
            "--runs must be between 1 and {}, got {runs}",
            crate::mc_cmd::MAX_RUNS
        )));
    }
    let monomer = match args.monomer.as_deref().unwrap_or("rods") {
        "rods" => Monomer::Rods,
        "rosettes" => Monomer::Rosettes,
        other => {
            return Err(usage(format!(
                "unknown monomer '{other}' (expected rods or rosettes)"
            )));
        }
    };
    let s_values = args
        .s_values
        .clone()
        .unwrap_or_else(|| vec![20.0, 50.0, 150.0, 400.0]);
    if s_values.is_empty() || s_values.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(usage("s-values must be finite positive numbers"));
    }
    if let Some(w) = s_values.windows(2).find(|w| w[1] <= w[0]) {
        return Err(usage(format!(
            "s-values must be strictly increasing ({} is followed by {})",
            w[0], w[1]
        )));
    }
    let plan = Plan {
        version: env!("CARGO_PKG_VERSION").to_string(),
        alpha,
        monomers: monomers as usize,
        monomer,
        s_values,
        runs: runs as usize,
        seed: args.seed.unwrap_or(crate::mc_cmd::DEFAULT_SEED),
    };
    let total_mass = plan.total_mass();
    // s of the 1:2 mix: (1·1 + 1·4)/(1 + 2) = 5/3 per unit rod length
    let s0 = 5.0 / 3.0;
    if plan.s_values[0] < s0 {
        return Err(usage(format!(
            "s-value {} is below the initial s = {s0:.4}",
            plan.s_values[0]
        )));
    }
    let last = *plan.s_values.last().unwrap();
    // a run needs clusters left to average over: at least ~30 at the last s
    if last * 30.0 > total_mass {
        return Err(usage(format!(
            "{monomers} monomers are too few to reach s = {last}: the total mass {total_mass} would leave fewer than 30 clusters"
        )));
    }
    Ok(plan)
}

fn seconds(value: Option<f64>, flag: &str) -> anyhow::Result<Option<Duration>> {
    match value {
        None => Ok(None),
        Some(v) if v.is_finite() && v > 0.0 && v < 1e9 => Ok(Some(Duration::from_secs_f64(v))),
        Some(v) => Err(usage(format!(
            "{flag} must be a positive number of seconds, got {v}"
        ))),
    }
}

/// Runs the particle simulation and writes the run directory.
pub fn particles(mut args: ParticlesArgs) -> anyhow::Result<()> {
    let command_line: Vec<String> = std::env::args().collect();
    if let Some(path) = args.config.clone() {
        let file: ParticlesArgs = crate::config::read_config(&path)?;
        macro_rules! fill {
            ($($f:ident),*) => { $( if args.$f.is_none() { args.$f = file.$f; } )* };
        }
        fill!(
            alpha,
            monomers,
            monomer,
            s_values,
            runs,
            seed,
            out,
            checkpoint_every,
            time_limit
        );
        args.force |= file.force;
    }
    let every = seconds(args.checkpoint_every, "--checkpoint-every")?;
    let time_limit = seconds(args.time_limit, "--time-limit")?;
    let (plan, dir, states) = match &args.resume {
        Some(dir) => {
            let fixed = [
                ("--alpha", args.alpha.is_some()),
                ("--monomers", args.monomers.is_some()),
                ("--monomer", args.monomer.is_some()),
                ("--s-values", args.s_values.is_some()),
                ("--runs", args.runs.is_some()),
                ("--seed", args.seed.is_some()),
                ("--out", args.out.is_some()),
                ("--force", args.force),
            ];
            if let Some((flag, _)) = fixed.iter().find(|f| f.1) {
                return Err(usage(format!(
                    "--resume continues the run as it was started: {flag} cannot be given with it"
                )));
            }
            let plan = read_plan(dir)?;
            let states = (0..plan.runs)
                .map(|r| RunState::load(r, &dir.join("checkpoint")))
                .collect::<anyhow::Result<Vec<_>>>()?;
            (plan, dir.clone(), Some(states))
        }
        None => {
            let plan = plan_from(&args)?;
            check_out_dir(args.out.as_deref(), args.force)?;
            // nothing can fail on input from here on, so the directory is made
            // now to hold the checkpoints
            let dir = prepare_run_dir(args.out.as_deref(), args.force)?;
            let checkpoints = dir.join("checkpoint");
            std::fs::create_dir_all(&checkpoints)
                .with_context(|| format!("cannot create {}", checkpoints.display()))?;
            write_atomic(&checkpoints, "plan.json", |w| {
                serde_json::to_writer_pretty(&mut *w, &plan)?;
                Ok(())
            })?;
            (plan, dir, None)
        }
    };
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: 20,
        max_mass: None,
    };
    let grid = MassGrid::new(spec, plan.total_mass()).map_err(|e| usage(e.to_string()))?;
    // a second signal while checkpointing is ignored; the handler exists once
    // per process, so a failure to install it (in tests) is not fatal
    let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed));

    let bar = crate::output::spinner();
    let started = Instant::now();
    let ctl = Control {
        checkpoints: dir.join("checkpoint"),
        every,
        deadline: time_limit.map(|d| started + d),
        started,
        bar,
    };
    let mut states: Vec<Option<RunState>> = match states {
        Some(s) => s.into_iter().map(Some).collect(),
        None => (0..plan.runs).map(|_| None).collect(),
    };
    let advanced: Vec<anyhow::Result<(RunState, bool)>> = states
        .par_iter_mut()
        .enumerate()
        .map(|(r, slot)| {
            let mut state = match slot.take() {
                Some(s) => s,
                None => RunState::new(&plan, r).map_err(|e| usage(e.to_string()))?,
            };
            let done = state.advance(r, &plan, &grid, &ctl)?;
            Ok((state, done))
        })
        .collect();
    ctl.bar.finish_and_clear();
    let mut done = Vec::with_capacity(plan.runs);
    for a in advanced {
        match a {
            Ok(d) => done.push(d),
            Err(e) => {
                // a failed fresh run leaves nothing behind: its checkpoint,
                // and the directory if the run made it and it is now empty
                if args.resume.is_none() {
                    let _ = std::fs::remove_dir_all(&ctl.checkpoints);
                    let _ = std::fs::remove_dir(&dir);
                }
                return Err(e);
            }
        }
    }
    if done.iter().any(|(_, finished)| !finished) {
        for (r, (state, finished)) in done.iter().enumerate() {
            if *finished {
                state.save(r, &ctl.checkpoints)?;
            }
        }
        return Err(anyhow::Error::new(Interrupted(format!(
            "stopped at s = {:.1} with a checkpoint in {}; continue with: smolsed particles --resume {}",
            done.iter()
                .map(|(s, _)| plan.s(&s.sim))
                .fold(f64::INFINITY, f64::min),
            ctl.checkpoints.display(),
            dir.display()
        ))));
    }
    let runs: Vec<RunState> = done.into_iter().map(|(s, _)| s).collect();
    write_results(
        &dir,
        &plan,
        &grid,
        spec,
        &runs,
        &command_line,
        &args,
        started,
    )?;
    std::fs::remove_dir_all(&ctl.checkpoints)
        .with_context(|| format!("cannot remove {}", ctl.checkpoints.display()))?;
    Ok(())
}

fn read_plan(dir: &Path) -> anyhow::Result<Plan> {
    let path = dir.join("checkpoint").join("plan.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        usage(format!(
            "{} holds no checkpoint to resume ({}: {e})",
            dir.display(),
            path.display()
        ))
    })?;
    let plan: Plan = serde_json::from_str(&text).map_err(|e| {
        usage(format!(
            "checkpoint plan {} is damaged: {e}",
            path.display()
        ))
    })?;
    if plan.version != env!("CARGO_PKG_VERSION") {
        return Err(usage(format!(
            "the checkpoint in {} was written by smolsed {}, this is {}",
            dir.display(),
            plan.version,
            env!("CARGO_PKG_VERSION")
        )));
    }
    Ok(plan)
}

/// Writes the tables, the samples and their images, and `run.json`.
fn write_results(
    dir: &Path,
    plan: &Plan,
    grid: &MassGrid,
    spec: GridSpec,
    runs: &[RunState],
    command_line: &[String],
    args: &ParticlesArgs,
    started: Instant,
) -> anyhow::Result<()> {
    let wall = started.elapsed().as_secs_f64();
    let stats = summarise(&runs.iter().map(|r| r.outputs.clone()).collect::<Vec<_>>());
    write_ensemble_tables(dir, grid, &stats)?;
    write_atomic(dir, "clusters.csv", |w| {
        writeln!(w, "run,t,mass,rods,rg,r_enc,parent_a,parent_b")?;
        for (r, run) in runs.iter().enumerate() {
            for c in run.sim.records() {
                write_record(w, r, c)?;
            }
        }
        Ok(())
    })?;
    write_atomic(dir, "projections.csv", |w| {
        writeln!(w, "run,t,cluster,mass,d_max,d_width,aspect")?;
        for (r, run) in runs.iter().enumerate() {
            for p in &run.projections {
                let aspect = if p.d_max > 0.0 {
                    p.d_width / p.d_max
                } else {
                    0.0
                };
                writeln!(
                    w,
                    "{r},{:.9e},{},{},{:.9e},{:.9e},{:.9e}",
                    p.t, p.cluster, p.mass, p.d_max, p.d_width, aspect
                )?;
            }
        }
        Ok(())
    })?;
    write_atomic(dir, "samples.csv", |w| {
        writeln!(w, "run,t,cluster,mass,rod,x1,y1,z1,x2,y2,z2")?;
        for (r, run) in runs.iter().enumerate() {
            for s in &run.samples {
                for (k, rod) in s.rods.iter().enumerate() {
                    let [x1, y1, z1] = rod.a.0;
                    let [x2, y2, z2] = rod.b.0;
                    writeln!(
                        w,
                        "{r},{:.9e},{},{},{k},{x1:.9e},{y1:.9e},{z1:.9e},{x2:.9e},{y2:.9e},{z2:.9e}",
                        s.t, s.cluster, s.mass
                    )?;
                }
            }
        }
        Ok(())
    })?;
    let images = dir.join("images");
    std::fs::create_dir_all(&images)
        .with_context(|| format!("cannot create {}", images.display()))?;
    for (k, s) in runs[0].samples.iter().enumerate() {
        let rank = runs[0].samples[..k]
            .iter()
            .filter(|o| o.output == s.output)
            .count();
        let name = format!("s{}-rank{rank}-mass{}.png", s.output, s.mass);
        write_atomic(&images, &name, |w| {
            crate::images::cluster_png(&s.rods, IMAGE_SIZE, w)
        })?;
    }
    let mut total = Counters::default();
    for r in runs {
        let c = r.sim.counters();
        total.proposals += c.proposals;
        total.approaches += c.approaches;
        total.collisions += c.collisions;
        total.segment_tests += c.segment_tests;
    }
    let meta = crate::output::run_metadata(
        "particles",
        command_line,
        json!({
            "parameters": {
                "alpha": plan.alpha,
                "monomers": plan.monomers,
                "monomer": plan.monomer,
                "s_values": plan.s_values,
                "runs": plan.runs,
                "seed": plan.seed,
                "n0": 1.0,
                "volume": plan.monomers as f64,
                "grid": spec,
                "kernel": { "name": "particles", "alpha": plan.alpha },
                "mass_unit": plan.mass_unit(),
                "mass_unit_is": "the rod length per monomer mass unit: moments.csv, distribution.csv and the s-values count mass in monomer units (a rosette of arm length L has mass L), clusters.csv, projections.csv and samples.csv in rod length",
            },
            "resumed": args.resume.is_some(),
            "counters": {
                "proposals": total.proposals,
                "close_approaches": total.approaches,
                "collisions": total.collisions,
                "hit_fraction": total.collisions as f64 / total.approaches.max(1) as f64,
                "segment_tests": total.segment_tests,
                "wall_seconds_this_session": wall,
            },
            "outputs": stats.len(),
            "samples": "samples.csv: the 3 largest clusters of each run at each output, in the frame of their projection in projections.csv; images/: those of run 0 seen along -z",
        }),
    );
    write_atomic(dir, "run.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &meta)?;
        writeln!(w)?;
        Ok(())
    })?;
    println!(
        "smolsed particles: alpha = {}, {} {:?} × {} runs, seed {}",
        plan.alpha, plan.monomers, plan.monomer, plan.runs, plan.seed
    );
    println!("{:>12} {:>12} {:>14}", "t", "s", "clusters/V");
    for o in &stats {
        println!("{:>12.5} {:>12.3} {:>14.6e}", o.t.0, o.s.0, o.moments[0].0);
    }
    println!(
        "{} collisions from {} close approaches ({:.1}% hits), {:.1} s",
        total.collisions,
        total.approaches,
        100.0 * total.collisions as f64 / total.approaches.max(1) as f64,
        wall,
    );
    println!("files written to {}", dir.display());
    Ok(())
}

fn write_record(w: &mut dyn std::io::Write, r: usize, c: &ClusterRecord) -> anyhow::Result<()> {
    writeln!(
        w,
        "{r},{:.9e},{},{},{:.9e},{:.9e},{},{}",
        c.t, c.mass, c.rods, c.rg, c.r_enc, c.parents.0, c.parents.1
    )?;
    Ok(())
}
