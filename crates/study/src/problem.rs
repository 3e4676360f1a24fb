//! Problems: what a user asks of an engine, with defaults and validation.
//!
//! [`RunOptions`] is what a front end collects (a flag, a config-file key, a
//! Python keyword): every field optional, `None` taking the default. Each
//! engine turns it into its validated problem — [`OdeProblem`],
//! [`McProblem`], [`ParticleProblem`] — or refuses it with a
//! [`StudyError`](crate::StudyError) that names the quantity at fault.
//! Options that do not apply to an engine are refused, not ignored.

use crate::error::{Result, invalid, usage};
use crate::options::Engine;
pub use crate::options::RunOptions;
use crate::run_dir::KernelChoice;
use serde::{Deserialize, Serialize};
use smolsed_kernel::{BuiltinKernel, GridSpec, Outputs};
pub use smolsed_ode::Init;
use smolsed_ode::{Method, Scheme, SolverOptions, SumMethod};
use smolsed_particles::Monomer;

/// Default α: the paper's main case (fig. 2, 3).
pub const DEFAULT_ALPHA: f64 = 0.55;
/// Default geometric bins per decade: the cheapest setting that meets the
/// accuracy targets of `validation/README.md`.
pub const DEFAULT_BINS_PER_DECADE: u64 = 20;
/// Default outputs of the kernel engines (ODE, MC): the paper's s-values
/// (fig. 2) and s = 1000, one decade past them.
pub const DEFAULT_S_VALUES: [f64; 5] = [20.0, 50.0, 150.0, 400.0, 1000.0];
/// Default outputs of the particle simulation: the paper's s-values of
/// fig. 2 only — s = 1000 would leave 375 clusters of 250 000 rods, too few
/// for a distribution.
pub const DEFAULT_PARTICLE_S_VALUES: [f64; 4] = [20.0, 50.0, 150.0, 400.0];
/// An absolute tolerance above this × n0 is refused, before the run: the
/// integrator's own limit ([`smolsed_ode::MAX_ATOL_FRACTION`], of the total
/// initial number n0; measured there: 10⁻⁴ n0 moves M0 by 6.7%), one
/// threshold for the message and the docs.
pub const MAX_ATOL_PER_N0: f64 = smolsed_ode::MAX_ATOL_FRACTION;
/// The absolute tolerance the report card validates, per n0 (the default).
pub const VALIDATED_ATOL_PER_N0: f64 = 1e-12;

/// The coarsest grid of the report card's convergence study and its
/// measured errors (validation/README.md, "The paper's claims": diffsed
/// α = 0.55, rods, s = 10⁴, B = 10 against B = 80).
pub struct ValidatedGrid {
    /// Geometric bins per decade.
    pub bins_per_decade: u64,
    /// Relative error of t at s = 10⁴.
    pub t_error: f64,
    /// Relative error of M0 at s = 10⁴.
    pub m0_error: f64,
}

/// See [`ValidatedGrid`].
pub const VALIDATED_GRID: ValidatedGrid = ValidatedGrid {
    bins_per_decade: 10,
    t_error: 0.007021,
    m0_error: -0.052889,
};

/// Default initial clusters per Monte Carlo run.
pub const DEFAULT_PARTICLES: usize = 100_000;
/// Default monomers per particle run (the paper's size).
pub const DEFAULT_MONOMERS: usize = 250_000;
/// Largest ensemble member: memory grows with particles × runs in flight.
pub const MAX_PARTICLES: usize = 100_000_000;
/// Largest number of runs of an ensemble.
pub const MAX_RUNS: usize = 10_000;
/// Default independent Monte Carlo runs.
pub const DEFAULT_MC_RUNS: usize = 8;
/// Default independent particle runs.
pub const DEFAULT_PARTICLE_RUNS: usize = 1;
/// Default seed (recorded in run.json).
pub const DEFAULT_SEED: u64 = 20040821;
/// A Monte Carlo run stops when fewer clusters remain: below this the
/// statistics of one run are too poor for the moments and the binned
/// distribution.
pub const MIN_CLUSTERS: usize = 100;

fn finite_positive(name: &'static str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(
            name,
            format!("must be a finite positive number, got {v}"),
        ))
    }
}

/// Checks that a list of output times or s-values is non-empty, finite,
/// positive and strictly increasing.
pub fn increasing(name: &'static str, v: &[f64]) -> Result<()> {
    if v.is_empty() {
        return Err(invalid(name, "is empty"));
    }
    for &x in v {
        finite_positive(name, x)?;
    }
    if let Some(w) = v.windows(2).find(|w| w[1] <= w[0]) {
        return Err(invalid(
            name,
            format!(
                "must be strictly increasing ({} is followed by {})",
                w[0], w[1]
            ),
        ));
    }
    Ok(())
}

/// A count option in `lo..=hi`.
fn count(
    name: &'static str,
    v: Option<i64>,
    default: usize,
    lo: usize,
    hi: usize,
) -> Result<usize> {
    let v = v.unwrap_or(default as i64);
    if (lo as i64..=hi as i64).contains(&v) {
        Ok(v as usize)
    } else {
        Err(invalid(
            name,
            format!("must be between {lo} and {hi}, got {v}"),
        ))
    }
}

/// The part of a problem the kernel engines share, validated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KernelSetup {
    /// The kernel with its parameters.
    pub kernel: KernelChoice,
    /// The initial distribution.
    pub init: Init,
    /// Total initial number per unit volume.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub n0: f64,
    /// The grid's layout.
    pub grid: GridSpec,
    /// When to write output.
    pub outputs: Outputs,
    /// The cloud of a physical run (absent for the dimensionless model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cloud: Option<crate::physical::Cloud>,
}

/// The d_f of the crossover kernel when none is given: the self-consistent
/// d_f of paper eq. 11 at its inertial limit α = ½, which it reaches at
/// large masses (max[2, 1/(1 − ½)] = 2).
pub fn crossover_default_df() -> f64 {
    smolsed_kernel::self_consistent_df(smolsed_kernel::INERTIAL_ALPHA)
}

