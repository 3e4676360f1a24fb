//! `run.json`: the typed metadata of a run directory, one shape per engine.
//!
//! The file holds a common head (`program`, `version`, `format_version`,
//! `engine`, `command_line`) and the engine's own entries: every parameter
//! after defaults (`parameters`), the kernel's exponents, work counters,
//! why the run ended and its diagnostics. It is written with every object's
//! keys sorted, so its bytes do not depend on the order of the fields here.

use serde::{Deserialize, Serialize};
use smolsed_kernel::BuiltinKernel;
use smolsed_ode::{Scheme, Stats};

/// The version of the `run.json` layout this library writes; readers
/// accept files without it as version 0.
pub const FORMAT_VERSION: u32 = 2;

/// `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMeta {
    /// Always `smolsed`.
    pub program: String,
    /// The program version that wrote the run.
    pub version: String,
    /// The layout version of this file ([`FORMAT_VERSION`]).
    #[serde(default)]
    pub format_version: u32,
    /// How the run was asked for (the command line, or a front end's
    /// equivalent).
    pub command_line: Vec<String>,
    /// The size and digest of every table the run wrote beside this file
    /// (empty for a run in memory, or written before they were recorded):
    /// a reader refuses a file that is not the one recorded.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub files: std::collections::BTreeMap<String, super::FileDigest>,
    /// The engine's own entries, tagged by `engine`.
    #[serde(flatten)]
    pub engine: EngineMeta,
}

/// The engine-specific part of `run.json`.
// one value per run, read and written once: the size of the largest variant costs nothing
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "engine", rename_all = "lowercase")]
pub enum EngineMeta {
    /// The rate equations.
    Ode(OdeMeta),
    /// The Marcus–Lushnikov Monte Carlo.
    Mc(McMeta),
    /// The rod-cluster simulation.
    Particles(ParticleMeta),
}

/// The kernel of a kernel engine (ODE, MC): a built-in one, recorded in
/// `run.json` by its parameters, or a user's (a Python callable), recorded by
/// its description. A built-in kernel serialises exactly as
/// [`BuiltinKernel`] does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum KernelChoice {
    /// One of the built-in kernels.
    Builtin(BuiltinKernel),
    /// The differential-sedimentation kernel with the crossover fall speed
    /// (`{"name": "crossover", "best_number", "drag", "df"}`): not
    /// homogeneous, so the pair tables are built in full.
    Crossover(smolsed_kernel::CrossoverKernel),
    /// A kernel the user supplied (boxed: it is rare and large).
    User(Box<UserKernel>),
}

impl KernelChoice {
    /// The built-in kernel, if it is one.
    pub fn builtin(&self) -> Option<&BuiltinKernel> {
        match self {
            KernelChoice::Builtin(k) => Some(k),
            _ => None,
        }
    }

    /// The fractal dimension of a differential-sedimentation kernel.
    pub fn df(&self) -> Option<f64> {
        match self {
            KernelChoice::Builtin(BuiltinKernel::Diffsed { df, .. }) => Some(*df),
            KernelChoice::Crossover(k) => Some(k.df()),
            _ => None,
        }
    }

    /// The exponents (α, d_f) whose mean-field theory (paper eqs. 8–11)
    /// applies at large masses: the diffsed kernel's own, or for the
    /// crossover the inertial limit α = ½ that it reaches as Re grows.
    pub fn asymptotic_alpha_df(&self) -> Option<(f64, f64)> {
        match self {
            KernelChoice::Builtin(BuiltinKernel::Diffsed { alpha, df }) => Some((*alpha, *df)),
            KernelChoice::Crossover(k) => Some((smolsed_kernel::INERTIAL_ALPHA, k.df())),
            _ => None,
        }
    }

    /// The kernel to evaluate. A user kernel read back from `run.json` has
    /// no implementation and cannot be re-run.
    pub fn implementation(&self) -> crate::Result<std::sync::Arc<dyn smolsed_kernel::Kernel>> {
        match self {
            KernelChoice::Builtin(k) => Ok(std::sync::Arc::new(*k)),
            KernelChoice::Crossover(k) => Ok(std::sync::Arc::new(*k)),
            KernelChoice::User(u) => u.kernel.clone().ok_or_else(|| {
                crate::usage(format!(
                    "the user kernel '{}' was read from a file and cannot be evaluated",
                    u.description
                ))
            }),
        }
    }

    /// Its name in `run.json`: `diffsed`, `constant`, `sum`, `product` or `user`.
    pub fn name(&self) -> &str {
        use smolsed_kernel::Kernel;
        match self {
            KernelChoice::Builtin(k) => k.name(),
            KernelChoice::Crossover(_) => "crossover",
            KernelChoice::User(_) => "user",
        }
    }
}

