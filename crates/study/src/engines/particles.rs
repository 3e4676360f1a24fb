//! The paper's rod-cluster simulation (§III) as an ensemble of runs, with
//! checkpoints.
//!
//! Each run of the ensemble is a [`RunState`]: the whole simulation plus
//! what it has recorded at the s-values passed; a finished run keeps only
//! its records and what it recorded. A checkpoint directory holds
//! `plan.json` (the [`ParticleProblem`]) and one state per run that has
//! saved one; because a state carries the random streams and every rounding
//! of the event trees, a resumed ensemble produces the same bytes as one
//! that was never stopped, and a run without a state starts from its seed.
//! The checkpoint can therefore be resumed whenever its `plan.json` is
//! there, however the process ended (states are written under temporary
//! names and renamed).
//!
//! Before it starts, an ensemble estimates its memory
//! ([`super::particle_memory`]) and runs as many runs at a time as fit (up
//! to the threads of the current rayon pool), or refuses when one does not.

use super::particle_memory::{Available, EnsembleMemory, gib};
use crate::error::{IoContext, Result, StudyError, usage};
use crate::problem::ParticleProblem;
use crate::run_dir::{
    ClusterTable, EngineMeta, ParticleCounters, ParticleMeta, ParticleTables, ProjectionTable,
    RunData, RunMeta, SampleTable, write_atomic,
};
use rand::SeedableRng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use smolsed_kernel::MassGrid;
use smolsed_mc::{RunOutput, summarise};
use smolsed_particles::{
    Config, Counters, Finished, Records, Rod, Simulation, Stop, Vec3, projected_dimensions,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Clusters per run and output kept as geometry in `samples.csv`.
const SAMPLES_PER_OUTPUT: usize = 3;
/// Draws a cluster's rods seen along −z as the bytes of a PNG image: the
/// front end's renderer (the library draws no images itself), or `None`
/// for no `images/`.
pub type ImageRenderer = dyn Fn(&[Rod]) -> std::result::Result<Vec<u8>, String> + Sync;
/// Proposals between looks at the clock, the stop flag and the progress
/// callback (a run looks when its proposal count is a multiple of it).
const CHECK_EVERY: u64 = 1 << 14;

/// One random projection of every cluster alive at an output (cluster k
/// of the output the k-th live one): 24 bytes a cluster.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Projections {
    t: f64,
    mass: Vec<f64>,
    d_max: Vec<f64>,
    d_width: Vec<f64>,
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

/// A run's system while it runs; what it leaves when it is over.
#[derive(Serialize, Deserialize)]
enum Phase {
    Running(Box<Simulation>),
    Finished(Finished),
}

/// One run of the ensemble, complete enough to continue bit for bit.
#[derive(Serialize, Deserialize)]
pub struct RunState {
    phase: Phase,
    outputs: Vec<RunOutput>,
    projections: Vec<Projections>,
    samples: Vec<Sample>,
    next: usize,
}

/// Where a running ensemble stands, for a progress display.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// The run reporting.
    pub run: usize,
    /// Its s = M2/M1 (monomer units).
    pub s: f64,
    /// The last s-value.
    pub s_end: f64,
    /// Clusters left in it.
    pub clusters: usize,
    /// Its collisions per second of wall time so far.
    pub collisions_per_second: f64,
}

/// When the runs look at the clock, where they write checkpoints and what
/// stops them.
pub struct Control<'a> {
    /// The checkpoint directory (`None`: no checkpoints; a stop then loses
    /// the runs).
    pub checkpoints: Option<PathBuf>,
    /// Write a checkpoint this often.
    pub every: Option<Duration>,
    /// Checkpoint and stop at this instant (batch-queue limits).
    pub deadline: Option<Instant>,
    /// Set to stop every run at its next look (a signal, KeyboardInterrupt).
    pub stop: &'a AtomicBool,
    /// Called about every 65 000 events after the first second.
    pub progress: &'a (dyn Fn(Progress) + Sync),
    /// Draws the sample clusters of run 0 into `images/` (`None`: no images).
    pub images: Option<&'a ImageRenderer>,
}