impl KernelSetup {
    /// The kernel of the options: a user's, a built-in one, or with the
    /// crossover fall speed (given, or the cloud's) the crossover kernel.
    fn kernel(
        o: &RunOptions,
        name: &str,
        cloud: Option<&crate::physical::Cloud>,
    ) -> Result<KernelChoice> {
        if let Some(u) = &o.user_kernel {
            return Ok(KernelChoice::User(Box::new(u.clone())));
        }
        let alpha = o.alpha.unwrap_or(DEFAULT_ALPHA);
        if name != "diffsed" {
            if let Some(g) = ["fall_speed", "drag", "best_number"]
                .into_iter()
                .find(|g| o.given().contains(g))
            {
                return Err(invalid(
                    g,
                    format!("applies to the diffsed kernel only (kernel is {name})"),
                ));
            }
            if cloud.is_some() {
                return Err(usage(format!(
                    "the cloud options apply to the diffsed kernel only (kernel is {name})"
                )));
            }
            return Ok(KernelChoice::Builtin(BuiltinKernel::from_name(
                name, alpha, o.df,
            )?));
        }
        match crate::physical::fall_speed(o, cloud, alpha)? {
            smolsed_kernel::FallSpeed::Power { alpha } => Ok(KernelChoice::Builtin(
                BuiltinKernel::from_name(name, alpha, o.df)?,
            )),
            law => Ok(KernelChoice::Crossover(
                smolsed_kernel::CrossoverKernel::new(
                    law,
                    o.df.unwrap_or_else(crossover_default_df),
                )
                .map_err(|e| invalid("df", e.to_string()))?,
            )),
        }
    }

    /// Applies defaults to the shared options and checks them.
    pub fn resolve(o: &RunOptions, engine: Engine) -> Result<Self> {
        let kernel_name = Self::kernel_name(o)?;
        let cloud = crate::physical::Cloud::resolve(o, engine)?;
        if o.monomer.is_some() && cloud.is_none() {
            return Err(invalid(
                "monomer",
                format!(
                    "applies to the {} engine only with the cloud options (there it is the crystal)",
                    engine.name()
                ),
            ));
        }
        let kernel = Self::kernel(o, kernel_name, cloud.as_ref())?;
        let (init, n0) = Self::start(o, cloud.as_ref())?;
        Self::check_start(&init, &kernel)?;
        let bins_per_decade = o.bins_per_decade.unwrap_or(DEFAULT_BINS_PER_DECADE);
        let grid = GridSpec {
            exact_below: o
                .exact_below
                .unwrap_or_else(|| GridSpec::default_exact_below(bins_per_decade)),
            bins_per_decade,
            max_mass: o.max_mass,
        };
        grid.validate()?;
        if let Init::Points(points) = &init
            && let Some(&(m, _)) = points
                .iter()
                .find(|p| p.0 <= grid.exact_below as f64 && p.0.fract() != 0.0)
        {
            return Err(invalid(
                "init",
                format!(
                    "mass {m} lies where every whole mass 1..{} has its own bin: give whole masses there (or a grid with fewer exact masses, `exact_below`)",
                    grid.exact_below
                ),
            ));
        }
        let outputs = match cloud.as_ref().and_then(|c| c.output_times()) {
            Some(times) => {
                if let Some(g) = ["times", "s_values"]
                    .into_iter()
                    .find(|g| o.given().contains(g))
                {
                    return Err(invalid(
                        g,
                        "cannot be given with a duration (its outputs are every sixth of it)",
                    ));
                }
                Outputs::Times(times)
            }
            None => Self::outputs(o, kernel.builtin().copied(), &init, n0, &grid)?,
        };
        if let Some(cap) = grid.max_mass
            && cap < init.max_mass()
        {
            return Err(invalid(
                "max_mass",
                format!(
                    "{cap} is below the largest initial mass {}",
                    init.max_mass()
                ),
            ));
        }
        Ok(KernelSetup {
            kernel,
            init,
            n0,
            grid,
            outputs,
            cloud,
        })
    }

    /// The kernel's name: a built-in one, `diffsed` by default, or `user`
    /// for a user kernel; α and d_f belong to `diffsed` only.
    fn kernel_name(o: &RunOptions) -> Result<&str> {
        let name = match (&o.kernel, &o.user_kernel) {
            (Some(_), Some(_)) => {
                return Err(usage(
                    "give either a kernel name or a user kernel, not both",
                ));
            }
            (_, Some(_)) => "user",
            (name, None) => name.as_deref().unwrap_or("diffsed"),
        };
        if name != "diffsed" && (o.alpha.is_some() || o.df.is_some()) {
            return Err(usage(format!(
                "alpha and d_f apply to the diffsed kernel only (kernel is {name})"
            )));
        }
        Ok(name)
    }

    /// The start the options give and its number n0: a file (a table of
    /// masses, or a size spectrum in SI in a physical run), arrays, or a
    /// named start (in a physical run its mean or median may be a size,
    /// `exponential:300um`, which is that many monomer sizes: m ∝ D for the
    /// monomer habit's crystals); shared by every engine.
    pub(crate) fn start(
        o: &RunOptions,
        cloud: Option<&crate::physical::Cloud>,
    ) -> Result<(Init, f64)> {
        if o.init_file.is_some() && o.init_points.is_some() {
            return Err(usage("give a start as arrays or as a file, not both"));
        }
        let (from_file, from_spectrum) = match (&o.init_file, cloud) {
            (Some(path), None) => (Some(read_init_file(&path.0)?), None),
            (Some(path), Some(c)) => {
                let spectrum = crate::physical::read_spectrum_file(&path.0)?;
                (
                    None,
                    Some(crate::physical::spectrum_start(
                        &spectrum,
                        c,
                        &path.0,
                        "init_file",
                    )?),
                )
            }
            (None, Some(c)) => match &o.init_points {
                Some(points) => {
                    let spectrum = crate::physical::spectrum_arrays(points)?;
                    let place = std::path::Path::new("the arrays (D, dN/dD)");
                    (
                        None,
                        Some(crate::physical::spectrum_start(
                            &spectrum, c, place, "init",
                        )?),
                    )
                }
                None => (None, None),
            },
            (None, None) => (None, None),
        };
        Ok(
            match (from_spectrum, from_file.as_ref().or(o.init_points.as_ref())) {
                (Some(points), _) => Self::spectrum_points(o, points)?,
                (None, Some(points)) => Self::init_points(o, points, cloud.is_some())?,
                (None, None) => (
                    Self::init(o, cloud)?,
                    n0_in_range(finite_positive("n0", o.n0.unwrap_or(1.0))?)?,
                ),
            },
        )
    }