/// A user's kernel: its description in `run.json` (`name` is always
/// `user`) and, in memory, the kernel itself.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct UserKernel {
    /// Always `user`: tells a user kernel from the built-in ones in `run.json`.
    pub name: String,
    /// What the user gave (a Python callable's `repr`).
    pub description: String,
    /// The kernel; `None` once read back from a file.
    #[serde(skip)]
    pub kernel: Option<std::sync::Arc<dyn smolsed_kernel::Kernel>>,
}

impl UserKernel {
    /// A user kernel described by `description`.
    pub fn new(
        description: impl Into<String>,
        kernel: std::sync::Arc<dyn smolsed_kernel::Kernel>,
    ) -> Self {
        UserKernel {
            name: "user".into(),
            description: description.into(),
            kernel: Some(kernel),
        }
    }
}

impl PartialEq for UserKernel {
    /// Two user kernels are the same when they are described the same.
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name && self.description == other.description
    }
}

/// The kernel's name and exponents λ (homogeneity) and ν (paper eq. 10).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KernelInfo {
    /// `diffsed`, `constant`, `sum` or `product`.
    pub name: String,
    /// λ: K(ci, cj) = c^λ K(i, j).
    #[serde(deserialize_with = "super::nan_if_null")]
    pub lambda: f64,
    /// ν of K(i, j) ~ i^μ j^ν for 1 ≪ i ≪ j.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub nu: f64,
}

impl KernelInfo {
    /// The exponents of a built-in kernel; a user kernel's are unknown
    /// (NaN, `null` in `run.json`).
    pub fn of(k: &KernelChoice) -> Self {
        match k {
            KernelChoice::Builtin(k) => KernelInfo {
                name: smolsed_kernel::Kernel::name(k).to_string(),
                lambda: k.homogeneity(),
                nu: k.nu(),
            },
            KernelChoice::Crossover(k) => KernelInfo {
                name: "crossover".into(),
                // not homogeneous; ν of its inertial limit at large masses
                lambda: f64::NAN,
                nu: smolsed_analysis::theory::diffsed_exponents(
                    smolsed_kernel::INERTIAL_ALPHA,
                    k.df(),
                )
                .nu,
            },
            KernelChoice::User(_) => KernelInfo {
                name: "user".into(),
                lambda: f64::NAN,
                nu: f64::NAN,
            },
        }
    }
}

/// The grid a run ended on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridInfo {
    /// K: integer masses with a bin each.
    pub exact_below: u64,
    /// Geometric bins per decade above K.
    pub bins_per_decade: u64,
    /// The cap, if any.
    pub max_mass: Option<f64>,
    /// Whether the grid reached its cap.
    pub capped: bool,
    /// Bins at the end.
    pub final_bins: usize,
    /// Top edge at the end.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub top: f64,
    /// Length of the state vector.
    pub unknowns: usize,
    /// Cell pairs of the pair tables the right-hand side visits (0 with the
    /// fully discrete sums).
    pub cell_pairs: usize,
    /// Mass pairs `i ≤ j`, `i + j ≤ N`, of the fully discrete gains (0 with
    /// the tables; absent in older runs).
    #[serde(default)]
    pub mass_pairs: usize,
}

/// The integrator used and its work counters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverInfo {
    /// `dopri54` or `rodas4`.
    pub method: String,
    /// The birth-term scheme.
    pub scheme: Scheme,
    /// Relative tolerance.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub rtol: f64,
    /// Absolute tolerance.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub atol: f64,
    /// How the collision sums were evaluated: `tables`, `direct` or `fft`
    /// (absent in older runs, which all used the tables).
    #[serde(default)]
    pub sums: Option<String>,
    /// Steps, rejections, RHS and Jacobian evaluations, wall times, gains
    /// the fft sums recomputed directly.
    pub stats: Stats,
}

/// Conservation diagnostics of an ODE run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Conservation {
    /// Counts of `distribution.csv` that were round-off negatives, written as 0.
    #[serde(default)]
    pub clipped_counts: usize,
    /// The most negative of them (number per unit volume; 0 if none).
    #[serde(default, deserialize_with = "super::nan_if_null")]
    pub most_negative_count: f64,
    /// The most negative mass past the top before it was written as 0.
    #[serde(default, deserialize_with = "super::nan_if_null")]
    pub most_negative_lost_mass: f64,
    /// Largest |M1 + mass past the top − M1(0)| / M1(0) seen.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub max_relative_mass_drift: f64,
    /// Mass per unit volume formed past the grid's top, at the end.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub mass_past_top: f64,
    /// Number per unit volume formed past the top.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub number_past_top: f64,
    /// mass_past_top / M1(0).
    #[serde(deserialize_with = "super::nan_if_null")]
    pub mass_past_top_fraction: f64,
}