fn s_of(plan: &ParticleProblem, sim: &Simulation) -> f64 {
    sim.s() / plan.mass_unit()
}

impl RunState {
    /// Run `r` of `plan`, before its first event.
    pub fn new(plan: &ParticleProblem, r: usize) -> Result<Self> {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(plan.seed);
        for _ in 0..r {
            rng.jump();
        }
        let sim = match &plan.start {
            None => Simulation::new(&config(plan), rng),
            Some(_) => {
                let lengths: Vec<f64> = plan.initial_masses().iter().map(|&m| m as f64).collect();
                let c = config(plan);
                Simulation::of_lengths(c.monomer, &lengths, c.fall, c.n0, rng)
            }
        };
        sim.check_motion().map_err(|e| usage(e.to_string()))?;
        Ok(RunState {
            phase: Phase::Running(Box::new(sim)),
            outputs: Vec::new(),
            projections: Vec::new(),
            samples: Vec::new(),
            next: 0,
        })
    }

    fn finished(&self, plan: &ParticleProblem) -> bool {
        self.next >= plan.s_values.len()
    }

    /// s of the run (monomer units).
    pub fn s(&self, plan: &ParticleProblem) -> f64 {
        match &self.phase {
            Phase::Running(sim) => s_of(plan, sim),
            Phase::Finished(f) => f.s / plan.mass_unit(),
        }
    }

    /// The work counters.
    pub fn counters(&self) -> Counters {
        match &self.phase {
            Phase::Running(sim) => sim.counters(),
            Phase::Finished(f) => f.counters,
        }
    }

    /// Drops the clusters of a run that has passed its last output,
    /// keeping its records.
    fn finish(&mut self) {
        let placeholder = Phase::Finished(Finished {
            t: 0.0,
            s: 0.0,
            clusters: 0,
            counters: Counters::default(),
            records: Records::default(),
        });
        if let Phase::Running(sim) = std::mem::replace(&mut self.phase, placeholder) {
            self.phase = Phase::Finished(sim.finish());
            super::particle_memory::release_freed();
        } else {
            unreachable!("a run is finished once");
        }
    }

