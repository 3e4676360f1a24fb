//! Every run option, defined once.
//!
//! [`RunOptions`] is what a user asks of an engine: every field optional,
//! `None` taking the default. It is generated, with [`OPTIONS`] — one
//! [`OptionSpec`] per field: its name, help line, default, the engines
//! that take it, the kind of value and the TOML table it lives in — from
//! the single table at the end of this file. Everything a front end needs
//! comes from there:
//!
//! * the command line's flags and their help (`--bins-per-decade`, with its
//!   default in the help line) — the CLI builds its clap arguments from
//!   [`OPTIONS`] and hands the texts it read to [`RunOptions::set_text`];
//! * the TOML config's keys (`bins-per-decade = 40`, the cloud options in a
//!   `[cloud]` table) — [`RunOptions::from_config`];
//! * the Python keywords (`bins_per_decade=40`) — the extension converts
//!   each value to JSON and calls [`RunOptions::set`];
//! * [`RunOptions::or`] (a flag beats the file) and
//!   [`RunOptions::given`] (what an engine that does not take an option
//!   refuses).
//!
//! The values are checked for their type here (a bool is not a number, a
//! list of lists is not a list of numbers) and for their range when a
//! problem is resolved ([`crate::problem`]).

use crate::error::{Result, StudyError};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// An engine of smolsed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// The rate equations.
    Ode,
    /// The Monte Carlo of the same kernel.
    Mc,
    /// The rod-cluster simulation.
    Particles,
}

impl Engine {
    /// Every engine, in the order the front ends list them.
    pub const ALL: [Engine; 3] = [Engine::Ode, Engine::Mc, Engine::Particles];

    /// Parses `ode`, `mc` or `particles`.
    pub fn from_name(name: &str) -> Result<Self> {
        Engine::ALL
            .into_iter()
            .find(|e| e.name() == name)
            .ok_or_else(|| {
                crate::usage(format!(
                    "unknown engine '{name}' (expected ode, mc or particles)"
                ))
            })
    }

    /// The name.
    pub fn name(&self) -> &'static str {
        match self {
            Engine::Ode => "ode",
            Engine::Mc => "mc",
            Engine::Particles => "particles",
        }
    }

    const fn bit(self) -> u8 {
        match self {
            Engine::Ode => 1,
            Engine::Mc => 2,
            Engine::Particles => 4,
        }
    }
}

/// A set of engines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Engines(u8);

impl Engines {
    /// The rate equations only.
    pub const ODE: Engines = Engines(1);
    /// The Monte Carlo only.
    pub const MC: Engines = Engines(2);
    /// The particle simulation only.
    pub const PARTICLES: Engines = Engines(4);
    /// The engines with a kernel: the rate equations and the Monte Carlo.
    pub const KERNEL: Engines = Engines(3);
    /// The stochastic ensembles: the Monte Carlo and the particles.
    pub const ENSEMBLE: Engines = Engines(6);
    /// Every engine.
    pub const ALL: Engines = Engines(7);

    /// Whether `engine` is in the set.
    pub const fn has(self, engine: Engine) -> bool {
        self.0 & engine.bit() != 0
    }
}

/// What kind of value an option takes, for the front ends' help and types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValueKind {
    /// A real number.
    Number,
    /// A whole number ≥ 0.
    Integer,
    /// A whole number (a count; its range is checked when resolved).
    Count,
    /// One of these names.
    Name(&'static [&'static str]),
    /// A list of real numbers.
    Numbers,
    /// A physical quantity: a number in its SI unit, or a text with a unit
    /// suffix (`-45C`, `300hPa`, `100um`, `10/L`, `30min`).
    Measure(&'static str),
    /// A path to a file or directory.
    Path,
}

impl ValueKind {
    /// The placeholder of a value in help texts (`X`, `N`, `NAME`, `X1,X2,…`).
    pub fn placeholder(&self) -> &'static str {
        match self {
            ValueKind::Number => "X",
            ValueKind::Integer | ValueKind::Count => "N",
            ValueKind::Name(_) => "NAME",
            ValueKind::Numbers => "X1,X2,...",
            ValueKind::Measure(_) => "X[UNIT]",
            ValueKind::Path => "PATH",
        }
    }

    /// The Python type of the value, for signatures and docstrings.
    pub fn python_type(&self) -> &'static str {
        match self {
            ValueKind::Number => "float",
            ValueKind::Integer | ValueKind::Count => "int",
            ValueKind::Name(_) => "str",
            ValueKind::Numbers => "Sequence[float]",
            ValueKind::Measure(_) => "float | str",
            ValueKind::Path => "str | os.PathLike",
        }
    }
}