/// `run.json` of an ODE run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OdeMeta {
    /// Every parameter after defaults.
    pub parameters: crate::problem::OdeProblem,
    /// The kernel's exponents.
    pub kernel: KernelInfo,
    /// The final grid.
    pub grid: GridInfo,
    /// The integrator and its counters.
    pub solver: SolverInfo,
    /// Why the run ended.
    pub stop_reason: smolsed_ode::StopReason,
    /// Outputs written.
    pub outputs: usize,
    /// Conservation diagnostics.
    pub conservation: Conservation,
    /// Physics caveats (instant gelation, …).
    pub warnings: Vec<String>,
    /// A physical run's factors from the model's units to SI (t × `time_s`
    /// in s, m × `mass_kg` in kg, lengths × `length_m` in m, counts per
    /// unit volume × `number_per_m3` in m⁻³, speeds × `speed_m_per_s` in
    /// m s⁻¹; `best_number` the X₁ of the unit of mass).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<smolsed_cloud::Units>,
}

/// Work counters of an ensemble of Monte Carlo runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McCounters {
    /// Coagulation events, summed over runs.
    pub events: u64,
    /// Proposed pairs.
    pub proposals: u64,
    /// events / proposals.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub acceptance_ratio: f64,
    /// Wall time of the ensemble.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub wall_seconds: f64,
    /// events / wall_seconds.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub events_per_second: f64,
}

/// `run.json` of a Monte Carlo ensemble.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McMeta {
    /// Every parameter after defaults.
    pub parameters: crate::problem::McProblem,
    /// The kernel's exponents.
    pub kernel: KernelInfo,
    /// Work counters.
    pub counters: McCounters,
    /// Why the runs ended.
    pub stop_reason: smolsed_mc::StopReason,
    /// Outputs written (reached by every run).
    pub outputs: usize,
    /// Why fewer outputs than asked were written, if so.
    pub message: Option<String>,
    /// Physics caveats (instant gelation: the results depend on N).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// A physical run's factors from the model's units to SI (see
    /// [`OdeMeta::units`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<smolsed_cloud::Units>,
}

/// Work counters of the particle simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParticleCounters {
    /// Pairs proposed from the majorant.
    pub proposals: u64,
    /// Close approaches.
    pub close_approaches: u64,
    /// Approaches that hit.
    pub collisions: u64,
    /// collisions / close_approaches.
    #[serde(deserialize_with = "super::nan_if_null")]
    pub hit_fraction: f64,
    /// Rod-pair crossings tested.
    pub segment_tests: u64,
    /// Rods rotated and moved into place by the trials.
    #[serde(default)]
    pub rods_placed: u64,
    /// close_approaches / proposals: the acceptance of the majorant.
    #[serde(default, deserialize_with = "super::nan_if_null")]
    pub acceptance_ratio: f64,
    /// Wall time of this session (a resumed run counts its own).
    #[serde(deserialize_with = "super::nan_if_null")]
    pub wall_seconds_this_session: f64,
}

/// `run.json` of a particle ensemble.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParticleMeta {
    /// Every parameter.
    pub parameters: crate::problem::ParticleProblem,
    /// Whether the run was resumed from a checkpoint.
    pub resumed: bool,
    /// Work counters summed over runs.
    pub counters: ParticleCounters,
    /// Outputs written.
    pub outputs: usize,
    /// What `samples.csv` and `images/` hold.
    pub samples: String,
    /// A physical run's factors from the model's units to SI (see
    /// [`OdeMeta::units`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<smolsed_cloud::Units>,
}

impl RunMeta {
    /// The run's warnings (`run.json`'s `warnings`; the particles have none).
    pub fn warnings(&self) -> &[String] {
        match &self.engine {
            EngineMeta::Ode(m) => &m.warnings,
            EngineMeta::Mc(m) => &m.warnings,
            EngineMeta::Particles(_) => &[],
        }
    }

    /// A new `run.json` for `engine`, with the program's version.
    pub fn new(command_line: Vec<String>, engine: EngineMeta) -> Self {
        RunMeta {
            program: "smolsed".into(),
            version: crate::VERSION.into(),
            format_version: FORMAT_VERSION,
            command_line,
            files: Default::default(),
            engine,
        }
    }