    /// The named initial condition; in a physical run a size given as a
    /// spectrum's mean or median is in units of the monomer's size.
    fn init(o: &RunOptions, cloud: Option<&crate::physical::Cloud>) -> Result<Init> {
        let size = cloud.map(|c| c.problem.crystal.max_dimension());
        Ok(match o.init.as_deref().unwrap_or("rods") {
            "rods" => Init::Rods,
            "monodisperse" => Init::Monodisperse,
            other => match crate::named_start::named_start_sized(other, size)? {
                Some(points) => Init::Points(points),
                None => {
                    return Err(usage(format!(
                        "unknown init '{other}' (expected rods, monodisperse, exponential:MEAN, gamma:SHAPE:MEAN or lognormal:MEDIAN:SIGMA)"
                    )));
                }
            },
        })
    }

    /// Refuses a start the kernel vanishes on (differential sedimentation
    /// of equal masses).
    fn check_start(init: &Init, kernel: &KernelChoice) -> Result<()> {
        if matches!(
            kernel,
            KernelChoice::Builtin(BuiltinKernel::Diffsed { .. }) | KernelChoice::Crossover(_)
        ) && *init == Init::Monodisperse
        {
            return Err(usage(
                "the diffsed kernel vanishes for equal masses: a monodisperse start never evolves (start from rods)",
            ));
        }
        Ok(())
    }

    /// The start of a physical run from a size-spectrum table: its points
    /// in the run's units (their total is n0 = 1 to rounding, the table's
    /// number being the number unit); no named start or n0 besides it.
    fn spectrum_points(o: &RunOptions, points: Vec<(f64, f64)>) -> Result<(Init, f64)> {
        if o.init.is_some() || o.n0.is_some() {
            return Err(usage(
                "a size-spectrum table (`init_file`, or arrays D, dN/dD) sets the initial condition and the number: no named init or n0 besides it",
            ));
        }
        let n0 = n0_in_range(finite_positive("n0", points.iter().map(|p| p.1).sum())?)?;
        let fractions = points.into_iter().map(|(m, n)| (m, n / n0)).collect();
        Ok((Init::Points(fractions), n0))
    }

    /// A start of point masses given as `(mass, number per unit volume)`:
    /// the masses at least 1 and increasing, the numbers finite and ≥ 0
    /// with a positive total, which is n0 (so it cannot be given as well);
    /// each point's fraction of it is its number over n0.
    fn init_points(o: &RunOptions, points: &[(f64, f64)], cloud: bool) -> Result<(Init, f64)> {
        if o.init.is_some() || o.n0.is_some() || cloud {
            return Err(usage(
                "a start given as masses and numbers sets the initial condition and n0 (their total): no named init, n0 or cloud start besides it",
            ));
        }
        if points.is_empty() {
            return Err(invalid("init", "needs at least one mass"));
        }
        for (k, &(m, n)) in points.iter().enumerate() {
            if !(m.is_finite() && m >= 1.0) {
                return Err(invalid(
                    "init",
                    format!("mass {m} (point {k}) must be finite and ≥ 1"),
                ));
            }
            if !(n.is_finite() && n >= 0.0) {
                return Err(invalid(
                    "init",
                    format!("number {n} at mass {m} must be finite and ≥ 0"),
                ));
            }
            if k > 0 && m <= points[k - 1].0 {
                return Err(invalid(
                    "init",
                    format!("masses must increase ({} then {m})", points[k - 1].0),
                ));
            }
        }
        let n0 = n0_in_range(finite_positive("n0", points.iter().map(|p| p.1).sum())?)?;
        let fractions = points.iter().map(|&(m, n)| (m, n / n0)).collect();
        Ok((Init::Points(fractions), n0))
    }

    /// The output times or s-values, checked against the kernel (the
    /// product kernel gels at t = 1/n0), the start (s ≥ its s0) and a capped
    /// grid (s below its largest mass).
    fn outputs(
        o: &RunOptions,
        kernel: Option<BuiltinKernel>,
        init: &Init,
        n0: f64,
        grid: &GridSpec,
    ) -> Result<Outputs> {
        match (o.times.clone(), o.s_values.clone()) {
            (Some(_), Some(_)) => Err(usage("give either output times or s-values, not both")),
            (Some(t), None) => {
                increasing("times", &t)?;
                if matches!(kernel, Some(BuiltinKernel::Product)) {
                    let gel = 1.0 / n0;
                    if let Some(&last) = t.last()
                        && last >= gel
                    {
                        return Err(usage(format!(
                            "the product kernel gels at t = 1/n0 = {gel}; times must stay below it (last is {last})"
                        )));
                    }
                }
                Ok(Outputs::Times(t))
            }
            (None, s) => {
                let s = s.unwrap_or_else(|| DEFAULT_S_VALUES.to_vec());
                increasing("s_values", &s)?;
                let s0 = init.s0();
                if s[0] < s0 {
                    return Err(usage(format!(
                        "s-value {} is below the initial s = M2/M1 = {s0:.6} of the {} start",
                        s[0],
                        if o.init_points.is_some() || o.init_file.is_some() {
                            "given"
                        } else {
                            o.init.as_deref().unwrap_or("rods")
                        }
                    )));
                }
                if let Some(cap) = grid.max_mass {
                    let last = *s.last().unwrap();
                    if last >= cap {
                        return Err(usage(format!(
                            "s-value {last} cannot be reached on a grid capped at the largest mass {cap} (s ≤ the largest mass)"
                        )));
                    }
                }
                Ok(Outputs::SValues(s))
            }
        }
    }

