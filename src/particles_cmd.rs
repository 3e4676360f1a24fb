//! `smolsed particles`: the paper's 3-D rod-cluster simulation (§III).

use crate::output::{check_out_dir, prepare_run_dir, write_atomic, write_ensemble_tables};
use crate::usage;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;
use smolsed_kernel::{GridSpec, MassGrid};
use smolsed_mc::{RunOutput, summarise};
use smolsed_particles::{
    ClusterRecord, Counters, Monomer, ParticleError, Simulation, projected_dimensions,
};
use std::path::PathBuf;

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
    /// TOML file with any of these keys.
    #[arg(long)]
    #[serde(skip)]
    pub config: Option<PathBuf>,
}

/// One random projection of a cluster present at an output.
struct Projection {
    t: f64,
    cluster: usize,
    mass: f64,
    d_max: f64,
    d_width: f64,
}

struct RunResult {
    outputs: Vec<RunOutput>,
    projections: Vec<Projection>,
    records: Vec<ClusterRecord>,
    counters: Counters,
}

/// Runs the particle simulation and writes the run directory.
pub fn particles(mut args: ParticlesArgs) -> anyhow::Result<()> {
    let command_line: Vec<String> = std::env::args().collect();
    if let Some(path) = args.config.clone() {
        let file: ParticlesArgs = crate::config::read_config(&path)?;
        macro_rules! fill {
            ($($f:ident),*) => { $( if args.$f.is_none() { args.$f = file.$f; } )* };
        }
        fill!(alpha, monomers, monomer, s_values, runs, seed, out);
        args.force |= file.force;
    }
    let alpha = args.alpha.unwrap_or(0.55);
    if !(alpha.is_finite() && alpha > 0.0 && alpha <= 1.0) {
        return Err(usage(format!(
            "alpha must be a finite number in (0, 1], got {alpha}"
        )));
    }
    let monomers = args.monomers.unwrap_or(250_000);
    if monomers < 2 {
        return Err(usage(format!(
            "--monomers must be at least 2, got {monomers}"
        )));
    }
    let monomers = monomers as usize;
    let runs = args.runs.unwrap_or(1);
    if !(1..=crate::mc_cmd::MAX_RUNS as i64).contains(&runs) {
        return Err(usage(format!(
            "--runs must be between 1 and {}, got {runs}",
            crate::mc_cmd::MAX_RUNS
        )));
    }
    let runs = runs as usize;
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
    let per_rod = if monomer == Monomer::Rosettes {
        3.0
    } else {
        1.0
    };
    let total_mass = per_rod * 1.5 * monomers as f64;
    let s0 = per_rod * 5.0 / 3.0;
    if s_values[0] < s0 {
        return Err(usage(format!(
            "s-value {} is below the initial s = {s0:.4}",
            s_values[0]
        )));
    }
    let last = *s_values.last().unwrap();
    // a run needs clusters left to average over: at least ~30 at the last s
    if last * 30.0 > total_mass {
        return Err(usage(format!(
            "{monomers} monomers are too few to reach s = {last}: the total mass {total_mass} would leave fewer than 30 clusters"
        )));
    }
    check_out_dir(args.out.as_deref(), args.force)?;
    let seed = args.seed.unwrap_or(crate::mc_cmd::DEFAULT_SEED);
    let spec = GridSpec {
        exact_below: 16,
        bins_per_decade: 20,
        max_mass: None,
    };
    let grid = MassGrid::new(spec, total_mass).map_err(|e| usage(e.to_string()))?;

    let bar = ProgressBar::new_spinner();
    bar.set_style(ProgressStyle::with_template("{spinner} {elapsed} {msg}").unwrap());
    let started = std::time::Instant::now();
    let results: Vec<Result<RunResult, ParticleError>> = (0..runs)
        .into_par_iter()
        .map(|r| {
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
            for _ in 0..r {
                rng.jump();
            }
            let mut sim = Simulation::new(monomer, monomers, alpha, 1.0, rng);
            sim.check_motion()?;
            let mut outputs = Vec::new();
            let mut projections = Vec::new();
            let mut next = 0;
            let mut steps = 0u64;
            while next < s_values.len() {
                if sim.step() {
                    while next < s_values.len() && sim.s() >= s_values[next] {
                        let mut counts = vec![0.0; grid.len()];
                        for c in sim.live() {
                            grid.deposit(c.mass, 1.0, &mut counts);
                        }
                        let v = sim.volume();
                        counts.iter_mut().for_each(|c| *c /= v);
                        // one random projection of every cluster (paper §V)
                        let rotations: Vec<_> =
                            (0..sim.clusters()).map(|_| sim.random_rotation()).collect();
                        for (k, (c, rot)) in sim.live().zip(&rotations).enumerate() {
                            let (d_max, d_width) = projected_dimensions(c, rot);
                            projections.push(Projection {
                                t: sim.t(),
                                cluster: k,
                                mass: c.mass,
                                d_max,
                                d_width,
                            });
                        }
                        outputs.push(RunOutput {
                            t: sim.t(),
                            clusters: sim.clusters(),
                            moments: [
                                sim.clusters() as f64 / v,
                                total_mass / v,
                                sim.s() * total_mass / v,
                            ],
                            counts,
                        });
                        next += 1;
                    }
                }
                steps += 1;
                if steps.is_multiple_of(1 << 16) && started.elapsed().as_secs_f64() > 1.0 {
                    let c = sim.counters();
                    bar.set_message(format!(
                        "run {r}: s = {:.1}  clusters = {}  collisions/s = {:.0}",
                        sim.s(),
                        sim.clusters(),
                        c.collisions as f64 / started.elapsed().as_secs_f64()
                    ));
                    bar.tick();
                }
            }
            Ok(RunResult {
                outputs,
                projections,
                records: sim.records().to_vec(),
                counters: sim.counters(),
            })
        })
        .collect();
    bar.finish_and_clear();
    let mut done = Vec::with_capacity(runs);
    for r in results {
        done.push(r.map_err(|e| usage(e.to_string()))?);
    }
    let wall = started.elapsed().as_secs_f64();
    let stats = summarise(&done.iter().map(|r| r.outputs.clone()).collect::<Vec<_>>());

    let dir = prepare_run_dir(args.out.as_deref(), args.force)?;
    write_ensemble_tables(&dir, &grid, &stats)?;
    write_atomic(&dir, "clusters.csv", |w| {
        writeln!(w, "run,t,mass,rods,rg,r_enc,parent_a,parent_b")?;
        for (r, run) in done.iter().enumerate() {
            for c in &run.records {
                writeln!(
                    w,
                    "{r},{:.9e},{},{},{:.9e},{:.9e},{},{}",
                    c.t, c.mass, c.rods, c.rg, c.r_enc, c.parents.0, c.parents.1
                )?;
            }
        }
        Ok(())
    })?;
    write_atomic(&dir, "projections.csv", |w| {
        writeln!(w, "run,t,cluster,mass,d_max,d_width,aspect")?;
        for (r, run) in done.iter().enumerate() {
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
    let mut total = Counters::default();
    for r in &done {
        total.proposals += r.counters.proposals;
        total.approaches += r.counters.approaches;
        total.collisions += r.counters.collisions;
        total.segment_tests += r.counters.segment_tests;
    }
    let meta = crate::output::run_metadata(
        "particles",
        &command_line,
        json!({
            "parameters": {
                "alpha": alpha,
                "monomers": monomers,
                "monomer": monomer,
                "s_values": s_values,
                "runs": runs,
                "seed": seed,
                "n0": 1.0,
                "volume": monomers as f64,
                "grid": spec,
                "kernel": { "name": "particles", "alpha": alpha },
            },
            "counters": {
                "proposals": total.proposals,
                "close_approaches": total.approaches,
                "collisions": total.collisions,
                "hit_fraction": total.collisions as f64 / total.approaches.max(1) as f64,
                "segment_tests": total.segment_tests,
                "wall_seconds": wall,
                "collisions_per_second": total.collisions as f64 / wall,
            },
            "outputs": stats.len(),
        }),
    );
    write_atomic(&dir, "run.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &meta)?;
        writeln!(w)?;
        Ok(())
    })?;
    println!(
        "smolsed particles: alpha = {alpha}, {monomers} {monomer:?} × {runs} runs, seed {seed}"
    );
    println!("{:>12} {:>12} {:>14}", "t", "s", "clusters/V");
    for o in &stats {
        println!("{:>12.5} {:>12.3} {:>14.6e}", o.t.0, o.s.0, o.moments[0].0);
    }
    println!(
        "{} collisions from {} close approaches ({:.1}% hits), {:.1} s, {:.0} collisions/s",
        total.collisions,
        total.approaches,
        100.0 * total.collisions as f64 / total.approaches.max(1) as f64,
        wall,
        total.collisions as f64 / wall
    );
    println!("files written to {}", dir.display());
    Ok(())
}
