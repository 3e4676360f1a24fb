//! Run parameters: command-line flags, an optional TOML file with the same
//! keys (a flag beats the file), defaults, and validation.

use crate::usage;
use clap::Args;
use serde::{Deserialize, Serialize};
use smolsed_kernel::{BuiltinKernel, GridSpec};
use smolsed_ode::{Init, Method, Outputs, Scheme, SolverOptions};
use std::path::PathBuf;

/// Default geometric bins per decade: the cheapest setting that meets the
/// accuracy targets of `validation/README.md`.
pub const DEFAULT_BINS_PER_DECADE: u64 = 20;
/// Default outputs: the paper's s-values (fig. 2) and s = 1000.
pub const DEFAULT_S_VALUES: [f64; 5] = [20.0, 50.0, 150.0, 400.0, 1000.0];

/// Reads a TOML config file into `T` (unknown keys are errors when `T`
/// denies them); both failures are usage errors naming the file.
pub fn read_config<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> anyhow::Result<T> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| usage(format!("cannot read config file {}: {e}", path.display())))?;
    toml::from_str(&text).map_err(|e| {
        usage(format!(
            "malformed config file {}: {}",
            path.display(),
            e.message()
        ))
    })
}

/// Flags of `smolsed run`. Every flag is optional; the TOML file given with
/// `--config` takes the same keys (kebab-case), and a flag beats the file.
#[derive(Debug, Clone, Default, Args, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct RunArgs {
    /// Kernel: diffsed, constant, sum or product [default: diffsed].
    #[arg(long)]
    pub kernel: Option<String>,
    /// Fall-speed exponent α of the diffsed kernel, in (0, 1] [default: 0.55].
    #[arg(long, allow_negative_numbers = true)]
    pub alpha: Option<f64>,
    /// Fractal dimension d_f in (1, 3] [default: max(2, 1/(1-α)) for α ≤ 2/3, 3 above].
    #[arg(long, allow_negative_numbers = true)]
    pub df: Option<f64>,
    /// Initial condition: rods (equal numbers of masses 1 and 2) or monodisperse [default: rods].
    #[arg(long)]
    pub init: Option<String>,
    /// Total initial number per unit volume [default: 1].
    #[arg(long, allow_negative_numbers = true)]
    pub n0: Option<f64>,
    /// K: integer masses 1..K get a bin each [default: 16, more above 40 bins per decade so that no cell is narrower than 1].
    #[arg(long)]
    pub exact_below: Option<u64>,
    /// Geometric bins per decade above K [default: 20].
    #[arg(long)]
    pub bins_per_decade: Option<u64>,
    /// Cap the grid at this mass; mass formed above it is counted in run.json [default: the grid grows].
    #[arg(long, allow_negative_numbers = true)]
    pub max_mass: Option<f64>,
    /// Output times t1,t2,...; the run ends at the last.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub times: Option<Vec<f64>>,
    /// Output when s = M2/M1 reaches s1,s2,...; the run ends at the last [default: 20,50,150,400,1000].
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub s_values: Option<Vec<f64>>,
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
    /// (mc) Initial clusters per run [default: 100000].
    #[arg(long, allow_negative_numbers = true)]
    pub particles: Option<usize>,
    /// (mc) Independent runs [default: 8].
    #[arg(long, allow_negative_numbers = true)]
    pub runs: Option<usize>,
    /// (mc) Random seed; run r uses the seed's stream advanced by r jumps [default: 20040821].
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

impl RunArgs {
    /// Fills unset flags from the file given with `--config`.
    pub fn merge_config_file(mut self) -> anyhow::Result<Self> {
        let Some(path) = self.config.clone() else {
            return Ok(self);
        };
        let file: RunArgs = read_config(&path)?;
        macro_rules! fill {
            ($($f:ident),*) => { $( if self.$f.is_none() { self.$f = file.$f; } )* };
        }
        fill!(
            kernel,
            alpha,
            df,
            init,
            n0,
            exact_below,
            bins_per_decade,
            max_mass,
            times,
            s_values,
            method,
            scheme,
            rtol,
            atol,
            particles,
            runs,
            seed,
            out
        );
        self.force |= file.force;
        Ok(self)
    }
}

/// The parameters every engine shares, validated.
#[derive(Debug, Clone, Serialize)]
pub struct CommonConfig {
    pub kernel: BuiltinKernel,
    pub init: Init,
    pub n0: f64,
    pub grid: GridSpec,
    pub outputs: Outputs,
    #[serde(skip)]
    pub out: Option<PathBuf>,
    #[serde(skip)]
    pub force: bool,
}

/// A validated `smolsed run`: every parameter after defaults.
#[derive(Debug, Clone, Serialize)]
pub struct RunConfig {
    pub kernel: BuiltinKernel,
    pub init: Init,
    pub n0: f64,
    pub grid: GridSpec,
    pub outputs: Outputs,
    pub scheme: Scheme,
    pub solver: SolverOptions,
    #[serde(skip)]
    pub out: Option<PathBuf>,
    #[serde(skip)]
    pub force: bool,
}

fn finite_positive(name: &str, v: f64) -> anyhow::Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(usage(format!(
            "{name} must be a finite positive number, got {v}"
        )))
    }
}

fn increasing(name: &str, v: &[f64]) -> anyhow::Result<()> {
    if v.is_empty() {
        return Err(usage(format!("{name} is empty")));
    }
    for &x in v {
        finite_positive(name, x)?;
    }
    if let Some(w) = v.windows(2).find(|w| w[1] <= w[0]) {
        return Err(usage(format!(
            "{name} must be strictly increasing ({} is followed by {})",
            w[0], w[1]
        )));
    }
    Ok(())
}