    /// Records the distribution, one random projection of every cluster
    /// (paper §V) and the geometry of the largest clusters.
    fn record(&mut self, plan: &ParticleProblem, grid: &MassGrid) {
        let Phase::Running(sim) = &mut self.phase else {
            unreachable!("only a running system records")
        };
        // the rotations first: they draw from the run's stream
        let rotations: Vec<_> = (0..sim.clusters()).map(|_| sim.random_rotation()).collect();
        let sim = &**sim;
        let live: Vec<_> = sim.live().collect();
        let v = sim.volume();
        let mut counts = vec![0.0; grid.len()];
        for c in &live {
            grid.deposit(c.mass / plan.mass_unit(), 1.0, &mut counts);
        }
        counts.iter_mut().for_each(|c| *c /= v);
        let mut seen = Projections {
            t: sim.t(),
            mass: Vec::with_capacity(live.len()),
            d_max: Vec::with_capacity(live.len()),
            d_width: Vec::with_capacity(live.len()),
        };
        let mut largest: Vec<(f64, usize)> = Vec::new();
        for (k, (c, rot)) in live.iter().zip(&rotations).enumerate() {
            let (d_max, d_width) = projected_dimensions(c, rot);
            seen.mass.push(c.mass);
            seen.d_max.push(d_max);
            seen.d_width.push(d_width);
            largest.push((c.mass, k));
        }
        self.projections.push(seen);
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
                s_of(plan, sim) * total / v,
            ],
            counts,
        });
        self.next += 1;
    }

    /// Runs to the last s-value, or until a stop is asked for. Returns
    /// whether it finished (a stopped run has saved its checkpoint; a
    /// finished one has dropped its clusters and, with checkpoints, saved
    /// what it keeps).
    fn advance(
        &mut self,
        r: usize,
        plan: &ParticleProblem,
        grid: &MassGrid,
        ctl: &Control,
        started: Instant,
    ) -> Result<bool> {
        let mut last_save = Instant::now();
        while !self.finished(plan) {
            let target = plan.s_values[self.next];
            let Phase::Running(sim) = &mut self.phase else {
                unreachable!("a run with outputs to go is running")
            };
            let until = (sim.counters().proposals / CHECK_EVERY + 1) * CHECK_EVERY;
            match sim.run(until, |sim| s_of(plan, sim) >= target) {
                Stop::Condition => {
                    while !self.finished(plan) && self.s(plan) >= plan.s_values[self.next] {
                        self.record(plan, grid);
                    }
                    continue;
                }
                Stop::Exhausted => {
                    return Err(StudyError::Numerical(format!(
                        "run {r}: no pair of clusters can approach any more ({} left) at s = {:.4}, below the s-value {target}",
                        sim.clusters(),
                        s_of(plan, sim)
                    )));
                }
                Stop::Proposals => {}
            }
            let (s, clusters, collisions) =
                (s_of(plan, sim), sim.clusters(), sim.counters().collisions);
            if ctl.stop.load(Ordering::Relaxed) || ctl.deadline.is_some_and(|d| Instant::now() >= d)
            {
                if let Some(dir) = &ctl.checkpoints {
                    self.save(r, dir)?;
                }
                return Ok(false);
            }
            if let (Some(e), Some(dir)) = (ctl.every, &ctl.checkpoints)
                && last_save.elapsed() >= e
            {
                self.save(r, dir)?;
                last_save = Instant::now();
            }
            let elapsed = started.elapsed().as_secs_f64();
            if elapsed > 1.0 && until.is_multiple_of(CHECK_EVERY * 4) {
                (ctl.progress)(Progress {
                    run: r,
                    s,
                    s_end: *plan.s_values.last().unwrap(),
                    clusters,
                    collisions_per_second: collisions as f64 / elapsed,
                });
            }
        }
        if matches!(self.phase, Phase::Running(_)) {
            self.finish();
            if let Some(dir) = &ctl.checkpoints {
                self.save(r, dir)?;
            }
        }
        Ok(true)
    }

    /// Writes `run-{r}.bin` into the checkpoint directory `dir`, encoded as
    /// it is written (no second copy of the state in memory).
    pub fn save(&self, r: usize, dir: &Path) -> Result<()> {
        write_atomic(dir, &format!("run-{r}.bin"), |w| {
            postcard::to_io(self, &mut *w)
                .map(|_| ())
                .map_err(std::io::Error::other)
        })
    }

    /// Reads `run-{r}.bin` from the checkpoint directory `dir`; `None` if
    /// the run has saved no state (it starts from its seed).
    pub fn load(r: usize, dir: &Path) -> Result<Option<Self>> {
        let path = dir.join(format!("run-{r}.bin"));
        let file = match std::fs::File::open(&path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => {
                return Err(usage(format!(
                    "cannot read checkpoint {}: {e}",
                    path.display()
                )));
            }
        };
        let mut scratch = [0u8; 4096];
        let (state, _) = postcard::from_io((std::io::BufReader::new(file), &mut scratch))
            .map_err(|e| usage(format!("checkpoint {} is damaged: {e}", path.display())))?;
        Ok(Some(state))
    }
}

/// The system of a plan's runs.
pub(crate) fn config(plan: &ParticleProblem) -> Config {
    Config {
        monomer: plan.monomer,
        monomers: plan.monomers,
        fall: plan.engine_fall_speed(),
        n0: plan.n0,
    }
}

/// The checkpoint directory of a run directory.
pub fn checkpoint_dir(run_dir: &Path) -> PathBuf {
    run_dir.join("checkpoint")
}