/// The default of an option, as the help texts show it.
#[derive(Debug, Clone, Copy)]
pub enum DefaultValue {
    /// A value computed from the library's constants.
    Value(fn() -> String),
    /// A rule, in words (`the grid grows`).
    Rule(&'static str),
    /// No default: the option changes what is computed when given.
    Nothing,
}

/// One option: everything the front ends show and check about it.
#[derive(Debug, Clone, Copy)]
pub struct OptionSpec {
    /// The name: the Python keyword, the parameter named in errors
    /// (`bins_per_decade`); the flag and the TOML key spell it with dashes.
    pub name: &'static str,
    /// What it means, one line, in quantities (no default: see `default`).
    pub help: &'static str,
    /// The default.
    pub default: DefaultValue,
    /// The engines that take it (the others refuse it).
    pub engines: Engines,
    /// Its kind of value.
    pub kind: ValueKind,
    /// The TOML table it is read from (`None`: the top level).
    pub table: Option<&'static str>,
    /// Whether a scan can run over its values (an axis of `smolsed scan`).
    pub axis: bool,
    /// The group it is listed under in help texts.
    pub group: &'static str,
}

impl OptionSpec {
    /// The TOML key and the flag's name: the name with dashes.
    pub fn key(&self) -> String {
        self.name.replace('_', "-")
    }

    /// The default in words, if there is one.
    pub fn default_text(&self) -> Option<String> {
        match self.default {
            DefaultValue::Value(f) => Some(f()),
            DefaultValue::Rule(r) => Some(r.to_string()),
            DefaultValue::Nothing => None,
        }
    }

    /// The help line with the default: `… [default: 20].`
    pub fn help_with_default(&self) -> String {
        match self.default_text() {
            Some(d) => format!("{} [default: {d}].", self.help.trim_end_matches('.')),
            None => self.help.to_string(),
        }
    }

    /// Whether `engine` takes it.
    pub fn applies_to(&self, engine: Engine) -> bool {
        self.engines.has(engine)
    }
}

/// The spec of the option named `name`.
pub fn spec(name: &str) -> Option<&'static OptionSpec> {
    OPTIONS.iter().find(|s| s.name == name)
}

/// A parameter's name as library messages write it, in backquotes
/// (`` `max_mass` ``), so that a front end can put its own spelling in its
/// place with [`spell`].
pub fn mention(name: &str) -> String {
    format!("`{name}`")
}

