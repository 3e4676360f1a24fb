//! The flags of the engine commands, in groups that each command flattens
//! (so every command's help lists exactly its own flags), and their
//! translation into the library's [`RunOptions`].

use clap::Args;
use smolsed_study::problem::ConfigFile;
use smolsed_study::{RunOptions, StudyError};
use std::path::PathBuf;

/// Flags every engine command takes.
#[derive(Debug, Clone, Default, Args)]
pub struct CommonArgs {
    /// Fall-speed exponent α of paper eq. 4, in (0, 1] [default: 0.55].
    #[arg(long, allow_negative_numbers = true)]
    pub alpha: Option<f64>,
    /// Output when s = M2/M1 reaches s1,s2,...; the run ends at the last [default: 20,50,150,400,1000; particles 20,50,150,400].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub s_values: Option<Vec<f64>>,
    /// Output directory [default: a new runs/run-NNNN].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into a non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// TOML file with any of these flags as keys (kebab-case); a flag beats the file.
    #[arg(long)]
    pub config: Option<PathBuf>,
}

/// Flags of the kernel engines (run, mc) that a scan passes to every point.
#[derive(Debug, Clone, Default, Args)]
pub struct StartArgs {
    /// Kernel: diffsed, constant, sum or product [default: diffsed].
    #[arg(long)]
    pub kernel: Option<String>,
    /// Initial condition: rods (equal numbers of masses 1 and 2) or monodisperse [default: rods].
    #[arg(long)]
    pub init: Option<String>,
    /// Total initial number per unit volume [default: 1].
    #[arg(long, allow_negative_numbers = true)]
    pub n0: Option<f64>,
    /// K: integer masses 1..K get a bin each [default: 16, more above 40 bins per decade so that no cell is narrower than 1]; with --max-mass ≤ K every mass has its own bin (the fully discrete equations, fast sums without pair tables, up to 1048576 masses).
    #[arg(long, allow_negative_numbers = true)]
    pub exact_below: Option<u64>,
    /// Output times t1,t2,...; the run ends at the last.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub times: Option<Vec<f64>>,
}

/// Flags of the kernel engines (run, mc).
#[derive(Debug, Clone, Default, Args)]
pub struct KernelArgs {
    #[command(flatten)]
    pub start: StartArgs,
    /// Fractal dimension d_f in (1, 3] [default: max(2, 1/(1-α)) for α ≤ 2/3, 3 above].
    #[arg(long, allow_negative_numbers = true)]
    pub df: Option<f64>,
    /// Geometric bins per decade above K [default: 20].
    #[arg(long, allow_negative_numbers = true)]
    pub bins_per_decade: Option<u64>,
}

/// Flags of the rate equations only.
#[derive(Debug, Clone, Default, Args)]
pub struct SolverArgs {
    /// Cap the grid at this mass; mass formed above it is counted in run.json [default: the grid grows].
    #[arg(long, allow_negative_numbers = true)]
    pub max_mass: Option<f64>,
    /// Time integrator: dopri54 (explicit) or rodas4 (implicit) [default: the faster one measured: dopri54, rodas4 with --scheme fixed-pivot].
    #[arg(long)]
    pub method: Option<String>,
    /// Birth-term scheme: galerkin or fixed-pivot [default: galerkin].
    #[arg(long)]
    pub scheme: Option<String>,
    /// Relative tolerance [default: 1e-6].
    #[arg(long, allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance [default: 1e-12 × n0].
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// Collision sums: auto, direct (every pair), fft (prefix-sum losses, FFT gains), tables (the pair tables) or scaled (the pair tables held once per cell offset, for the built-in kernels on a hybrid grid) [default: auto: fft when every mass up to --max-mass has its own bin, scaled for a built-in kernel on a hybrid grid whose top is a cell edge (galerkin), tables otherwise].
    #[arg(long)]
    pub discrete_sums: Option<String>,
}

impl SolverArgs {
    /// The options of this group.
    pub fn options(&self) -> RunOptions {
        RunOptions {
            max_mass: self.max_mass,
            method: self.method.clone(),
            scheme: self.scheme.clone(),
            rtol: self.rtol,
            atol: self.atol,
            discrete_sums: self.discrete_sums.clone(),
            ..Default::default()
        }
    }
}