    /// Physics caveats that make numbers grid-dependent (the MC's: its
    /// particle count): with ν > 1 the
    /// mean-field equations gel instantly (Van Dongen & Ernst 1987).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if let KernelChoice::Builtin(k @ BuiltinKernel::Diffsed { alpha, df }) = self.kernel {
            // with s-values the run is refused instead (none can be reached)
            if (alpha - 1.0 / df).abs() <= 1e-12 * alpha
                && matches!(self.outputs, Outputs::Times(_))
            {
                w.push(format!(
                    "alpha = {alpha} and d_f = {df:.4} make a = alpha - 1/d_f = 0: every cluster falls at the same speed and the kernel vanishes, so nothing evolves"
                ));
            }
            let nu = k.nu();
            if nu > 1.0 {
                w.push(format!(
                    "nu = max(alpha + 1/d_f, 2/d_f) = {nu:.4} > 1 for alpha = {alpha}, d_f = {df:.4}: \
                     the mean-field equations gel instantly (Van Dongen 1987), results depend on the largest mass and are not converged"
                ));
            }
            if k.homogeneity() > 1.0 {
                w.push(format!(
                    "lambda = alpha + 1/d_f = {:.4} > 1: a gelling kernel",
                    k.homogeneity()
                ));
            }
        }
        w
    }
}

/// Why a diffsed kernel gels instantly (ν = max(α + 1/d_f, 2/d_f) > 1,
/// Van Dongen 1987), or `None`: the one rule every engine with a kernel
/// applies — both warn (stderr and run.json); an ODE run on a growing grid
/// is refused before it starts with a message naming the largest mass (it could
/// only chase its mass to ever larger clusters), and the Monte Carlo's
/// finite N plays that cap's role.
pub fn instant_gelation(kernel: &KernelChoice) -> Option<String> {
    let (alpha, df) = kernel.asymptotic_alpha_df()?;
    let nu = smolsed_analysis::theory::diffsed_exponents(alpha, df).nu;
    let of = if matches!(kernel, KernelChoice::Crossover(_)) {
        " (the crossover's inertial limit at large masses)"
    } else {
        ""
    };
    (nu > 1.0).then(|| {
        format!(
            "alpha = {alpha}{of}, d_f = {df:.4} give nu = max(alpha + 1/d_f, 2/d_f) = {nu:.4} > 1: the mean-field equations gel instantly (Van Dongen 1987)"
        )
    })
}

/// The range of total numbers n0 a run takes: the rates grow as n0² and
/// the moments as n0, so beyond 10^±150 they leave the range of a double
/// (the ODE's rates overflow from n0 ≈ 10¹⁵⁵, the Monte Carlo's times and
/// moments from 10³⁰⁶ and its rates underflow below 10⁻³⁰⁵, its tolerance
/// 10⁻¹² n0 below 10⁻³¹²); the equations are the same at any n0 up to the
/// time unit, so nothing is lost by the limit.
pub const N0_RANGE: (f64, f64) = (1e-150, 1e150);

/// `n0` if within [`N0_RANGE`], else a refusal naming it.
fn n0_in_range(n0: f64) -> Result<f64> {
    if n0 < N0_RANGE.0 || n0 > N0_RANGE.1 {
        return Err(invalid(
            "n0",
            format!(
                "= {n0:e} is outside [{:e}, {:e}]: the rates (∝ n0²) and moments would leave the floating-point range; the equations are the same at any n0 up to the time unit (n -> c n, t -> t / c), so an n0 near 1 gives the same run",
                N0_RANGE.0, N0_RANGE.1
            ),
        ));
    }
    Ok(n0)
}

/// A validated problem of the rate equations: every parameter after
/// defaults, what `run.json` records as `parameters`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OdeProblem {
    /// Kernel, start, grid and outputs.
    #[serde(flatten)]
    pub setup: KernelSetup,
    /// The birth-term scheme.
    pub scheme: Scheme,
    /// The integrator's settings.
    pub solver: SolverOptions,
}

impl OdeProblem {
    /// Applies defaults and checks every option.
    pub fn resolve(o: &RunOptions) -> Result<Self> {
        o.only(Engine::Ode)?;
        let setup = KernelSetup::resolve(o, Engine::Ode)?;
        let scheme = match o.scheme.as_deref().unwrap_or("galerkin") {
            "galerkin" | "dg" => Scheme::Galerkin,
            "fixed-pivot" | "fp" => Scheme::FixedPivot,
            other => {
                return Err(usage(format!(
                    "unknown scheme '{other}' (expected galerkin or fixed-pivot)"
                )));
            }
        };
        let mut solver = SolverOptions::defaults(setup.n0);
        solver.method = match &o.method {
            Some(m) => Method::from_name(m).map_err(|e| usage(e.to_string()))?,
            // measured (validation/README.md): the explicit method is fastest
            // with the Galerkin scheme; fixed pivot's heavy tail pushes the
            // grid far out, where the top bins make the system stiff
            None if scheme == Scheme::FixedPivot => Method::Rodas4,
            None => Method::Dopri54,
        };
        if let Some(name) = &o.discrete_sums {
            solver.sums =
                SumMethod::from_name(name).map_err(|e| invalid("discrete_sums", e.to_string()))?;
        }
        if let Some(r) = o.rtol {
            solver.rtol = r;
        }
        if let Some(a) = o.atol {
            solver.atol = a;
        }
        solver.validate().map_err(|e| {
            let message = e.to_string();
            let param = if message.starts_with("rtol") {
                "rtol"
            } else {
                "atol"
            };
            crate::StudyError::InvalidParameter { param, message }
        })?;
        if solver.atol > MAX_ATOL_PER_N0 * setup.n0 {
            return Err(invalid(
                "atol",
                format!(
                    "= {} is comparable to the counts (the start has n0 = {} per unit volume): the solver would control no digit of them; give atol at most {:e} × n0 (the default is {:e} × n0)",
                    solver.atol,
                    setup.n0,
                    MAX_ATOL_PER_N0,
                    SolverOptions::defaults(1.0).atol
                ),
            ));
        }
        solver.negative_tolerance = solver.negative_tolerance.max(10.0 * solver.atol);
        Ok(OdeProblem {
            setup,
            scheme,
            solver,
        })
    }