/// A checkpoint's `plan.json`: the problem and the version that wrote it
/// (a checkpoint resumes only on the same version).
#[derive(Serialize, Deserialize)]
struct CheckpointPlan {
    version: String,
    #[serde(flatten)]
    problem: ParticleProblem,
}

/// Creates `DIR/checkpoint/` with the plan, for a fresh ensemble.
pub fn start_checkpoint(run_dir: &Path, plan: &ParticleProblem) -> Result<()> {
    let dir = checkpoint_dir(run_dir);
    std::fs::create_dir_all(&dir).io(|| format!("cannot create {}", dir.display()))?;
    let plan = CheckpointPlan {
        version: crate::VERSION.to_string(),
        problem: plan.clone(),
    };
    write_atomic(&dir, "plan.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &plan)?;
        Ok(())
    })
}

/// Whether `run_dir` holds a checkpoint to resume.
pub fn has_checkpoint(run_dir: &Path) -> bool {
    checkpoint_dir(run_dir).join("plan.json").is_file()
}

/// The plan of the checkpoint in `run_dir`; refuses a missing or damaged
/// one, or one written by another version. The runs' states are read as
/// each run starts ([`RunState::load`]).
pub fn load_checkpoint(run_dir: &Path) -> Result<ParticleProblem> {
    let path = checkpoint_dir(run_dir).join("plan.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        usage(format!(
            "{} holds no checkpoint to resume ({}: {e})",
            run_dir.display(),
            path.display()
        ))
    })?;
    let plan: CheckpointPlan = serde_json::from_str(&text).map_err(|e| {
        usage(format!(
            "checkpoint plan {} is damaged: {e}",
            path.display()
        ))
    })?;
    if plan.version != crate::VERSION {
        return Err(usage(format!(
            "the checkpoint in {} was written by smolsed {}, this is {}",
            run_dir.display(),
            plan.version,
            crate::VERSION
        )));
    }
    Ok(plan.problem)
}

/// The memory estimate of `plan` on `threads` threads, with as many runs at
/// a time as fit in what this machine has available; refuses, with the
/// estimate and the memory available, when one run at a time does not fit.
pub fn ensemble_memory(plan: &ParticleProblem, threads: usize) -> Result<EnsembleMemory> {
    let available = Available::now();
    let (e, fits) = EnsembleMemory::fitting(plan, threads, &available);
    if fits {
        return Ok(e);
    }
    Err(usage(format!(
        "{} runs of {} monomers need about {} of memory ({} for a run's system, {} for the tables at the end; address space {}), more than this machine has available ({}); fewer monomers or runs would fit",
        plan.runs,
        plan.monomers,
        gib(e.peak),
        gib(e.run.peak),
        gib(e.tables),
        gib(e.address_space),
        available.describe()
    )))
}

/// Runs the ensemble of `plan` to its last s-value: fresh runs, or (with
/// `resume`, a checkpoint directory) each run from its saved state, a run
/// without one from its seed. Runs go as many at a time as the memory
/// estimate allows, up to the threads of the current rayon pool, the pool's
/// threads shared among them ([`ensemble_memory`]; refused when one run
/// does not fit); the results do not depend on either. Stopped by `ctl`,
/// every run started saves its state into the checkpoint directory and
/// [`StudyError::Interrupted`] is returned with the smallest s reached.
pub fn run_particles(
    plan: &ParticleProblem,
    resume: Option<&Path>,
    ctl: &Control,
    command_line: Vec<String>,
) -> Result<RunData> {
    let grid = MassGrid::new(plan.grid(), plan.total_mass())?;
    let started = Instant::now();
    let threads = rayon::current_num_threads();
    let at_once = ensemble_memory(plan, threads)?.at_once;
    let per_run = (threads / at_once).max(1);
    let mut states: Vec<Option<RunState>> = (0..plan.runs).map(|_| None).collect();
    let order: Vec<usize> = (0..plan.runs).collect();
    let mut stopped = false;
    for wave in order.chunks(at_once) {
        let advanced: Vec<Result<(usize, RunState, bool)>> = wave
            .par_iter()
            .map(|&r| {
                let saved = match resume {
                    Some(dir) => RunState::load(r, dir)?,
                    None => None,
                };
                let mut state = match saved {
                    Some(s) => s,
                    None => RunState::new(plan, r)?,
                };
                if let Phase::Running(sim) = &mut state.phase {
                    sim.set_threads(per_run);
                }
                let done = state.advance(r, plan, &grid, ctl, started)?;
                Ok((r, state, done))
            })
            .collect();
        for a in advanced {
            let (r, state, done) = a?;
            stopped |= !done;
            states[r] = Some(state);
        }
        if stopped {
            return Err(interrupted(plan, &states, ctl));
        }
    }
    let runs: Vec<RunState> = states.into_iter().flatten().collect();
    results(
        plan,
        &grid,
        runs,
        ctl.images,
        command_line,
        resume.is_some(),
        started,
    )
}