    /// `ode`, `mc` or `particles`.
    pub fn engine_name(&self) -> &'static str {
        match self.engine {
            EngineMeta::Ode(_) => "ode",
            EngineMeta::Mc(_) => "mc",
            EngineMeta::Particles(_) => "particles",
        }
    }

    /// The run's built-in kernel, if it has one (the particles have none; a
    /// user kernel is not a built-in one).
    pub fn kernel(&self) -> Option<&BuiltinKernel> {
        match &self.engine {
            EngineMeta::Ode(m) => m.parameters.setup.kernel.builtin(),
            EngineMeta::Mc(m) => m.parameters.setup.kernel.builtin(),
            EngineMeta::Particles(_) => None,
        }
    }

    /// α of the run (the diffsed kernel's or the particles'), if any.
    pub fn alpha(&self) -> Option<f64> {
        match &self.engine {
            EngineMeta::Particles(p) => Some(p.parameters.alpha).filter(|a| a.is_finite()),
            _ => match self.kernel() {
                Some(BuiltinKernel::Diffsed { alpha, .. }) => Some(*alpha),
                _ => None,
            },
        }
    }

    /// The kernel choice of a kernel engine's run.
    pub fn kernel_choice(&self) -> Option<&KernelChoice> {
        match &self.engine {
            EngineMeta::Ode(m) => Some(&m.parameters.setup.kernel),
            EngineMeta::Mc(m) => Some(&m.parameters.setup.kernel),
            EngineMeta::Particles(_) => None,
        }
    }

    /// The kernel's fractal dimension (diffsed, crossover), if any.
    pub fn kernel_df(&self) -> Option<f64> {
        self.kernel_choice().and_then(KernelChoice::df)
    }

    /// μ of the run's kernel (paper eq. 9 for diffsed and, at large masses,
    /// the crossover; 0 for constant and sum, 1 for product; 0 for the
    /// particles, which have no kernel).
    pub fn mu(&self) -> f64 {
        if let Some((alpha, df)) = self
            .kernel_choice()
            .and_then(KernelChoice::asymptotic_alpha_df)
        {
            return smolsed_analysis::theory::diffsed_exponents(alpha, df).mu;
        }
        match self.kernel() {
            Some(BuiltinKernel::Product) => 1.0,
            _ => 0.0,
        }
    }

    /// The volume of a run of a stochastic engine and the runs, `(V, R)`
    /// (`None` for the rate equations).
    pub fn ensemble(&self) -> Option<(f64, usize)> {
        match &self.engine {
            EngineMeta::Ode(_) => None,
            EngineMeta::Mc(m) => Some((m.parameters.volume, m.parameters.runs)),
            EngineMeta::Particles(p) => Some((p.parameters.volume(), p.parameters.runs)),
        }
    }

    /// The absolute tolerance of the rate equations (`None` for the
    /// stochastic engines).
    pub fn atol(&self) -> Option<f64> {
        match &self.engine {
            EngineMeta::Ode(m) => Some(m.parameters.solver.atol),
            _ => None,
        }
    }

    /// A physical run's factors to SI.
    pub fn units(&self) -> Option<&smolsed_cloud::Units> {
        match &self.engine {
            EngineMeta::Ode(m) => m.units.as_ref(),
            EngineMeta::Mc(m) => m.units.as_ref(),
            EngineMeta::Particles(m) => m.units.as_ref(),
        }
    }

    /// The grid's bins per decade.
    pub fn bins_per_decade(&self) -> u64 {
        match &self.engine {
            EngineMeta::Ode(m) => m.parameters.setup.grid.bins_per_decade,
            EngineMeta::Mc(m) => m.parameters.setup.grid.bins_per_decade,
            EngineMeta::Particles(p) => p.parameters.grid().bins_per_decade,
        }
    }

    /// The monomer of a particle run.
    pub fn monomer(&self) -> Option<smolsed_particles::Monomer> {
        match &self.engine {
            EngineMeta::Particles(p) => Some(p.parameters.monomer),
            _ => None,
        }
    }

    /// The run's label in a legend: engine, monomer, α
    /// (`particles (rods), α = 0.55`).
    pub fn label(&self) -> String {
        let crossover = match &self.engine {
            EngineMeta::Particles(p) => p.parameters.crossover.is_some(),
            _ => matches!(self.kernel_choice(), Some(KernelChoice::Crossover(_))),
        };
        let alpha = match self.alpha() {
            Some(a) => format!(", α = {a}"),
            None if crossover => ", crossover".into(),
            None => String::new(),
        };
        match self.monomer() {
            Some(m) => {
                let m = match m {
                    smolsed_particles::Monomer::Rods => "rods",
                    smolsed_particles::Monomer::Rosettes => "rosettes",
                    smolsed_particles::Monomer::Mixed => "mixed",
                };
                format!("{} ({m}){alpha}", self.engine_name())
            }
            None => format!("{}{alpha}", self.engine_name()),
        }
    }
}