/// Flags of the stochastic ensembles (mc, particles).
#[derive(Debug, Clone, Default, Args)]
pub struct EnsembleArgs {
    /// Independent runs, in parallel [default: 8 for mc, 1 for particles].
    #[arg(long, allow_negative_numbers = true)]
    pub runs: Option<i64>,
    /// Random seed; run r uses the seed's xoshiro stream advanced by r jumps [default: 20040821].
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<u64>,
}

/// `smolsed run`.
#[derive(Debug, Clone, Default, Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub kernel: KernelArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
}

/// `smolsed mc`.
#[derive(Debug, Clone, Default, Args)]
pub struct McArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub kernel: KernelArgs,
    #[command(flatten)]
    pub ensemble: EnsembleArgs,
    /// Initial clusters per run [default: 100000].
    #[arg(long, allow_negative_numbers = true)]
    pub particles: Option<i64>,
    /// Exit 0 when the runs stop before the last output (too few clusters); without it such a run writes what it reached and exits 3.
    #[arg(long)]
    pub allow_partial: bool,
}

/// `smolsed particles`.
#[derive(Debug, Clone, Default, Args)]
pub struct ParticlesArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub ensemble: EnsembleArgs,
    /// Primary particles per run [default: 250000].
    #[arg(long, allow_negative_numbers = true)]
    pub monomers: Option<i64>,
    /// rods or rosettes [default: rods].
    #[arg(long)]
    pub monomer: Option<String>,
    /// Write a checkpoint into DIR/checkpoint every this many seconds.
    #[arg(long, allow_negative_numbers = true)]
    pub checkpoint_every: Option<f64>,
    /// Checkpoint and stop after this many seconds (for batch-queue limits); resume later.
    #[arg(long, allow_negative_numbers = true)]
    pub time_limit: Option<f64>,
    /// Continue the interrupted run in DIR from its checkpoint.
    #[arg(long)]
    pub resume: Option<PathBuf>,
}

impl CommonArgs {
    /// The options of this group.
    fn options(&self) -> RunOptions {
        RunOptions {
            alpha: self.alpha,
            s_values: self.s_values.clone(),
            ..Default::default()
        }
    }

    /// Merges the config file, if any, under `flags` (a flag beats the file).
    pub fn with_config(&self, flags: RunOptions) -> Result<(RunOptions, ConfigFile), StudyError> {
        match &self.config {
            Some(path) => {
                let file = ConfigFile::read(path)?;
                Ok((flags.or(file.options.clone()), file))
            }
            None => Ok((flags, ConfigFile::default())),
        }
    }

    /// The output directory and `force`, the flags beating the file.
    pub fn out(&self, extras: &ConfigFile) -> (Option<PathBuf>, bool) {
        (
            self.out.clone().or_else(|| extras.out.clone()),
            self.force || extras.force,
        )
    }
}

impl StartArgs {
    /// The options of this group.
    pub fn options(&self) -> RunOptions {
        RunOptions {
            kernel: self.kernel.clone(),
            init: self.init.clone(),
            n0: self.n0,
            exact_below: self.exact_below,
            times: self.times.clone(),
            ..Default::default()
        }
    }
}

impl KernelArgs {
    fn options(&self) -> RunOptions {
        RunOptions {
            df: self.df,
            bins_per_decade: self.bins_per_decade,
            ..Default::default()
        }
        .or(self.start.options())
    }
}

impl RunArgs {
    /// The run options the flags give.
    pub fn options(&self) -> RunOptions {
        self.solver
            .options()
            .or(self.common.options())
            .or(self.kernel.options())
    }
}

impl McArgs {
    /// The run options the flags give.
    pub fn options(&self) -> RunOptions {
        RunOptions {
            particles: self.particles,
            runs: self.ensemble.runs,
            seed: self.ensemble.seed,
            ..Default::default()
        }
        .or(self.common.options())
        .or(self.kernel.options())
    }
}

impl ParticlesArgs {
    /// The run options the flags give.
    pub fn options(&self) -> RunOptions {
        RunOptions {
            monomers: self.monomers,
            monomer: self.monomer.clone(),
            runs: self.ensemble.runs,
            seed: self.ensemble.seed,
            ..Default::default()
        }
        .or(self.common.options())
    }
}