/// The error of a stopped ensemble: the smallest s reached by the runs
/// started and where the checkpoint is (every run started has saved its
/// state; a run not started has none and starts from its seed).
fn interrupted(plan: &ParticleProblem, states: &[Option<RunState>], ctl: &Control) -> StudyError {
    let s_min = states
        .iter()
        .flatten()
        .map(|s| s.s(plan))
        .fold(f64::INFINITY, f64::min);
    let waiting = states.iter().filter(|s| s.is_none()).count();
    let not_started = if waiting > 0 {
        format!(" ({waiting} runs not started)")
    } else {
        String::new()
    };
    match &ctl.checkpoints {
        Some(dir) => StudyError::Interrupted(format!(
            "stopped at s = {s_min:.1}{not_started} with a checkpoint in {}",
            dir.display()
        )),
        None => StudyError::Interrupted(format!(
            "stopped at s = {s_min:.1}{not_started} (no checkpoint was asked for)"
        )),
    }
}

/// The tables, samples, images and `run.json` of a finished ensemble; the
/// runs are consumed as the tables are built.
fn results(
    plan: &ParticleProblem,
    grid: &MassGrid,
    runs: Vec<RunState>,
    render: Option<&ImageRenderer>,
    command_line: Vec<String>,
    resumed: bool,
    started: Instant,
) -> Result<RunData> {
    let wall = started.elapsed().as_secs_f64();
    let stats = summarise(&runs.iter().map(|r| r.outputs.clone()).collect::<Vec<_>>());
    let (moments, distribution) = super::mc::ensemble_tables(grid, &stats);
    let images = match render {
        Some(render) => sample_images(&runs[0], render)?,
        None => Vec::new(),
    };
    let meta = metadata(plan, &runs, stats.len(), resumed, wall);
    let (clusters, projections, samples) = tables(runs);
    let mut data = RunData {
        meta: RunMeta::new(command_line, EngineMeta::Particles(meta)),
        moments,
        distribution,
        particles: Some(ParticleTables {
            clusters,
            projections,
            samples,
            images,
            missing: Vec::new(),
        }),
        extra: Default::default(),
    };
    crate::physical::add_particle_run_tables(&mut data, plan)?;
    Ok(data)
}

/// The images of a run's sample clusters, named by output, rank and mass
/// (`s2-rank0-mass1234.png`).
fn sample_images(run: &RunState, render: &ImageRenderer) -> Result<Vec<(String, Vec<u8>)>> {
    run.samples
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let rank = run.samples[..k]
                .iter()
                .filter(|o| o.output == s.output)
                .count();
            let name = format!("s{}-rank{rank}-mass{}.png", s.output, s.mass);
            let png = render(&s.rods).map_err(|e| {
                StudyError::Numerical(format!("cannot draw the sample image {name}: {e}"))
            })?;
            Ok((name, png))
        })
        .collect()
}