    /// Warnings of a grid or tolerance far outside what the report card
    /// validates (the physics caveats of [`KernelSetup::warnings`] aside),
    /// each with the measured error of the nearest validated case.
    pub fn accuracy_warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let b = self.setup.grid.bins_per_decade;
        let exact_grid = self
            .setup
            .grid
            .max_mass
            .is_some_and(|m| m <= self.setup.grid.exact_below as f64);
        if b < VALIDATED_GRID.bins_per_decade && !exact_grid {
            let v = VALIDATED_GRID;
            w.push(format!(
                "{b} bins per decade is below the coarsest grid the report card validates: at {} per decade the diffsed kernel (alpha = 0.55) reaches s = 10^4 at a time {:+.2}% and with M0 {:+.1}% off the converged grid; a coarser grid is further off (`bins_per_decade`)",
                v.bins_per_decade,
                100.0 * v.t_error,
                100.0 * v.m0_error
            ));
        }
        let atol = self.solver.atol / self.setup.n0;
        if atol > VALIDATED_ATOL_PER_N0 * 1e3 {
            w.push(format!(
                "atol = {:e} × n0 is far above the tolerances the report card validates ({:e} × n0): counts below it are not controlled, and the small-x end of phi with them (`atol`)",
                atol, VALIDATED_ATOL_PER_N0
            ));
        }
        w
    }
}

/// A validated Monte Carlo ensemble: every parameter after defaults, what
/// `run.json` records as `parameters`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McProblem {
    /// Kernel, start, grid for the binned output, outputs.
    #[serde(flatten)]
    pub setup: KernelSetup,
    /// Initial clusters per run, N.
    pub particles: usize,
    /// Independent runs.
    pub runs: usize,
    /// Seed of run 0 (run r: advanced by r jumps).
    pub seed: u64,
    /// A run stops below this many clusters ([`MIN_CLUSTERS`]).
    pub min_clusters: usize,
    /// The volume of a run, V = N/n0.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    pub volume: f64,
}

impl McProblem {
    /// Applies defaults and checks every option.
    pub fn resolve(o: &RunOptions) -> Result<Self> {
        o.only(Engine::Mc)?;
        let setup = KernelSetup::resolve(o, Engine::Mc)?;
        if let Some(&(m, _)) = setup.init.components().iter().find(|c| c.0.fract() != 0.0) {
            return Err(invalid(
                "init",
                format!("mass {m} is not whole: the Monte Carlo's clusters have integer masses"),
            ));
        }
        let particles = count(
            "particles",
            o.particles,
            DEFAULT_PARTICLES,
            2,
            MAX_PARTICLES,
        )?;
        let runs = count("runs", o.runs, DEFAULT_MC_RUNS, 1, MAX_RUNS)?;
        let p = McProblem {
            volume: particles as f64 / setup.n0,
            setup,
            particles,
            runs,
            seed: o.seed.unwrap_or(DEFAULT_SEED),
            min_clusters: MIN_CLUSTERS,
        };
        let total_mass = p.total_mass();
        if let Outputs::SValues(s) = &p.setup.outputs {
            let last = *s.last().unwrap();
            if last >= total_mass {
                return Err(usage(format!(
                    "s-value {last} cannot be reached with {particles} particles: s cannot exceed the total mass {total_mass}"
                )));
            }
        }
        Ok(p)
    }

    /// The initial masses and their number fractions.
    pub fn components(&self) -> Vec<(u64, f64)> {
        self.setup
            .init
            .components()
            .iter()
            .map(|&(m, f)| (m as u64, f))
            .collect()
    }

    /// The kernel's caveats, and for an instantly gelling kernel (ν > 1)
    /// what stands in for the ODE's `--max-mass`: the total mass of a run,
    /// so the results depend on N.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = self.setup.warnings();
        if instant_gelation(&self.setup.kernel).is_some() {
            w.push(format!(
                "in the Monte Carlo the largest mass is the total mass of a run, {} (N = {}): it plays the role of the ODE's largest mass `max_mass`, and the results depend on N",
                self.total_mass(),
                self.particles
            ));
        }
        w
    }

    /// Total mass of one run, N × the mean initial mass.
    pub fn total_mass(&self) -> f64 {
        let mean_mass: f64 = self.components().iter().map(|&(m, f)| m as f64 * f).sum();
        self.particles as f64 * mean_mass
    }
}

/// A validated particle ensemble: everything that determines its results,
/// what `run.json` records as `parameters` (with the quantities that follow
/// from these: n0, the volume, the binning grid, the monomer's mass unit).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "ParticleRecord", from = "ParticleRecord")]
pub struct ParticleProblem {
    /// Fall-speed exponent α (v = m^α / R_g, paper eq. 4).
    pub alpha: f64,
    /// Primary particles per run.
    pub monomers: usize,
    /// Rods or rosettes.
    pub monomer: Monomer,
    /// Outputs at these s = M2/M1 (monomer units).
    pub s_values: Vec<f64>,
    /// Independent runs.
    pub runs: usize,
    /// Seed of run 0; run r uses its stream advanced by r jumps.
    pub seed: u64,
    /// The crossover fall speed, in place of the power law of α (X₁ per
    /// monomer mass unit on a drag curve); `None` for the power law.
    pub crossover: Option<smolsed_kernel::FallSpeed>,
    /// The cloud of a physical run (absent for the dimensionless model).
    pub cloud: Option<Box<crate::physical::Cloud>>,
    /// A start of primaries of whole monomer masses k (a rod of length k,
    /// a rosette of arm length k) with their number fractions, in place of
    /// the 1:2 mixture: a named spectrum, a table or a size spectrum in SI
    /// made whole masses as for the mean field (`None`: the 1:2 mixture).
    pub start: Option<Vec<(u64, f64)>>,
    /// Number density of the primaries: 1, or a start's total number
    /// (a table or arrays of numbers per unit volume), as the mean field's
    /// n0; the volume of a run is `monomers / n0`.
    pub n0: f64,
}