/// `message` with every mention of an option (`` `max_mass` ``, see
/// [`mention`]) spelled by the front end (`--max-mass`, `max_mass=`).
/// Backquoted words that are not options are kept as they are.
pub fn spell(message: &str, spelling: impl Fn(&str) -> String) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(start) = rest.find('`') {
        out.push_str(&rest[..start]);
        let after = &rest[start + 1..];
        match after.find('`') {
            Some(end) if is_option_name(&after[..end]) => {
                out.push_str(&spelling(&after[..end]));
                rest = &after[end + 1..];
            }
            _ => {
                out.push('`');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The names front ends spell in their own way: the run options and the
/// analysis windows.
fn is_option_name(word: &str) -> bool {
    spec(word).is_some() || crate::pipeline::WINDOW_NAMES.contains(&word)
}

/// A value of an option: parsed from a command line's text, or converted
/// from a JSON value (a TOML config's, a Python keyword's).
pub trait OptionValue: Sized {
    /// Parses the text of a flag.
    fn from_text(name: &'static str, text: &str) -> Result<Self>;
    /// Converts a value of a config file or a Python keyword.
    fn from_value(name: &'static str, value: &Value) -> Result<Self>;
}

fn wrong_type(name: &'static str, expected: &str, got: &Value) -> StudyError {
    let what = match got {
        Value::Bool(b) => format!("{b} (a bool)"),
        Value::String(s) => format!("'{s}' (a string)"),
        Value::Array(_) => format!("{got} (a list)"),
        Value::Object(_) => format!("{got} (a table)"),
        Value::Null => "nothing".to_string(),
        Value::Number(n) => n.to_string(),
    };
    StudyError::InvalidType {
        param: name,
        message: format!("{name} must be {expected}, got {what}"),
    }
}

impl OptionValue for f64 {
    fn from_text(name: &'static str, text: &str) -> Result<Self> {
        text.trim().parse().map_err(|_| StudyError::InvalidType {
            param: name,
            message: format!("{name} must be a number, got '{text}'"),
        })
    }

    fn from_value(name: &'static str, value: &Value) -> Result<Self> {
        match value {
            Value::Number(n) => n
                .as_f64()
                .ok_or_else(|| wrong_type(name, "a number", value)),
            // JSON has no non-finite numbers: a TOML `nan` or a Python
            // float('nan') arrives by name, and is refused by the range check
            Value::String(s) if NON_FINITE.contains(&s.as_str()) => {
                Ok(s.parse().unwrap_or(f64::NAN))
            }
            _ => Err(wrong_type(name, "a number", value)),
        }
    }
}

/// The names of the non-finite floats a JSON value carries as strings.
pub const NON_FINITE: [&str; 6] = ["NaN", "nan", "inf", "-inf", "+inf", "Infinity"];

/// A whole number in `lo..=hi` from a JSON number (an integral float is
/// taken, `2.0` as 2; `2.5` and out-of-range values are refused).
fn whole(name: &'static str, value: &Value, lo: f64, hi: f64, expected: &str) -> Result<f64> {
    let Value::Number(n) = value else {
        return Err(wrong_type(name, expected, value));
    };
    let exact = n
        .as_i64()
        .map(|i| i as f64)
        .or(n.as_u64().map(|u| u as f64));
    let v = exact.or(n.as_f64()).unwrap_or(f64::NAN);
    if v.fract() != 0.0 || !v.is_finite() {
        return Err(wrong_type(name, expected, value));
    }
    if !(lo..=hi).contains(&v) {
        return Err(crate::invalid(
            name,
            format!("must be {expected}, got {v:.0}"),
        ));
    }
    Ok(v)
}

impl OptionValue for u64 {
    fn from_text(name: &'static str, text: &str) -> Result<Self> {
        text.trim().parse().map_err(|_| StudyError::InvalidType {
            param: name,
            message: format!("{name} must be a whole number ≥ 0, got '{text}'"),
        })
    }

    fn from_value(name: &'static str, value: &Value) -> Result<Self> {
        if let Value::Number(n) = value
            && let Some(u) = n.as_u64()
        {
            return Ok(u);
        }
        // the option's own range is checked after; this is only the type's
        let expected =
            "a whole number, at least 0 and below 2^64 (an option checks its own range after)"
                .to_string();
        whole(name, value, 0.0, u64::MAX as f64, &expected).map(|v| v as u64)
    }
}

impl OptionValue for i64 {
    fn from_text(name: &'static str, text: &str) -> Result<Self> {
        text.trim().parse().map_err(|_| StudyError::InvalidType {
            param: name,
            message: format!("{name} must be a whole number, got '{text}'"),
        })
    }

    fn from_value(name: &'static str, value: &Value) -> Result<Self> {
        if let Value::Number(n) = value
            && let Some(i) = n.as_i64()
        {
            return Ok(i);
        }
        let expected =
            "a whole number of magnitude below 2^63 (an option checks its own range after)"
                .to_string();
        whole(name, value, i64::MIN as f64, i64::MAX as f64, &expected).map(|v| v as i64)
    }
}

impl OptionValue for String {
    fn from_text(_: &'static str, text: &str) -> Result<Self> {
        Ok(text.to_string())
    }

    fn from_value(name: &'static str, value: &Value) -> Result<Self> {
        match value {
            Value::String(s) => Ok(s.clone()),
            _ => Err(wrong_type(name, "a name", value)),
        }
    }
}

impl OptionValue for Vec<f64> {
    fn from_text(name: &'static str, text: &str) -> Result<Self> {
        text.split(',')
            .map(|t| {
                t.trim().parse().map_err(|_| StudyError::InvalidType {
                    param: name,
                    message: format!("{name} must be numbers separated by commas, got '{text}'"),
                })
            })
            .collect()
    }

    fn from_value(name: &'static str, value: &Value) -> Result<Self> {
        let expected = "a list of numbers";
        match value {
            Value::Array(items) => items
                .iter()
                .map(|v| match v {
                    Value::Number(n) => n.as_f64().ok_or_else(|| wrong_type(name, expected, value)),
                    _ => Err(wrong_type(name, expected, value)),
                })
                .collect(),
            Value::Number(_) => Err(wrong_type(name, expected, value)),
            _ => Err(wrong_type(name, expected, value)),
        }
    }
}

/// A physical input in SI, given as a number (in its SI unit) or as text
/// with a unit suffix: the quantity is the option's (see [`quantity_of`]),
/// parsed and range-checked by `smolsed_cloud::units`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Measure(pub f64);

/// The physical quantity of a measured option, by the option's name.
pub fn quantity_of(name: &str) -> Option<smolsed_cloud::Quantity> {
    use smolsed_cloud::Quantity as Q;
    Some(match name {
        "temperature" => Q::Temperature,
        "pressure" => Q::Pressure,
        "air_density" => Q::AirDensity,
        "air_viscosity" => Q::AirViscosity,
        "ice_density" => Q::IceDensity,
        "monomer_length" => Q::MonomerLength,
        "monomer_width" => Q::MonomerWidth,
        "number" => Q::NumberConcentration,
        "duration" => Q::Duration,
        _ => return None,
    })
}

/// A quantity's error as the option's: a text that is not a number with a
/// unit is of the wrong type, a value out of range an invalid parameter.
fn measure_error(name: &'static str, e: smolsed_cloud::CloudError) -> StudyError {
    match e {
        smolsed_cloud::CloudError::Unparsable { .. } => StudyError::InvalidType {
            param: name,
            message: format!("{name}: {e}"),
        },
        e => crate::invalid(name, format!("is out of range: {e}")),
    }
}

impl OptionValue for Measure {
    fn from_text(name: &'static str, text: &str) -> Result<Self> {
        let q = quantity_of(name).expect("a measured option has a quantity");
        smolsed_cloud::parse(q, text)
            .map(Measure)
            .map_err(|e| measure_error(name, e))
    }

    fn from_value(name: &'static str, value: &Value) -> Result<Self> {
        let q = quantity_of(name).expect("a measured option has a quantity");
        match value {
            Value::String(s) => Self::from_text(name, s),
            Value::Number(n) => {
                let v = n.as_f64().unwrap_or(f64::NAN);
                smolsed_cloud::check(q, v)
                    .map(Measure)
                    .map_err(|e| measure_error(name, e))
            }
            _ => Err(wrong_type(
                name,
                &format!("a number in {} or a text with a unit", q.si_unit()),
                value,
            )),
        }
    }
}

/// A path to a file or directory.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct PathOption(pub std::path::PathBuf);

impl OptionValue for PathOption {
    fn from_text(_: &'static str, text: &str) -> Result<Self> {
        Ok(PathOption(text.into()))
    }

    fn from_value(name: &'static str, value: &Value) -> Result<Self> {
        match value {
            Value::String(s) => Ok(PathOption(s.into())),
            _ => Err(wrong_type(name, "a path", value)),
        }
    }
}

/// A TOML value as the JSON value [`RunOptions::set`] takes.
pub fn toml_to_json(v: &toml::Value) -> Value {
    match v {
        toml::Value::String(s) => Value::String(s.clone()),
        toml::Value::Integer(i) => Value::from(*i),
        toml::Value::Float(f) => serde_json::Number::from_f64(*f)
            .map(Value::Number)
            .unwrap_or_else(|| Value::String(f.to_string())),
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Datetime(d) => Value::String(d.to_string()),
        toml::Value::Array(a) => Value::Array(a.iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => Value::Object(
            t.iter()
                .map(|(k, v)| (k.clone(), toml_to_json(v)))
                .collect(),
        ),
    }
}

/// Defines [`RunOptions`], its merge, its setters and [`OPTIONS`] from one
/// table: `name: Type { engines, kind, default, group[, table][, axis] }`.
macro_rules! run_options {
    ($(
        $(#[doc = $doc:literal])+
        $name:ident : $ty:ty {
            engines: $engines:expr,
            kind: $kind:expr,
            default: $default:expr,
            group: $group:literal
            $(, table: $table:literal)?
            $(, axis: $axis:literal)?
        }
    ),* $(,)?) => {
        /// The options of a run as a user gives them; `None` takes the
        /// default. Generated with [`OPTIONS`] from one table (see the
        /// module's documentation); a config file's keys are the names with
        /// dashes, and an unknown key is an error.
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, rename_all = "kebab-case")]
        pub struct RunOptions {
            $( $(#[doc = $doc])+ pub $name: Option<$ty>, )*
            /// A kernel of the user's in place of a named one (ODE, MC; the
            /// Python package's callables). Not a config-file key.
            #[serde(skip)]
            pub user_kernel: Option<crate::run_dir::UserKernel>,
            /// A start of the user's in place of a named one (ODE, MC; the
            /// Python package's arrays): `(mass, number per unit volume)`
            /// of each point mass. Not a config-file key.
            #[serde(skip)]
            pub init_points: Option<Vec<(f64, f64)>>,
        }

        /// Every option of [`RunOptions`] but the user kernel, in the order
        /// help texts list them.
        pub const OPTIONS: &[OptionSpec] = &[$(
            OptionSpec {
                name: stringify!($name),
                help: concat!($($doc),+),
                default: $default,
                engines: $engines,
                kind: $kind,
                table: run_options!(@table $($table)?),
                axis: run_options!(@axis $($axis)?),
                group: $group,
            },
        )*];

        impl RunOptions {
            /// Fills every option that is `None` here from `other` (a flag
            /// beats the config file).
            pub fn or(mut self, other: RunOptions) -> Self {
                $( if self.$name.is_none() { self.$name = other.$name; } )*
                if self.user_kernel.is_none() {
                    self.user_kernel = other.user_kernel;
                }
                if self.init_points.is_none() {
                    self.init_points = other.init_points;
                }
                self
            }

            /// The options that are set, by name (the user kernel as
            /// `user_kernel`, a start of arrays as `init_points`).
            pub fn given(&self) -> Vec<&'static str> {
                let mut v = Vec::new();
                $( if self.$name.is_some() { v.push(stringify!($name)); } )*
                if self.user_kernel.is_some() {
                    v.push("user_kernel");
                }
                if self.init_points.is_some() {
                    v.push("init_points");
                }
                v
            }

            /// Sets the option `name` from the text of a flag.
            pub fn set_text(&mut self, name: &str, text: &str) -> Result<()> {
                match name {
                    $( stringify!($name) => {
                        self.$name = Some(<$ty as OptionValue>::from_text(stringify!($name), text)?);
                    } )*
                    other => return Err(unknown_option(other)),
                }
                Ok(())
            }

            /// Sets the option `name` from a JSON value (a config file's, a
            /// Python keyword's); `null` leaves it unset.
            pub fn set(&mut self, name: &str, value: &Value) -> Result<()> {
                if value.is_null() {
                    return Ok(());
                }
                match name {
                    $( stringify!($name) => {
                        self.$name = Some(<$ty as OptionValue>::from_value(stringify!($name), value)?);
                    } )*
                    other => return Err(unknown_option(other)),
                }
                Ok(())
            }
        }
    };
    (@table) => { None };
    (@table $t:literal) => { Some($t) };
    (@axis) => { false };
    (@axis $a:literal) => { $a };
}

/// The error for a name that is no option.
fn unknown_option(name: &str) -> StudyError {
    StudyError::UnknownOption(name.to_string())
}

impl RunOptions {
    /// The options of a TOML config's table (keys with dashes; the options
    /// of a table such as `[cloud]` inside it). `skip` lists the keys that
    /// are not run options (a front end's own: `out`, `force`, …).
    pub fn from_config(table: &toml::Table, skip: &[&str]) -> Result<Self> {
        let mut o = RunOptions::default();
        for (key, value) in table {
            if skip.contains(&key.as_str()) {
                continue;
            }
            match value {
                toml::Value::Table(inner) if OPTIONS.iter().any(|s| s.table == Some(key)) => {
                    for (k, v) in inner {
                        let name = k.replace('-', "_");
                        match spec(&name) {
                            Some(s) if s.table == Some(key) => o.set(s.name, &toml_to_json(v))?,
                            _ => return Err(unknown_option(&format!("{key}.{k}"))),
                        }
                    }
                }
                _ => {
                    let name = key.replace('-', "_");
                    match spec(&name) {
                        Some(s) if s.table.is_none() && s.key() == *key => {
                            o.set(s.name, &toml_to_json(value))?
                        }
                        Some(s) if s.key() == *key => {
                            return Err(unknown_option(&format!(
                                "{key} (it belongs in the [{}] table)",
                                s.table.unwrap_or_default()
                            )));
                        }
                        _ => return Err(unknown_option(key)),
                    }
                }
            }
        }
        Ok(o)
    }

    /// Refuses the options set here that `engine` does not take.
    pub fn only(&self, engine: Engine) -> Result<()> {
        let refused = self.given().into_iter().find(|g| {
            if *g == "user_kernel" {
                return !Engines::KERNEL.has(engine);
            }
            if *g == "init_points" {
                return false;
            }
            spec(g).is_none_or(|s| !s.applies_to(engine))
        });
        match refused {
            Some(param) => Err(crate::invalid(
                param,
                format!("does not apply to the {} engine", engine.name()),
            )),
            None => Ok(()),
        }
    }
}

fn default_alpha() -> String {
    crate::problem::DEFAULT_ALPHA.to_string()
}

fn default_bins_per_decade() -> String {
    crate::problem::DEFAULT_BINS_PER_DECADE.to_string()
}

fn default_particles() -> String {
    crate::problem::DEFAULT_PARTICLES.to_string()
}

fn default_monomers() -> String {
    crate::problem::DEFAULT_MONOMERS.to_string()
}

fn default_seed() -> String {
    crate::problem::DEFAULT_SEED.to_string()
}

fn default_runs() -> String {
    format!(
        "{} for mc, {} for particles",
        crate::problem::DEFAULT_MC_RUNS,
        crate::problem::DEFAULT_PARTICLE_RUNS
    )
}

fn default_s_values() -> String {
    let join = |v: &[f64]| {
        v.iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    format!(
        "{}; particles {}",
        join(&crate::problem::DEFAULT_S_VALUES),
        join(&crate::problem::DEFAULT_PARTICLE_S_VALUES)
    )
}

fn default_rtol() -> String {
    format!("{:e}", smolsed_ode::SolverOptions::defaults(1.0).rtol)
}

fn default_atol() -> String {
    format!("{:e} × n0", smolsed_ode::SolverOptions::defaults(1.0).atol)
}

run_options! {
    /// Kernel: diffsed (paper eq. 7), constant, sum or product.
    kernel: String {
        engines: Engines::KERNEL,
        kind: ValueKind::Name(&["diffsed", "constant", "sum", "product"]),
        default: DefaultValue::Rule("diffsed"),
        group: "Kernel"
    },
    /// Fall-speed exponent α of paper eq. 4, in (0, 1] (the particle simulation also takes 0).
    alpha: f64 {
        engines: Engines::ALL,
        kind: ValueKind::Number,
        default: DefaultValue::Value(default_alpha),
        group: "Kernel",
        axis: true
    },
    /// Fractal dimension d_f of the kernel, in (1, 3].
    df: f64 {
        engines: Engines::KERNEL,
        kind: ValueKind::Number,
        default: DefaultValue::Rule("max(2, 1/(1-α)) for α ≤ 2/3, 3 above (paper eq. 11)"),
        group: "Kernel",
        axis: true
    },
    /// Initial condition: rods (equal numbers of masses 1 and 2), monodisperse, or a spectrum over the mass m (monomer units) made whole masses: exponential:MEAN (f ∝ e^(-m/MEAN)), gamma:SHAPE:MEAN (f ∝ m^(SHAPE-1) e^(-SHAPE m/MEAN)), lognormal:MEDIAN:SIGMA (SIGMA the width of ln m). In a physical run MEAN or MEDIAN may be a size with a unit (exponential:300um: that many monomer sizes D1 — the monomer's maximum dimension, its length for columns, twice the arm for rosettes — as many monomer masses since m ∝ D). The particle simulation makes each primary of whole mass k a rod of k monomer lengths (a rosette of arm k).
    init: String {
        engines: Engines::ALL,
        kind: ValueKind::Name(&["rods", "monodisperse", "exponential:MEAN", "gamma:SHAPE:MEAN", "lognormal:MEDIAN:SIGMA"]),
        default: DefaultValue::Rule("rods"),
        group: "Kernel"
    },
    /// A start from a CSV file: columns m,n (numbers per unit volume at masses ≥ 1, monomer units) or m_lo,m_hi,n (numbers in mass bins, shared by each bin's whole masses); its total number is n0. In a physical run (the cloud options) a size spectrum in SI instead: header 'D [m],dNdD [m^-4]' or 'm [kg],n [m^-3 kg^-1]' (other units in the brackets: um, mm, L^-1 um^-1, g, ...), from the monomer's size up, its number the run's number concentration.
    init_file: PathOption {
        engines: Engines::ALL,
        kind: ValueKind::Path,
        default: DefaultValue::Rule("none: the named init"),
        group: "Kernel"
    },
    /// Total initial number per unit volume.
    n0: f64 {
        engines: Engines::KERNEL,
        kind: ValueKind::Number,
        default: DefaultValue::Rule("1"),
        group: "Kernel"
    },
    /// K: integer masses 1..K get a bin each; with a largest mass ≤ K every mass has its own bin (the fully discrete equations, fast sums without pair tables, up to 1048576 masses).
    exact_below: u64 {
        engines: Engines::KERNEL,
        kind: ValueKind::Integer,
        default: DefaultValue::Rule("16, more above 40 bins per decade so that no cell is narrower than 1"),
        group: "Grid"
    },
    /// Geometric bins per decade above K.
    bins_per_decade: u64 {
        engines: Engines::KERNEL,
        kind: ValueKind::Integer,
        default: DefaultValue::Value(default_bins_per_decade),
        group: "Grid",
        axis: true
    },
    /// Cap the grid at this mass; mass formed above it is counted in run.json.
    max_mass: f64 {
        engines: Engines::ODE,
        kind: ValueKind::Number,
        default: DefaultValue::Rule("the grid grows"),
        group: "Grid"
    },
    /// Output times t1,t2,...; the run ends at the last.
    times: Vec<f64> {
        engines: Engines::KERNEL,
        kind: ValueKind::Numbers,
        default: DefaultValue::Nothing,
        group: "Outputs"
    },
    /// Output when s = M2/M1 reaches s1,s2,...; the run ends at the last.
    s_values: Vec<f64> {
        engines: Engines::ALL,
        kind: ValueKind::Numbers,
        default: DefaultValue::Value(default_s_values),
        group: "Outputs"
    },
    /// Time integrator: dopri54 (explicit) or rodas4 (implicit).
    method: String {
        engines: Engines::ODE,
        kind: ValueKind::Name(&["dopri54", "rodas4"]),
        default: DefaultValue::Rule("the faster one measured: dopri54, rodas4 with the fixed-pivot scheme"),
        group: "Solver"
    },
    /// Birth-term scheme: galerkin or fixed-pivot.
    scheme: String {
        engines: Engines::ODE,
        kind: ValueKind::Name(&["galerkin", "fixed-pivot"]),
        default: DefaultValue::Rule("galerkin"),
        group: "Solver"
    },
    /// Relative tolerance of the local error.
    rtol: f64 {
        engines: Engines::ODE,
        kind: ValueKind::Number,
        default: DefaultValue::Value(default_rtol),
        group: "Solver"
    },
    /// Absolute tolerance of the local error (number per unit volume).
    atol: f64 {
        engines: Engines::ODE,
        kind: ValueKind::Number,
        default: DefaultValue::Value(default_atol),
        group: "Solver"
    },
    /// Collision sums: auto, direct (every pair), fft (prefix-sum losses, FFT gains), tables (the pair tables) or scaled (the pair tables held once per cell offset, for the built-in kernels on a hybrid grid).
    discrete_sums: String {
        engines: Engines::ODE,
        kind: ValueKind::Name(&["auto", "direct", "fft", "tables", "scaled"]),
        default: DefaultValue::Rule("auto: fft when every mass up to the largest has its own bin, scaled for a built-in kernel on a hybrid grid whose top is a cell edge (galerkin), tables otherwise"),
        group: "Solver"
    },
    /// Initial clusters per Monte Carlo run.
    particles: i64 {
        engines: Engines::MC,
        kind: ValueKind::Count,
        default: DefaultValue::Value(default_particles),
        group: "Ensemble"
    },
    /// Independent runs, in parallel.
    runs: i64 {
        engines: Engines::ENSEMBLE,
        kind: ValueKind::Count,
        default: DefaultValue::Value(default_runs),
        group: "Ensemble"
    },
    /// Random seed; run r uses the seed's xoshiro stream advanced by r jumps.
    seed: u64 {
        engines: Engines::ENSEMBLE,
        kind: ValueKind::Integer,
        default: DefaultValue::Value(default_seed),
        group: "Ensemble"
    },
    /// Primary particles per particle run.
    monomers: i64 {
        engines: Engines::PARTICLES,
        kind: ValueKind::Count,
        default: DefaultValue::Value(default_monomers),
        group: "Particles",
        axis: true
    },
    /// Monomers: rods (columns; half of length 1, half of 2), rosettes (bullet rosettes; arms 1 and 2) or, for the particle simulation without the cloud options, mixed (rods of length 1 and rosettes of arm 2/3, masses 1 and 2 that fall at different speeds up to alpha = 1); the kernel engines take it with the cloud options, as the crystal.
    monomer: String {
        engines: Engines::ALL,
        kind: ValueKind::Name(&["rods", "rosettes", "mixed"]),
        default: DefaultValue::Rule("rods"),
        group: "Particles"
    },
    /// Fall-speed law: power (v ∝ m^α / r, paper eq. 4) or crossover (the drag curve's Reynolds-number crossover from the viscous α = 1 to the inertial α = ½, through the Best number).
    fall_speed: String {
        engines: Engines::ALL,
        kind: ValueKind::Name(&["power", "crossover"]),
        default: DefaultValue::Rule("power; crossover with the cloud options"),
        group: "Fall speed"
    },
    /// Drag curve of the crossover, C_D = C0 (1 + δ0/√Re)²: boehm (δ0 = 9.06, C0 = 0.292; Abraham 1970, Böhm 1989) or hw10 (δ0 = 8.0, C0 = 0.35; Heymsfield & Westbrook 2010).
    drag: String {
        engines: Engines::ALL,
        kind: ValueKind::Name(&["boehm", "hw10"]),
        default: DefaultValue::Rule("boehm"),
        group: "Fall speed"
    },
    /// The monomer's Best number X₁ = C_D Re² of the crossover (a cluster of mass m has X = X₁ m).
    best_number: f64 {
        engines: Engines::ALL,
        kind: ValueKind::Number,
        default: DefaultValue::Rule("from the crystal and the air with the cloud options; else required by the crossover"),
        group: "Fall speed"
    },
    /// Air temperature, K (-45C and 228.15K accepted).
    temperature: Measure {
        engines: Engines::ALL,
        kind: ValueKind::Measure("K"),
        default: DefaultValue::Nothing,
        group: "Cloud",
        table: "cloud"
    },
    /// Air pressure, Pa (300hPa accepted).
    pressure: Measure {
        engines: Engines::ALL,
        kind: ValueKind::Measure("Pa"),
        default: DefaultValue::Nothing,
        group: "Cloud",
        table: "cloud"
    },
    /// Air density, kg m⁻³ (in place of the ideal-gas law of the temperature and pressure).
    air_density: Measure {
        engines: Engines::ALL,
        kind: ValueKind::Measure("kg m^-3"),
        default: DefaultValue::Rule("the ideal-gas law of dry air"),
        group: "Cloud",
        table: "cloud"
    },
    /// Dynamic viscosity of the air, Pa s (in place of Sutherland's law of the temperature).
    air_viscosity: Measure {
        engines: Engines::ALL,
        kind: ValueKind::Measure("Pa s"),
        default: DefaultValue::Rule("Sutherland's law"),
        group: "Cloud",
        table: "cloud"
    },
    /// Density of the ice, kg m⁻³.
    ice_density: Measure {
        engines: Engines::ALL,
        kind: ValueKind::Measure("kg m^-3"),
        default: DefaultValue::Rule("917 kg m^-3"),
        group: "Cloud",
        table: "cloud"
    },
    /// The smaller monomer's length L, m (100um accepted): a column of length L (the other half of the monomers 2L), a bullet rosette of arm length L.
    monomer_length: Measure {
        engines: Engines::ALL,
        kind: ValueKind::Measure("m"),
        default: DefaultValue::Nothing,
        group: "Cloud",
        table: "cloud"
    },
    /// The monomers' width across the hexagon's corners, m.
    monomer_width: Measure {
        engines: Engines::ALL,
        kind: ValueKind::Measure("m"),
        default: DefaultValue::Rule("a third of the monomer length"),
        group: "Cloud",
        table: "cloud"
    },
    /// Initial number concentration of the monomers, m⁻³ (10/L accepted).
    number: Measure {
        engines: Engines::ALL,
        kind: ValueKind::Measure("m^-3"),
        default: DefaultValue::Nothing,
        group: "Cloud",
        table: "cloud"
    },
    /// How long the cloud aggregates, s (30min accepted); outputs at every sixth of it, in place of times or s-values.
    duration: Measure {
        engines: Engines::KERNEL,
        kind: ValueKind::Measure("s"),
        default: DefaultValue::Nothing,
        group: "Cloud",
        table: "cloud"
    },
    /// A particle run directory whose clusters give the mass–dimension relation m = a D^b of the mean field's size spectrum (dN/dD).
    md_from: PathOption {
        engines: Engines::KERNEL,
        kind: ValueKind::Path,
        default: DefaultValue::Rule("the model's own: D = L m^(1/d_f)"),
        group: "Cloud",
        table: "cloud"
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn every_field_has_one_spec_and_round_trips_through_text_and_json() {
        let names: Vec<&str> = OPTIONS.iter().map(|s| s.name).collect();
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "a name twice: {names:?}");
        for s in OPTIONS {
            let (text, value) = match s.kind {
                ValueKind::Measure(_) => continue,
                ValueKind::Path => ("dir", json!("dir")),
                ValueKind::Number => ("0.5", json!(0.5)),
                ValueKind::Integer | ValueKind::Count => ("7", json!(7)),
                ValueKind::Name(names) => (names[0], json!(names[0])),
                ValueKind::Numbers => ("1,2.5", json!([1, 2.5])),
            };
            let mut a = RunOptions::default();
            a.set_text(s.name, text).unwrap();
            let mut b = RunOptions::default();
            b.set(s.name, &value).unwrap();
            assert_eq!(a, b, "{}", s.name);
            assert_eq!(a.given(), vec![s.name]);
        }
    }

    #[test]
    fn values_of_the_wrong_type_are_refused_saying_what_was_given() {
        let mut o = RunOptions::default();
        let e = o.set("alpha", &json!(true)).unwrap_err().to_string();
        assert_eq!(e, "alpha must be a number, got true (a bool)");
        let e = o.set("bins_per_decade", &json!(true)).unwrap_err();
        assert!(matches!(e, StudyError::InvalidType { .. }), "{e}");
        let e = o
            .set("s_values", &json!([[20, 50], [150, 400]]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("a list of numbers") && e.contains("[[20,50],[150,400]]"),
            "{e}"
        );
        let e = o.set("seed", &json!(2.0f64.powi(70))).unwrap_err();
        assert!(
            matches!(&e, StudyError::InvalidParameter { .. })
                && e.to_string().contains("1180591620717411303424"),
            "{e}"
        );
        let e = o.set("seed", &json!(-1)).unwrap_err().to_string();
        assert!(e.contains("at least 0 and below 2^64"), "{e}");
        let e = o.set("runs", &json!(2.5)).unwrap_err().to_string();
        assert!(e.contains("whole number") && e.contains("2.5"), "{e}");
        // an integral float is a whole number
        o.set("runs", &json!(4.0)).unwrap();
        assert_eq!(o.runs, Some(4));
        assert!(matches!(
            o.set("no_such", &json!(1)),
            Err(StudyError::UnknownOption(_))
        ));
        assert_eq!(
            o,
            RunOptions {
                runs: Some(4),
                ..Default::default()
            }
        );
    }

    #[test]
    fn a_flag_beats_the_file_and_engines_refuse_what_they_do_not_take() {
        let flags = RunOptions {
            alpha: Some(0.6),
            ..Default::default()
        };
        let file = RunOptions {
            alpha: Some(0.5),
            bins_per_decade: Some(40),
            ..Default::default()
        };
        let o = flags.or(file);
        assert_eq!((o.alpha, o.bins_per_decade), (Some(0.6), Some(40)));
        assert!(o.only(Engine::Ode).is_ok());
        let e = o.only(Engine::Particles).unwrap_err().to_string();
        assert_eq!(e, "bins_per_decade does not apply to the particles engine");
    }

    #[test]
    fn config_tables_hold_their_keys_and_unknown_keys_are_refused() {
        let table: toml::Table =
            toml::from_str("bins-per-decade = 40\ns-values = [20, 50]\nout = 'x'").unwrap();
        let o = RunOptions::from_config(&table, &["out"]).unwrap();
        assert_eq!(o.bins_per_decade, Some(40));
        assert_eq!(o.s_values, Some(vec![20.0, 50.0]));
        let table: toml::Table = toml::from_str("bins_per_decade = 40").unwrap();
        assert!(matches!(
            RunOptions::from_config(&table, &[]),
            Err(StudyError::UnknownOption(_))
        ));
    }

    #[test]
    fn mentions_are_spelled_by_the_front_end() {
        let m = format!(
            "raise {} or lower {}; `not an option` stays",
            mention("max_mass"),
            mention("s_values")
        );
        assert_eq!(
            spell(&m, |n| format!("--{}", n.replace('_', "-"))),
            "raise --max-mass or lower --s-values; `not an option` stays"
        );
        assert_eq!(spell("a ` lone tick", |n| n.into()), "a ` lone tick");
    }

    #[test]
    fn help_lines_show_the_defaults_of_the_constants() {
        let alpha = spec("alpha").unwrap().help_with_default();
        assert!(alpha.ends_with(&format!("[default: {}].", crate::problem::DEFAULT_ALPHA)));
        assert!(spec("times").unwrap().default_text().is_none());
        assert_eq!(spec("atol").unwrap().default_text().unwrap(), "1e-12 × n0");
    }
}