/// The cluster records, projections and samples of every run, each run's
/// records and projections freed as they are moved into the tables (the
/// tables grow by exactly each run's rows).
fn tables(runs: Vec<RunState>) -> (ClusterTable, ProjectionTable, SampleTable) {
    let mut clusters = ClusterTable::default();
    let mut projections = ProjectionTable::default();
    let mut samples = SampleTable::default();
    for (r, run) in runs.into_iter().enumerate() {
        let RunState {
            phase,
            projections: seen,
            samples: kept,
            ..
        } = run;
        let Phase::Finished(finished) = phase else {
            unreachable!("the tables are made of finished runs")
        };
        append_records(&mut clusters, r, finished.records);
        for p in seen {
            append_projections(&mut projections, r, p);
        }
        for s in &kept {
            for (k, rod) in s.rods.iter().enumerate() {
                samples.run.push(r);
                samples.t.push(s.t);
                samples.cluster.push(s.cluster);
                samples.mass.push(s.mass);
                samples.rod.push(k);
                samples.a.push(rod.a.0);
                samples.b.push(rod.b.0);
            }
        }
    }
    (clusters, projections, samples)
}

/// Appends `items` to `column`, growing it by exactly their number.
fn extend_exact<T>(column: &mut Vec<T>, items: impl ExactSizeIterator<Item = T>) {
    column.reserve_exact(items.len());
    column.extend(items);
}

/// Moves run `r`'s records into the clusters table (the mass is the
/// parents' sum, as the join made it), freeing each column once copied.
fn append_records(table: &mut ClusterTable, r: usize, records: Records) {
    let Records {
        t,
        rg,
        r_enc,
        parents,
        rods,
    } = records;
    extend_exact(&mut table.run, std::iter::repeat_n(r, t.len()));
    extend_exact(&mut table.t, t.into_iter());
    extend_exact(&mut table.mass, parents.iter().map(|[a, b]| a + b));
    extend_exact(&mut table.parent_a, parents.iter().map(|p| p[0]));
    extend_exact(&mut table.parent_b, parents.iter().map(|p| p[1]));
    drop(parents);
    extend_exact(&mut table.rods, rods.into_iter().map(|k| k as usize));
    extend_exact(&mut table.rg, rg.into_iter());
    extend_exact(&mut table.r_enc, r_enc.into_iter());
}

/// Moves one output's projections of run `r` into the projections table.
fn append_projections(table: &mut ProjectionTable, r: usize, p: Projections) {
    let n = p.mass.len();
    extend_exact(&mut table.run, std::iter::repeat_n(r, n));
    extend_exact(&mut table.t, std::iter::repeat_n(p.t, n));
    extend_exact(&mut table.cluster, 0..n);
    extend_exact(
        &mut table.aspect,
        p.d_max
            .iter()
            .zip(&p.d_width)
            .map(|(&d, &w)| if d > 0.0 { w / d } else { 0.0 }),
    );
    extend_exact(&mut table.mass, p.mass.into_iter());
    extend_exact(&mut table.d_max, p.d_max.into_iter());
    extend_exact(&mut table.d_width, p.d_width.into_iter());
}

/// `run.json` of a finished ensemble: the plan, counters summed over runs.
fn metadata(
    plan: &ParticleProblem,
    runs: &[RunState],
    outputs: usize,
    resumed: bool,
    wall: f64,
) -> ParticleMeta {
    let mut total = Counters::default();
    for r in runs {
        let c = r.counters();
        total.proposals += c.proposals;
        total.approaches += c.approaches;
        total.collisions += c.collisions;
        total.segment_tests += c.segment_tests;
        total.rods_placed += c.rods_placed;
    }
    ParticleMeta {
        parameters: plan.clone(),
        resumed,
        counters: ParticleCounters {
            proposals: total.proposals,
            close_approaches: total.approaches,
            collisions: total.collisions,
            hit_fraction: total.collisions as f64 / total.approaches.max(1) as f64,
            segment_tests: total.segment_tests,
            rods_placed: total.rods_placed,
            acceptance_ratio: total.approaches as f64 / total.proposals.max(1) as f64,
            wall_seconds_this_session: wall,
        },
        outputs,
        samples: "samples.csv: the 3 largest clusters of each run at each output, in the frame of their projection in projections.csv; images/: those of run 0 seen along -z".into(),
        units: plan.cloud.as_ref().map(|c| c.units),
    }
}