/// The particle simulation's `kernel` entry in `run.json`: no kernel, its α.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct ParticleKernel {
    /// Always `particles`.
    name: String,
    /// Fall-speed exponent α.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    alpha: f64,
}

/// What `run.json` writes of a [`ParticleProblem`]: its fields and the
/// quantities that follow from them, so that a reader need not know the rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct ParticleRecord {
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    alpha: f64,
    monomers: usize,
    monomer: Monomer,
    s_values: Vec<f64>,
    runs: usize,
    seed: u64,
    /// Number density (1).
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    n0: f64,
    /// Volume of a run, monomers / n0.
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    volume: f64,
    /// The grid the distribution is binned on.
    grid: GridSpec,
    /// No kernel: the simulation's α.
    kernel: ParticleKernel,
    /// Rod length per monomer mass unit (1 rods, 3 rosettes).
    #[serde(deserialize_with = "crate::run_dir::nan_if_null")]
    mass_unit: f64,
    /// What `mass_unit` means for the files.
    mass_unit_is: String,
    /// The crossover fall speed (absent for the power law).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fall_speed: Option<smolsed_kernel::FallSpeed>,
    /// The cloud of a physical run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cloud: Option<Box<crate::physical::Cloud>>,
    /// The start's whole monomer masses and number fractions (absent for
    /// the 1:2 mixture).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start: Option<Vec<(u64, f64)>>,
}

impl From<ParticleProblem> for ParticleRecord {
    fn from(p: ParticleProblem) -> Self {
        ParticleRecord {
            n0: p.n0,
            volume: p.volume(),
            grid: p.grid(),
            kernel: ParticleKernel {
                name: "particles".into(),
                alpha: p.alpha,
            },
            mass_unit: p.mass_unit(),
            mass_unit_is: MASS_UNIT_IS.into(),
            alpha: p.alpha,
            monomers: p.monomers,
            monomer: p.monomer,
            s_values: p.s_values,
            runs: p.runs,
            seed: p.seed,
            fall_speed: p.crossover,
            cloud: p.cloud,
            start: p.start,
        }
    }
}

impl From<ParticleRecord> for ParticleProblem {
    fn from(r: ParticleRecord) -> Self {
        ParticleProblem {
            alpha: r.alpha,
            monomers: r.monomers,
            monomer: r.monomer,
            s_values: r.s_values,
            runs: r.runs,
            seed: r.seed,
            crossover: r.fall_speed,
            cloud: r.cloud,
            start: r.start,
            // run.json records n0 (1 before starts had their own)
            n0: if r.n0.is_finite() && r.n0 > 0.0 {
                r.n0
            } else {
                1.0
            },
        }
    }
}

/// A particle start's whole masses (monomer units) and number fractions.
type Components = Vec<(u64, f64)>;

/// What the particle runs' `mass_unit` means for their files.
const MASS_UNIT_IS: &str = "the rod length per monomer mass unit: moments.csv, distribution.csv and the s-values count mass in monomer units (a rosette of arm length L has mass L), clusters.csv, projections.csv and samples.csv in rod length";

impl ParticleProblem {
    /// Applies defaults and checks every option.
    pub fn resolve(o: &RunOptions) -> Result<Self> {
        o.only(Engine::Particles)?;
        let alpha = o.alpha.unwrap_or(DEFAULT_ALPHA);
        if !(alpha.is_finite() && (0.0..=1.0).contains(&alpha)) {
            return Err(invalid(
                "alpha",
                format!("must be a finite number in [0, 1], got {alpha}"),
            ));
        }
        let monomers = count("monomers", o.monomers, DEFAULT_MONOMERS, 2, MAX_PARTICLES)?;
        let runs = count("runs", o.runs, DEFAULT_PARTICLE_RUNS, 1, MAX_RUNS)?;
        let monomer = match o.monomer.as_deref().unwrap_or("rods") {
            "rods" => Monomer::Rods,
            "rosettes" => Monomer::Rosettes,
            "mixed" => Monomer::Mixed,
            other => {
                return Err(usage(format!(
                    "unknown monomer '{other}' (expected rods, rosettes or mixed)"
                )));
            }
        };
        let s_values = o
            .s_values
            .clone()
            .unwrap_or_else(|| DEFAULT_PARTICLE_S_VALUES.to_vec());
        increasing("s_values", &s_values)?;
        let cloud = crate::physical::Cloud::resolve(o, Engine::Particles)?.map(Box::new);
        // the law's kind; the kernels' power law takes α in (0, 1], the
        // simulation also α = 0 (v = 1/R_g), checked above
        let checked = if alpha == 0.0 { 1.0 } else { alpha };
        let law = crate::physical::fall_speed(o, cloud.as_deref(), checked)?;
        let crossover = matches!(law, smolsed_kernel::FallSpeed::Crossover { .. }).then_some(law);
        let (start, n0) = Self::start(o, cloud.as_deref(), monomer)?;
        let plan = ParticleProblem {
            alpha: if crossover.is_some() { f64::NAN } else { alpha },
            monomers,
            monomer,
            s_values,
            runs,
            seed: o.seed.unwrap_or(DEFAULT_SEED),
            crossover,
            cloud,
            start,
            n0,
        };
        let total_mass = plan.total_mass();
        let s0 = plan.s0();
        if plan.s_values[0] < s0 {
            return Err(usage(format!(
                "s-value {} is below the initial s = M2/M1 = {s0:.4} of the {} start",
                plan.s_values[0],
                if plan.start.is_some() {
                    "given"
                } else {
                    "rods"
                }
            )));
        }
        let last = *plan.s_values.last().unwrap();
        // a run needs clusters left to average over: at least ~30 at the last s
        if last * 30.0 > total_mass {
            return Err(usage(format!(
                "{monomers} monomers are too few to reach s = {last}: the total mass {total_mass} would leave fewer than 30 clusters"
            )));
        }
        plan.check_motion()?;
        Ok(plan)
    }