impl CommonConfig {
    /// Applies defaults to the shared parameters and checks them; errors
    /// are usage errors.
    pub fn resolve(args: &RunArgs) -> anyhow::Result<Self> {
        let kernel_name = args.kernel.as_deref().unwrap_or("diffsed");
        let alpha = args.alpha.unwrap_or(0.55);
        if kernel_name != "diffsed" && (args.alpha.is_some() || args.df.is_some()) {
            return Err(usage(format!(
                "--alpha and --df apply to the diffsed kernel only (kernel is {kernel_name})"
            )));
        }
        let kernel = BuiltinKernel::from_name(kernel_name, alpha, args.df)
            .map_err(|e| usage(e.to_string()))?;
        let init = match args.init.as_deref().unwrap_or("rods") {
            "rods" => Init::Rods,
            "monodisperse" => Init::Monodisperse,
            other => {
                return Err(usage(format!(
                    "unknown init '{other}' (expected rods or monodisperse)"
                )));
            }
        };
        if matches!(kernel, BuiltinKernel::Diffsed { .. }) && init == Init::Monodisperse {
            return Err(usage(
                "the diffsed kernel vanishes for equal masses: a monodisperse start never evolves (use --init rods)",
            ));
        }
        let n0 = finite_positive("n0", args.n0.unwrap_or(1.0))?;
        let bins_per_decade = args.bins_per_decade.unwrap_or(DEFAULT_BINS_PER_DECADE);
        let grid = GridSpec {
            exact_below: args
                .exact_below
                .unwrap_or_else(|| GridSpec::default_exact_below(bins_per_decade)),
            bins_per_decade,
            max_mass: args.max_mass,
        };
        grid.validate().map_err(|e| usage(e.to_string()))?;
        let outputs = match (args.times.clone(), args.s_values.clone()) {
            (Some(_), Some(_)) => {
                return Err(usage("give either --times or --s-values, not both"));
            }
            (Some(t), None) => {
                increasing("times", &t)?;
                if matches!(kernel, BuiltinKernel::Product) {
                    let gel = 1.0 / n0;
                    if let Some(&last) = t.last()
                        && last >= gel
                    {
                        return Err(usage(format!(
                            "the product kernel gels at t = 1/n0 = {gel}; times must stay below it (last is {last})"
                        )));
                    }
                }
                Outputs::Times(t)
            }
            (None, s) => {
                let s = s.unwrap_or_else(|| DEFAULT_S_VALUES.to_vec());
                increasing("s-values", &s)?;
                let s0 = init.s0();
                if s[0] < s0 {
                    return Err(usage(format!(
                        "s-value {} is below the initial s = M2/M1 = {s0:.6} of the {} start",
                        s[0],
                        args.init.as_deref().unwrap_or("rods")
                    )));
                }
                if let Some(cap) = grid.max_mass {
                    let last = *s.last().unwrap();
                    if last >= cap {
                        return Err(usage(format!(
                            "s-value {last} cannot be reached on a grid capped at max-mass {cap} (s ≤ the largest mass)"
                        )));
                    }
                }
                Outputs::SValues(s)
            }
        };
        if let Some(cap) = grid.max_mass
            && cap < init.max_mass()
        {
            return Err(usage(format!(
                "max-mass {cap} is below the largest initial mass {}",
                init.max_mass()
            )));
        }
        Ok(CommonConfig {
            kernel,
            init,
            n0,
            grid,
            outputs,
            out: args.out.clone(),
            force: args.force,
        })
    }
}

/// Refuses flags of the other engines.
fn reject(given: &[(&str, bool)], engine: &str) -> anyhow::Result<()> {
    match given.iter().find(|g| g.1) {
        Some((flag, _)) => Err(usage(format!("{flag} does not apply to smolsed {engine}"))),
        None => Ok(()),
    }
}

impl RunConfig {
    /// Applies defaults and checks every parameter; errors are usage errors.
    pub fn resolve(args: RunArgs) -> anyhow::Result<Self> {
        let args = args.merge_config_file()?;
        reject(
            &[
                ("--particles", args.particles.is_some()),
                ("--runs", args.runs.is_some()),
                ("--seed", args.seed.is_some()),
            ],
            "run",
        )?;
        let CommonConfig {
            kernel,
            init,
            n0,
            grid,
            outputs,
            out,
            force,
        } = CommonConfig::resolve(&args)?;
        let scheme = match args.scheme.as_deref().unwrap_or("galerkin") {
            "galerkin" | "dg" => Scheme::Galerkin,
            "fixed-pivot" | "fp" => Scheme::FixedPivot,
            other => {
                return Err(usage(format!(
                    "unknown scheme '{other}' (expected galerkin or fixed-pivot)"
                )));
            }
        };
        let mut solver = SolverOptions::defaults(n0);
        solver.method = match &args.method {
            Some(m) => Method::from_name(m).map_err(|e| usage(e.to_string()))?,
            // measured (validation/README.md): the explicit method is fastest
            // with the Galerkin scheme; fixed pivot's heavy tail pushes the
            // grid far out, where the top bins make the system stiff
            None if scheme == Scheme::FixedPivot => Method::Rodas4,
            None => Method::Dopri54,
        };
        if let Some(r) = args.rtol {
            solver.rtol = r;
        }
        if let Some(a) = args.atol {
            solver.atol = a;
        }
        solver.validate().map_err(|e| usage(e.to_string()))?;
        solver.negative_tolerance = solver.negative_tolerance.max(10.0 * solver.atol);

        Ok(RunConfig {
            kernel,
            init,
            n0,
            grid,
            outputs,
            scheme,
            solver,
            out,
            force,
        })
    }
}