/// How a particle ensemble is started in a run directory.
pub enum Start {
    /// A fresh ensemble into `out` (a new `runs/run-NNNN` if `None`).
    Fresh {
        /// The ensemble.
        plan: ParticleProblem,
        /// The output directory.
        out: Option<PathBuf>,
        /// Write into a non-empty directory.
        force: bool,
    },
    /// Continue the checkpoint in this run directory.
    Resume(PathBuf),
}

/// Runs a particle ensemble in a run directory: a fresh one gets
/// `DIR/checkpoint/` first (so that a stop can be resumed), a resumed one
/// continues from it; the finished run's files are written and the
/// checkpoint removed. A fresh run that fails for any reason but a stop
/// removes its checkpoint, and its directory if it made it and it is empty.
///
/// `ctl` says when to checkpoint and stop; its checkpoint directory is
/// always `DIR/checkpoint/` (whatever `ctl.checkpoints` holds).
pub fn particles_into_dir(
    start: Start,
    ctl: Control,
    command_line: Vec<String>,
) -> Result<(PathBuf, RunData)> {
    let threads = rayon::current_num_threads();
    let (plan, dir, fresh) = match start {
        Start::Resume(dir) => {
            let plan = load_checkpoint(&dir)?;
            ensemble_memory(&plan, threads)?;
            (plan, dir, false)
        }
        Start::Fresh { plan, out, force } => {
            crate::run_dir::check_out_dir(out.as_deref(), force)?;
            ensemble_memory(&plan, threads)?;
            // nothing can fail on input from here on, so the directory is made
            // now to hold the checkpoints
            let dir = crate::run_dir::prepare_run_dir(out.as_deref(), force)?;
            start_checkpoint(&dir, &plan)?;
            (plan, dir, true)
        }
    };
    let cp = checkpoint_dir(&dir);
    let ctl = Control {
        checkpoints: Some(cp.clone()),
        ..ctl
    };
    let resume = (!fresh).then_some(cp.as_path());
    let data = match run_particles(&plan, resume, &ctl, command_line) {
        Ok(d) => d,
        Err(e @ StudyError::Interrupted(_)) => return Err(e),
        Err(e) => {
            if fresh {
                let _ = std::fs::remove_dir_all(checkpoint_dir(&dir));
                let _ = std::fs::remove_dir(&dir);
            }
            return Err(e);
        }
    };
    data.write_files(&dir)?;
    std::fs::remove_dir_all(&cp).io(|| format!("cannot remove {}", cp.display()))?;
    Ok((dir, data))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One output's projections into the table, by hand: the aspect is
    /// D_w/D (0.5 and 0.25), and 0 for a projection of no extent (a rod
    /// seen end-on), never 0/0; the clusters are numbered from 0 within
    /// the output and every column has a row per cluster.
    #[test]
    fn projections_append_with_their_aspect_and_a_point_has_aspect_zero() {
        let mut table = ProjectionTable::default();
        let p = Projections {
            t: 2.5,
            mass: vec![1.0, 3.0, 7.0],
            d_max: vec![1.0, 0.0, 4.0],
            d_width: vec![0.5, 0.0, 1.0],
        };
        append_projections(&mut table, 3, p);
        assert_eq!(table.aspect, [0.5, 0.0, 0.25]);
        assert_eq!(table.cluster, [0, 1, 2]);
        assert_eq!(table.run, [3, 3, 3]);
        assert_eq!(table.t, [2.5; 3]);
        assert_eq!(table.mass, [1.0, 3.0, 7.0]);
        assert_eq!(table.d_max, [1.0, 0.0, 4.0]);
        assert_eq!(table.d_width, [0.5, 0.0, 1.0]);
    }
}