    /// The start of the options beside the 1:2 mixture (`init`,
    /// `init_file`, `init_points`: the mean field's starts, whole masses
    /// only), `None` for the mixture (`rods`, the default).
    fn start(
        o: &RunOptions,
        cloud: Option<&crate::physical::Cloud>,
        monomer: Monomer,
    ) -> Result<(Option<Components>, f64)> {
        let (init, n0) = KernelSetup::start(o, cloud)?;
        if init == Init::Rods {
            return Ok((None, 1.0));
        }
        // the option the start came from, for messages
        let param = if o.init_file.is_some() {
            "init_file"
        } else {
            "init"
        };
        if monomer == Monomer::Mixed {
            return Err(invalid(
                param,
                "a start other than rods needs one kind of primary (rods or rosettes), not the mixed monomer",
            ));
        }
        let mut whole = Vec::with_capacity(init.components().len());
        for &(m, f) in init.components() {
            if m.fract() != 0.0 || m > u32::MAX as f64 {
                return Err(invalid(
                    param,
                    format!(
                        "mass {m}: the particle simulation starts from whole monomer masses (a rod of k monomer lengths, a rosette of arm k)"
                    ),
                ));
            }
            whole.push((m as u64, f));
        }
        Ok((Some(whole), n0))
    }

    /// The start's whole masses (monomer units) and how many primaries
    /// each gets ([`smolsed_mc::initial_counts`]: each within one of its
    /// share, `monomers` in all); the 1:2 mixture's for no start.
    pub fn initial_counts(&self) -> Vec<(u64, usize)> {
        match &self.start {
            Some(c) => c
                .iter()
                .map(|p| p.0)
                .zip(smolsed_mc::initial_counts(c, self.monomers))
                .collect(),
            None => vec![(1, self.monomers.div_ceil(2)), (2, self.monomers / 2)],
        }
    }

    /// The primaries' masses (monomer units), in the order the simulation
    /// makes them: the start's components counted by the Monte Carlo's
    /// rounding ([`smolsed_mc::initial_masses`]: each within one primary of
    /// its share, `monomers` in all), or the 1:2 mixture alternating
    /// (mass 1 for even k, 2 for odd).
    pub fn initial_masses(&self) -> Vec<u64> {
        match &self.start {
            Some(c) => smolsed_mc::initial_masses(c, self.monomers),
            None => (0..self.monomers).map(|k| 1 + (k % 2) as u64).collect(),
        }
    }

    /// Initial s = M2/M1 (monomer units): 5/3 for the 1:2 mixture.
    pub fn s0(&self) -> f64 {
        match &self.start {
            None => 5.0 / 3.0,
            Some(_) => {
                let (m1, m2) = self
                    .initial_counts()
                    .iter()
                    .fold((0.0, 0.0), |(a, b), &(m, c)| {
                        let (m, c) = (m as f64, c as f64);
                        (a + c * m, b + c * m * m)
                    });
                m2 / m1
            }
        }
    }

    /// Refuses a start whose primaries all fall at one speed (no close
    /// approach could happen): rods of any length at α = 1, one mass only,
    /// as the simulation's own check would find once its system is made.
    fn check_motion(&self) -> Result<()> {
        let fall = self.engine_fall_speed();
        let (a, b) = match &self.start {
            None => {
                let speed = |k: usize| {
                    let (c, mass) = self.monomer.primary(k);
                    fall.speed(mass, c.rg)
                };
                (speed(0), speed(1))
            }
            Some(_) => {
                let speed = |m: u64| {
                    let c = self.monomer.cluster(m as f64);
                    fall.speed(c.rods().len() as f64 * m as f64, c.rg)
                };
                // the masses that get a primary (a component may round to none)
                self.initial_counts()
                    .iter()
                    .filter(|p| p.1 > 0)
                    .map(|&(m, _)| speed(m))
                    .fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)))
            }
        };
        if (a - b).abs() <= 1e-12 * a.max(b) {
            return Err(usage(
                smolsed_particles::ParticleError::NoRelativeMotion { speed: a }.to_string(),
            ));
        }
        Ok(())
    }

    /// The simulation's fall speed: the power law of α, or the crossover
    /// with X₁ per rod length (the simulation's mass is rod length, X₁ is
    /// per monomer mass unit).
    pub fn engine_fall_speed(&self) -> smolsed_particles::FallSpeed {
        match self.crossover {
            Some(smolsed_kernel::FallSpeed::Crossover { best_number, drag }) => {
                smolsed_particles::FallSpeed::Crossover {
                    best_number: best_number / self.mass_unit(),
                    drag,
                }
            }
            _ => smolsed_particles::FallSpeed::power_law(self.alpha),
        }
    }

    /// The law of the fall speed in monomer mass units: the crossover, or
    /// the power law of α.
    pub fn law(&self) -> smolsed_kernel::FallSpeed {
        self.crossover
            .unwrap_or(smolsed_kernel::FallSpeed::Power { alpha: self.alpha })
    }

    /// The mass of the monomers' mass unit, in rod length: 1 for rods, 3 for
    /// rosettes (three arms of length L make a rosette of mass L). Moments,
    /// distributions and s-values count mass in this unit, so that rods and
    /// rosettes start from the same 1:2 mixture, s0 = 5/3, and rosette
    /// masses fill the integer bins instead of every third one.
    pub fn mass_unit(&self) -> f64 {
        if self.monomer == Monomer::Rosettes {
            3.0
        } else {
            1.0
        }
    }

    /// The volume of a run, monomers / n0 (n0 = 1 but for a start of
    /// numbers per unit volume): counts per unit volume are counts over it.
    pub fn volume(&self) -> f64 {
        self.monomers as f64 / self.n0
    }

    /// Total mass in monomer units: half the monomers of mass 1, half of
    /// 2, or the sum of the start's masses.
    pub fn total_mass(&self) -> f64 {
        match &self.start {
            None => 1.5 * self.monomers as f64,
            Some(_) => self
                .initial_counts()
                .iter()
                .map(|&(m, c)| m as f64 * c as f64)
                .sum(),
        }
    }

    /// The grid the distribution is binned on: the default hybrid grid.
    pub fn grid(&self) -> GridSpec {
        GridSpec {
            exact_below: 16,
            bins_per_decade: DEFAULT_BINS_PER_DECADE,
            max_mass: None,
        }
    }
}

/// A TOML config file: the run options (kebab-case keys, an unknown key is
/// an error) and, beside them, the output directory, `force`, and the
/// particle runs' `checkpoint-every` and `time-limit` (seconds).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConfigFile {
    /// The run options.
    pub options: RunOptions,
    /// `out`.
    pub out: Option<std::path::PathBuf>,
    /// `force`.
    pub force: bool,
    /// `checkpoint-every`.
    pub checkpoint_every: Option<f64>,
    /// `time-limit`.
    pub time_limit: Option<f64>,
}

impl ConfigFile {
    /// Reads and checks a config file; every failure is a usage error naming
    /// the file (and the key).
    pub fn read(path: &std::path::Path) -> Result<Self> {
        let mut table: toml::Table = crate::run_dir::read_config(path)?;
        let bad = |key: &str, e: &str| {
            usage(format!(
                "malformed config file {}: {key}: {e}",
                path.display()
            ))
        };
        let mut file = ConfigFile::default();
        if let Some(v) = table.remove("out") {
            file.out = Some(std::path::PathBuf::from(
                v.as_str().ok_or_else(|| bad("out", "expected a string"))?,
            ));
        }
        if let Some(v) = table.remove("force") {
            file.force = v
                .as_bool()
                .ok_or_else(|| bad("force", "expected true or false"))?;
        }
        for (key, slot) in [
            ("checkpoint-every", &mut file.checkpoint_every),
            ("time-limit", &mut file.time_limit),
        ] {
            if let Some(v) = table.remove(key) {
                *slot = Some(
                    v.as_float()
                        .or_else(|| v.as_integer().map(|i| i as f64))
                        .ok_or_else(|| bad(key, "expected a number"))?,
                );
            }
        }
        file.options = RunOptions::from_config(&table, &[]).map_err(|e| match e {
            crate::StudyError::UnknownOption(key) => usage(format!(
                "malformed config file {}: unknown field `{key}`",
                path.display()
            )),
            crate::StudyError::InvalidType { message, .. } => usage(format!(
                "malformed config file {}: {message}",
                path.display()
            )),
            e => e,
        })?;
        Ok(file)
    }
}

/// The start of an `init_file`: rows `m,n` (a number per unit volume at each
/// mass), or `m_lo,m_hi,n` (the number of each mass bin [m_lo, m_hi),
/// shared equally by its whole masses ≥ 1). A bin without a whole mass,
/// edges that do not increase or a value that is not a number is refused
/// naming the data line; the masses and numbers are checked as any start.
pub fn read_init_file(path: &std::path::Path) -> Result<Vec<(f64, f64)>> {
    let csv = crate::run_dir::Csv::read(path)?;
    // a size spectrum in SI (`D [um],dNdD [...]`, `m [kg],n [...]`) is for
    // a physical run: say so rather than name a missing column
    let spectrum = (!csv.has("n") && (csv.has_prefix("D [") || csv.has_prefix("dNdD")))
        || (!csv.has("m") && !csv.has("m_lo") && csv.has_prefix("m ["));
    if spectrum {
        return Err(invalid(
            "init_file",
            format!(
                "{} is a size spectrum in SI (units in its header): it is the start of a physical run, which needs the cloud options (--temperature, --pressure, --monomer-length, …); a dimensionless start has columns m,n or m_lo,m_hi,n",
                path.display()
            ),
        ));
    }
    let n = csv.f64("n")?;
    let bad = |row: usize, what: String| {
        invalid(
            "init_file",
            format!("{} data line {}: {what}", path.display(), row + 1),
        )
    };
    if csv.has("m") {
        let m = csv.f64("m")?;
        return Ok(m.into_iter().zip(n).collect());
    }
    let (lo, hi) = (csv.f64("m_lo")?, csv.f64("m_hi")?);
    let bins: Vec<(f64, f64, f64)> = (0..n.len()).map(|r| (lo[r], hi[r], n[r])).collect();
    points_of_bins(&bins).map_err(|(row, why)| bad(row, why))
}

/// Numbers per unit volume in mass bins `(lo, hi, n)`, each shared equally
/// by the whole masses ≥ 1 of [lo, hi), as point masses; a bin whose edges
/// do not increase or that holds no whole mass is the error `(its index,
/// why)`.
pub fn points_of_bins(
    bins: &[(f64, f64, f64)],
) -> std::result::Result<Vec<(f64, f64)>, (usize, String)> {
    let mut points = Vec::new();
    for (k, &(lo, hi, count)) in bins.iter().enumerate() {
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err((k, format!("its edges [{lo}, {hi}) do not increase")));
        }
        let first = lo.ceil().max(1.0);
        let masses: Vec<f64> = (0..)
            .map(|j| first + j as f64)
            .take_while(|&m| m < hi)
            .collect();
        if masses.is_empty() {
            return Err((k, format!("the bin [{lo}, {hi}) holds no whole mass ≥ 1")));
        }
        let each = count / masses.len() as f64;
        points.extend(masses.into_iter().map(|m| (m, each)));
    }
    Ok(points)
}
