//! Physical units in, physical units out: a cloud's options (the air, the
//! monomer crystal, the number concentration, a duration) turned into the
//! model's parameters — the monomer's Best number X₁ and the crossover
//! fall speed, the output times — and the factors that turn the model's
//! dimensionless t, m, lengths, counts and speeds back into SI
//! (`smolsed_cloud::Units`, recorded in `run.json` as `units`).
//!
//! A run is physical when any cloud option is given; it keeps every
//! dimensionless column as it is and adds the SI ones.

use crate::error::{Result, invalid, usage};
use crate::options::{Engine, RunOptions};
use serde::{Deserialize, Serialize};
use smolsed_cloud::{Air, AirInputs, CloudProblem, Crystal, Frame, Habit, Units};
use smolsed_kernel::{DragCurve, FallSpeed};

/// The options that make a run physical.
pub const CLOUD_OPTIONS: [&str; 9] = [
    "temperature",
    "pressure",
    "air_density",
    "air_viscosity",
    "ice_density",
    "monomer_length",
    "monomer_width",
    "number",
    "duration",
];

/// The outputs of a run given a duration: at every sixth of it.
pub const DURATION_OUTPUTS: usize = 6;

/// The width of a monomer whose width is not given, as a fraction of its
/// length (a column three times as long as it is wide).
pub const DEFAULT_WIDTH_PER_LENGTH: f64 = 1.0 / 3.0;

/// A physical run: the cloud in SI, the factors back to SI and the
/// fall-speed law the cloud gives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cloud {
    /// The air, the monomer crystal, the number concentration and the drag.
    pub problem: CloudProblem,
    /// The duration asked for, s (the kernel engines' last output).
    pub duration_s: Option<f64>,
    /// The SI factors of the run's engine.
    pub units: Units,
    /// A particle run directory whose projections give the mean field's
    /// mass–dimension relation (`md_from`), and the relation fitted there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub md_from: Option<std::path::PathBuf>,
}

impl Cloud {
    /// The cloud of the options, or `None` when no cloud option is given;
    /// refuses an incomplete or inconsistent set naming what is missing.
    pub fn resolve(o: &RunOptions, engine: Engine) -> Result<Option<Self>> {
        let given: Vec<&str> = o
            .given()
            .into_iter()
            .filter(|g| CLOUD_OPTIONS.contains(g))
            .collect();
        if given.is_empty() {
            return Ok(None);
        }
        let m = |v: Option<crate::options::Measure>| v.map(|x| x.0);
        let air = Air::new(AirInputs {
            temperature: m(o.temperature),
            pressure: m(o.pressure),
            density: m(o.air_density),
            viscosity: m(o.air_viscosity),
        })
        .map_err(|e| usage(format!("the cloud's air: {e}")))?;
        let length = m(o.monomer_length).ok_or_else(|| {
            invalid(
                "monomer_length",
                "is needed by a physical run (the cloud options are given): the length of the smaller monomer, e.g. 100um",
            )
        })?;
        // a size-spectrum table (a file, or arrays) sets the number
        // concentration itself
        let table = o.init_file.is_some() || o.init_points.is_some();
        let number = match (m(o.number), &o.init_file) {
            (Some(_), _) if table => {
                return Err(usage(
                    "a physical run's size-spectrum table (`init_file`, or arrays D, dN/dD) sets the number concentration: give it or `number`, not both",
                ));
            }
            (Some(n), _) => n,
            (None, Some(path)) => read_spectrum_file(&path.0)?.total_number(),
            (None, None) if o.init_points.is_some() => {
                spectrum_arrays(o.init_points.as_deref().unwrap_or_default())?.total_number()
            }
            (None, None) => {
                return Err(invalid(
                    "number",
                    "is needed by a physical run: the monomers' number concentration, e.g. 10/L (or a size-spectrum table, `init_file`)",
                ));
            }
        };
        let habit = match o.monomer.as_deref().unwrap_or("rods") {
            "rods" => Habit::Column,
            "rosettes" => Habit::Rosette,
            "mixed" => {
                return Err(invalid(
                    "monomer",
                    "mixed (rods and rosettes of the particle simulation) is no crystal of the cloud options: rods or rosettes",
                ));
            }
            other => {
                return Err(usage(format!(
                    "unknown monomer '{other}' (expected rods or rosettes)"
                )));
            }
        };
        let width = m(o.monomer_width).unwrap_or(DEFAULT_WIDTH_PER_LENGTH * length);
        let ice = m(o.ice_density).unwrap_or(smolsed_cloud::ICE_DENSITY);
        let crystal = Crystal::new(habit, length, width, ice)
            .map_err(|e| usage(format!("the monomer: {e}")))?;
        let drag = drag_curve(o)?;
        let problem = CloudProblem::new(air, crystal, number, drag, None)
            .map_err(|e| usage(format!("the cloud: {e}")))?;
        let frame = match engine {
            Engine::Particles => Frame::Particles,
            _ => Frame::MeanField,
        };
        let n0 = o.n0.unwrap_or(1.0);
        let md_from = o.md_from.as_ref().map(|p| p.0.clone());
        if let Some(dir) = &md_from
            && !dir.join("run.json").is_file()
        {
            return Err(invalid(
                "md_from",
                format!("{} is not a run directory (no run.json)", dir.display()),
            ));
        }
        Ok(Some(Cloud {
            problem,
            duration_s: m(o.duration),
            units: problem.units(frame, n0),
            md_from,
        }))
    }

    /// The crossover fall speed of the cloud: X₁ of the monomer on its
    /// drag curve.
    pub fn crossover(&self) -> FallSpeed {
        self.problem.crossover()
    }

    /// The output times of a duration: every sixth of it, in the engine's
    /// time unit.
    pub fn output_times(&self) -> Option<Vec<f64>> {
        let d = self.duration_s?;
        let end = d / self.units.time_s;
        Some(
            (1..=DURATION_OUTPUTS)
                .map(|k| end * k as f64 / DURATION_OUTPUTS as f64)
                .collect(),
        )
    }
}

/// The drag curve named by the options (the default Böhm's).
pub fn drag_curve(o: &RunOptions) -> Result<DragCurve> {
    match o.drag.as_deref() {
        None => Ok(DragCurve::Boehm),
        Some(name) => DragCurve::from_name(name).map_err(|e| invalid("drag", e.to_string())),
    }
}

/// The fall-speed law of a run: the power law of α, or the crossover of
/// the Best number X₁ (given, or the cloud's) on the drag curve. `alpha`
/// and `best_number` are refused with the law that does not take them.
pub fn fall_speed(o: &RunOptions, cloud: Option<&Cloud>, alpha: f64) -> Result<FallSpeed> {
    let default = if cloud.is_some() {
        "crossover"
    } else {
        "power"
    };
    match o.fall_speed.as_deref().unwrap_or(default) {
        "power" => {
            if o.best_number.is_some() {
                return Err(invalid(
                    "best_number",
                    "applies to the crossover fall speed only (`fall_speed` crossover)",
                ));
            }
            FallSpeed::power(alpha).map_err(|e| invalid("alpha", e.to_string()))
        }
        "crossover" => {
            if o.alpha.is_some() {
                return Err(invalid(
                    "alpha",
                    "is the power law's exponent: the crossover's local exponent follows from `best_number` and the drag curve",
                ));
            }
            let x1 = match (o.best_number, cloud) {
                (Some(_), Some(_)) => {
                    return Err(invalid(
                        "best_number",
                        "is set by the cloud options (the crystal and the air): give one or the other",
                    ));
                }
                (Some(x), None) => x,
                (None, Some(c)) => c.problem.monomer_best_number(),
                (None, None) => {
                    return Err(invalid(
                        "best_number",
                        "is needed by the crossover fall speed: the monomer's Best number X₁ (or give the cloud options)",
                    ));
                }
            };
            FallSpeed::crossover(x1, drag_curve(o)?)
                .map_err(|e| invalid("best_number", e.to_string()))
        }
        other => Err(usage(format!(
            "unknown fall speed '{other}' (expected power or crossover)"
        ))),
    }
}

/// How the mean field's sizes follow from its masses: D/ℓ = m^{1/d_f}
/// (the model's own radius, r = m^{1/d_f}, is the maximum dimension over
/// the monomer's), or a fitted m = a (D/ℓ)^b (masses in monomer units,
/// lengths in rod lengths).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SizeOfMass {
    /// D/ℓ = m^{1/d_f}.
    Model {
        /// The kernel's fractal dimension.
        df: f64,
    },
    /// m = a (D/ℓ)^b, fitted on a particle run's projections.
    Fitted {
        /// The prefactor a (monomer masses per rod length^b).
        a: f64,
        /// The exponent b.
        b: f64,
    },
}

impl SizeOfMass {
    /// D/ℓ of a cluster of mass `m` (monomer units).
    pub fn size(&self, m: f64) -> f64 {
        match *self {
            SizeOfMass::Model { df } => m.powf(1.0 / df),
            SizeOfMass::Fitted { a, b } => (m / a).powf(1.0 / b),
        }
    }
}

/// The relation m = a (D/ℓ)^b fitted on the projections of a particle run
/// directory (mass in monomer units, D the maximum projected dimension in
/// rod lengths), for the mean field's size spectrum.
pub fn size_from_particle_run(dir: &std::path::Path) -> Result<SizeOfMass> {
    let data = crate::RunData::load(dir)?;
    let crate::run_dir::EngineMeta::Particles(meta) = &data.meta.engine else {
        return Err(usage(format!(
            "{} is not a particle run: the mass–dimension relation is fitted on the particles' projections",
            dir.display()
        )));
    };
    let unit = meta.parameters.mass_unit();
    let empty = crate::run_dir::ProjectionTable::default();
    let p = data.particles.as_ref().map_or(&empty, |p| &p.projections);
    size_from_projections(p, unit)
        .map_err(|e| usage(format!("{}: the mass–dimension fit: {e}", dir.display())))
}

/// The relation m = a (D/ℓ)^b fitted on projections (mass in rod length
/// over `unit` monomer units, D_max in rod lengths).
fn size_from_projections(
    p: &crate::run_dir::ProjectionTable,
    unit: f64,
) -> std::result::Result<SizeOfMass, smolsed_cloud::CloudError> {
    let samples: Vec<(f64, f64)> = (0..p.len())
        .filter(|&k| p.d_max[k] > 0.0)
        .map(|k| (p.mass[k] / unit, p.d_max[k]))
        .collect();
    let fit = smolsed_cloud::fit_mass_dimension(&samples)?;
    Ok(SizeOfMass::Fitted {
        a: fit.relation.a,
        b: fit.relation.b,
    })
}

/// The output index of every projection: per run, its distinct times in
/// order are the outputs 0, 1, … (each run reaches an s-value at its own t).
pub(crate) fn projection_outputs(p: &crate::run_dir::ProjectionTable) -> Vec<usize> {
    let mut times: std::collections::BTreeMap<usize, Vec<f64>> = Default::default();
    for k in 0..p.len() {
        let t = times.entry(p.run[k]).or_default();
        if !t.contains(&p.t[k]) {
            t.push(p.t[k]);
        }
    }
    for t in times.values_mut() {
        t.sort_by(f64::total_cmp);
    }
    (0..p.len())
        .map(|k| {
            let t = &times[&p.run[k]];
            t.iter().position(|&x| x == p.t[k]).unwrap_or(usize::MAX)
        })
        .collect()
}

/// The fall-speed law and fractal dimension of a kernel engine's kernel:
/// the diffsed kernel's power law, the crossover kernel's law; `None` for
/// the test kernels and a user's, which have no fall speed.
pub fn kernel_law(kernel: &crate::run_dir::KernelChoice) -> Option<(FallSpeed, f64)> {
    use crate::run_dir::KernelChoice;
    match kernel {
        KernelChoice::Builtin(smolsed_kernel::BuiltinKernel::Diffsed { alpha, df }) => {
            Some((FallSpeed::Power { alpha: *alpha }, *df))
        }
        KernelChoice::Crossover(k) => Some((k.law(), k.df())),
        _ => None,
    }
}

/// Adds to a kernel engine's run what follows from its fall speed and its
/// cloud: `fall_speed.csv` along the masses of the last output's bins (the
/// largest grid), and
/// for a physical run the time in seconds (`t_s` of moments.csv),
/// `bulk.csv` and `spectrum.csv`.
pub fn add_kernel_run_tables(
    data: &mut crate::RunData,
    setup: &crate::problem::KernelSetup,
) -> Result<()> {
    let Some((law, df)) = kernel_law(&setup.kernel) else {
        return Ok(());
    };
    let d = &data.distribution;
    let last = d.t.last().copied();
    let points: Vec<(f64, f64)> = (0..d.len())
        .filter(|&r| Some(d.t[r]) == last)
        .map(|r| (d.m[r], d.m[r].powf(1.0 / df)))
        .collect();
    let cloud = setup.cloud.as_ref();
    let size = match cloud.and_then(|c| c.md_from.as_ref()) {
        Some(dir) => size_from_particle_run(dir)?,
        None => SizeOfMass::Model { df },
    };
    data.extra.insert(
        "fall_speed.csv".into(),
        fall_speed_table(&law, &points, cloud, Some(size)),
    );
    if let Some(c) = cloud {
        data.moments.t_s = Some(data.moments.t.iter().map(|t| t * c.units.time_s).collect());
        let (bulk, spectrum) = mean_field_tables(data, c, &law, df, size);
        data.extra.insert("bulk.csv".into(), bulk);
        data.extra.insert("spectrum.csv".into(), spectrum);
    }
    Ok(())
}

/// `fall_speed.csv`: the law along `(m, r)` points (the engine's masses
/// and drag lengths) — `m,r,best_number,reynolds,v,alpha_local` in model
/// units, with `m_kg,d_m,v_m_s` in SI for a physical run (`d` the maximum
/// dimension, ℓ × the model's size of the mass).
pub fn fall_speed_table(
    law: &FallSpeed,
    points: &[(f64, f64)],
    cloud: Option<&Cloud>,
    size: Option<SizeOfMass>,
) -> crate::run_dir::NamedTable {
    let flow = cloud.map(|c| c.problem.monomer_flow());
    let rows = smolsed_kernel::fall_speed_table(law, points, flow);
    let mut names = vec!["m", "r", "best_number", "reynolds", "v", "alpha_local"];
    if cloud.is_some() {
        names.extend(["m_kg", "d_m", "v_m_s"]);
    }
    let mut t = crate::run_dir::NamedTable::with_columns(&names);
    for r in rows {
        let mut row = vec![r.m, r.r, r.best_number, r.reynolds, r.v, r.alpha_local];
        if let Some(c) = cloud {
            let u = &c.units;
            let d = size.map_or(f64::NAN, |s| s.size(r.m)) * u.length_m;
            row.extend([r.m * u.mass_kg, d, r.v * u.speed_m_per_s]);
        }
        t.push(&row);
    }
    t
}

/// The SI tables of a mean-field run (ODE, MC) of a physical problem, from
/// its moments and distribution: `bulk.csv`, one row per output — `t,t_s`,
/// the number concentration `n_m3` (m⁻³), the ice water content `iwc_kg_m3`
/// (kg m⁻³) — M0 and M1 in SI, exact for both engines — the mass-weighted
/// mean diameter `d_mass_m` (m) and fall speed `v_mass_m_s` (m s⁻¹) over the
/// written bins, the sedimentation flux of ice mass `flux_kg_m2_s` = IWC ×
/// `v_mass_m_s` (kg m⁻² s⁻¹) — and `spectrum.csv`, one row per (output, bin): `t,t_s`,
/// `d_lo_m,d_hi_m,d_m` (m, the bin's maximum dimensions) and `dndd_m4`
/// (dN/dD, m⁻⁴). A bin's clusters have its mean mass (the ODE's Galerkin
/// mean, else the pivot), maximum dimension ℓ × `size`, fall speed
/// V(m)/m^{1/d_f} × the speed unit.
pub fn mean_field_tables(
    data: &crate::RunData,
    cloud: &Cloud,
    law: &FallSpeed,
    df: f64,
    size: SizeOfMass,
) -> (crate::run_dir::NamedTable, crate::run_dir::NamedTable) {
    let u = &cloud.units;
    let mut bulk = crate::run_dir::NamedTable::with_columns(&BULK_COLUMNS);
    let mut spectrum = crate::run_dir::NamedTable::with_columns(&SPECTRUM_COLUMNS);
    let d = &data.distribution;
    let mut r = 0;
    for (k, &t) in data.moments.t.iter().enumerate() {
        let (mut mass, mut md, mut mv) = (0.0, 0.0, 0.0);
        while r < d.len() && d.t[r] == t {
            let m = d.mean_mass.as_ref().map_or(d.m[r], |v| v[r]);
            let m = if m.is_finite() && m > 0.0 { m } else { d.m[r] };
            let count = d.count[r];
            let size_m = size.size(m) * u.length_m;
            let v = law.speed(m, m.powf(1.0 / df)) * u.speed_m_per_s;
            mass += count * m;
            md += count * m * size_m;
            mv += count * m * v;
            let (lo, hi) = (size.size(d.m_lo[r].max(0.5)), size.size(d.m_hi[r]));
            let (lo, hi) = (lo * u.length_m, hi * u.length_m);
            spectrum.push(&[
                t,
                t * u.time_s,
                lo,
                hi,
                size_m,
                count * u.number_per_m3 / (hi - lo),
            ]);
            r += 1;
        }
        bulk.push(&bulk_row(data, k, u, mass, md, mv));
    }
    (bulk, spectrum)
}

/// Factor-2 bins of cluster mass for a particle run's `fall_speed.csv`:
/// bin k holds masses in [2^k, 2^{k+1}) (monomer units).
fn mass_bin(m: f64) -> i32 {
    m.log2().floor() as i32
}

/// Adds to a particle run what follows from its fall speed and its cloud:
/// `fall_speed.csv` along the factor-2 bins of the cluster masses recorded
/// in `clusters.csv` (m the bin's mean mass in monomer units, r its mean
/// R_g in rod lengths, the law in monomer mass units: for rods the
/// engine's own, for rosettes the same up to a constant factor of speed),
/// and for a physical run `t_s` in moments.csv, `bulk.csv` (as for the
/// mean field; the mass-weighted mean diameter over the projections'
/// maximum dimensions D_max, the mass-weighted fall speed from each
/// projected cluster's mass-bin speed) and `spectrum.csv` (dN/dD of the
/// projections' D_max in bins of a factor √2, per unit volume of the
/// runs' total volume).
pub fn add_particle_run_tables(
    data: &mut crate::RunData,
    plan: &crate::problem::ParticleProblem,
) -> Result<()> {
    let Some(p) = data.particles.as_ref() else {
        return Ok(());
    };
    let unit = plan.mass_unit();
    let law = plan.law();
    // mean mass and R_g per factor-2 bin of the recorded clusters
    let mut bins: std::collections::BTreeMap<i32, (f64, f64, f64)> = Default::default();
    let c = &p.clusters;
    for k in 0..c.mass.len() {
        let m = c.mass[k] / unit;
        if m > 0.0 && c.rg[k] > 0.0 {
            let e = bins.entry(mass_bin(m)).or_default();
            *e = (e.0 + 1.0, e.1 + m, e.2 + c.rg[k]);
        }
    }
    let points: Vec<(f64, f64)> = bins.values().map(|&(n, m, r)| (m / n, r / n)).collect();
    let cloud = plan.cloud.as_deref();
    let size = size_from_projections(&p.projections, unit).ok();
    let table = fall_speed_table(&law, &points, cloud, size);
    let speed_of_bin: std::collections::BTreeMap<i32, f64> = points
        .iter()
        .map(|&(m, r)| (mass_bin(m), law.speed(m, r)))
        .collect();
    data.extra.insert("fall_speed.csv".into(), table);
    let Some(cloud) = cloud else {
        return Ok(());
    };
    let u = &cloud.units;
    data.moments.t_s = Some(data.moments.t.iter().map(|t| t * u.time_s).collect());
    let volume = plan.volume() * plan.runs as f64;
    let (bulk, spectrum) = particle_si_tables(data, u, unit, volume, &speed_of_bin);
    data.extra.insert("bulk.csv".into(), bulk);
    data.extra.insert("spectrum.csv".into(), spectrum);
    Ok(())
}

/// `bulk.csv` and `spectrum.csv` of a physical particle run from its
/// moments and projections (see [`add_particle_run_tables`]).
fn particle_si_tables(
    data: &crate::RunData,
    u: &Units,
    unit: f64,
    volume: f64,
    speed_of_bin: &std::collections::BTreeMap<i32, f64>,
) -> (crate::run_dir::NamedTable, crate::run_dir::NamedTable) {
    let mut bulk = crate::run_dir::NamedTable::with_columns(&BULK_COLUMNS);
    let mut spectrum = crate::run_dir::NamedTable::with_columns(&SPECTRUM_COLUMNS);
    let proj = &data.particles.as_ref().expect("a particle run").projections;
    let speed = |m: f64| {
        let k = mass_bin(m);
        speed_of_bin
            .range(..=k)
            .next_back()
            .or_else(|| speed_of_bin.range(k..).next())
            .map_or(f64::NAN, |(_, v)| *v)
    };
    let output = projection_outputs(proj);
    for (k, &t) in data.moments.t.iter().enumerate() {
        let rows: Vec<usize> = (0..proj.len())
            .filter(|&r| output[r] == k && proj.d_max[r] > 0.0)
            .collect();
        let (mut mass, mut md, mut mv) = (0.0, 0.0, 0.0);
        for &r in &rows {
            let m = proj.mass[r] / unit;
            mass += m;
            md += m * proj.d_max[r] * u.length_m;
            mv += m * speed(m) * u.speed_m_per_s;
        }
        bulk.push(&bulk_row(data, k, u, mass, md, mv));
        let d: Vec<f64> = rows.iter().map(|&r| proj.d_max[r]).collect();
        let lo = d.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = d.iter().copied().fold(0.0, f64::max);
        if !(lo.is_finite() && hi >= lo) {
            continue;
        }
        let n_bins = ((hi / lo).log2() * 2.0).floor() as usize + 1;
        let mut counts = vec![0.0; n_bins];
        for x in &d {
            let b = (((x / lo).log2() * 2.0).floor() as usize).min(n_bins - 1);
            counts[b] += 1.0;
        }
        for (b, n) in counts.iter().enumerate() {
            let (a, z) = (
                lo * 2f64.powf(b as f64 / 2.0),
                lo * 2f64.powf((b + 1) as f64 / 2.0),
            );
            let (a, z) = (a * u.length_m, z * u.length_m);
            spectrum.push(&[
                t,
                t * u.time_s,
                a,
                z,
                (a * z).sqrt(),
                n / volume * u.number_per_m3 / (z - a),
            ]);
        }
    }
    (bulk, spectrum)
}

/// One row of `bulk.csv` at output `k`: N and the ice water content from
/// the moments, the mass-weighted D and v from the sums `mass` = Σ m,
/// `md` = Σ m D, `mv` = Σ m v over the output's clusters, the flux IWC × v.
fn bulk_row(data: &crate::RunData, k: usize, u: &Units, mass: f64, md: f64, mv: f64) -> [f64; 7] {
    let t = data.moments.t[k];
    let iwc = data.moments.m1[k] * u.mass_kg * u.number_per_m3;
    [
        t,
        t * u.time_s,
        data.moments.m0[k] * u.number_per_m3,
        iwc,
        md / mass,
        mv / mass,
        iwc * mv / mass,
    ]
}

/// The columns of `bulk.csv`.
const BULK_COLUMNS: [&str; 7] = [
    "t",
    "t_s",
    "n_m3",
    "iwc_kg_m3",
    "d_mass_m",
    "v_mass_m_s",
    "flux_kg_m2_s",
];

/// The columns of `spectrum.csv`.
const SPECTRUM_COLUMNS: [&str; 6] = ["t", "t_s", "d_lo_m", "d_hi_m", "d_m", "dndd_m4"];

/// The most whole masses a size-spectrum start may span (the largest size
/// over the monomer's): a million points, far past any measured spectrum
/// (1 cm aggregates of 10 µm columns are 10³ monomers in length).
pub const SPECTRUM_START_MAX_MASS: f64 = 1e6;

/// A size-spectrum table in SI (`init_file` of a physical run: `D [m],dNdD
/// [m^-4]` or `m [kg],n [m^-3 kg^-1]`, the header's units converted), read
/// and checked row by row.
pub fn read_spectrum_file(path: &std::path::Path) -> Result<smolsed_cloud::Spectrum> {
    // a file that cannot be read is bad input, as a malformed one is
    let text = std::fs::read_to_string(path)
        .map_err(|e| invalid("init_file", format!("cannot read {}: {e}", path.display())))?;
    smolsed_cloud::Spectrum::from_csv(&text).map_err(|e| {
        // a header error names the accepted headers itself
        let hint = if matches!(e, smolsed_cloud::CloudError::TableHeader { .. }) {
            ""
        } else {
            " (a physical run reads its start as a size spectrum in SI, headed 'D [m],dNdD [m^-4]' or 'm [kg],n [m^-3 kg^-1]')"
        };
        invalid("init_file", format!("{}: {e}{hint}", path.display()))
    })
}

/// A size spectrum given as arrays in a physical run (`init=(D, dNdD)`
/// from Python): D in m, dN/dD in m⁻⁴, checked row by row as a table file.
pub fn spectrum_arrays(points: &[(f64, f64)]) -> Result<smolsed_cloud::Spectrum> {
    smolsed_cloud::Spectrum::table(smolsed_cloud::Variable::Diameter, points).map_err(|e| {
        invalid(
            "init",
            format!("the size spectrum (arrays D in m, dN/dD in m^-4): {e}"),
        )
    })
}

/// The start of a physical run from a size spectrum: whole masses k ≥ 1 (in
/// monomer masses) and their numbers per unit volume in the run's units
/// (`cloud.units`), conserving number and mass exactly: the part of the
/// spectrum between k and k + 1, of number N and mass M, is shared as
/// (k + 1) N − M at k and M − k N at k + 1 (each ≥ 0, as k ≤ m ≤ k + 1).
/// A spectrum in D maps to masses by the monomer habit's m ∝ D
/// ([`Crystal::mass_dimension`]: crystals of the monomer's width and habit,
/// of length D). A spectrum with number below the monomer's size (the
/// model's smallest particle) or spanning more than
/// [`SPECTRUM_START_MAX_MASS`] monomer masses is refused with its numbers
/// and `path`, the file it came from, as a bad `param` (`init_file`, or
/// `init` for arrays). A table that starts above the
/// monomer's size shares its first interval's number with the masses
/// around it, as any other (a table from 1.5 monomer sizes puts some at 1).
pub fn spectrum_start(
    spectrum: &smolsed_cloud::Spectrum,
    cloud: &Cloud,
    path: &std::path::Path,
    param: &'static str,
) -> Result<Vec<(f64, f64)>> {
    let relation = match spectrum.variable() {
        smolsed_cloud::Variable::Diameter => Some(cloud.problem.crystal.mass_dimension()),
        smolsed_cloud::Variable::Mass => None,
    };
    let model = spectrum
        .in_model_units(relation, &cloud.units)
        .map_err(|e| invalid(param, e.to_string()))?;
    let (unit, name) = match spectrum.variable() {
        smolsed_cloud::Variable::Diameter => (cloud.problem.crystal.max_dimension(), "size D"),
        smolsed_cloud::Variable::Mass => (cloud.units.mass_kg, "mass"),
    };
    let (lo, hi) = spectrum.support();
    let total = model.total_number();
    let below = model.number_in(0.0, 1.0);
    if below > 1e-12 * total {
        return Err(invalid(
            param,
            format!(
                "{}: {:.3}% of the spectrum's number lies below the monomer's {name} {unit:.4e} (SI), which is the model's smallest particle: start the table there (its first row is at {lo:.4e})",
                path.display(),
                100.0 * below / total
            ),
        ));
    }
    let top = (hi / unit).ceil();
    if top.is_nan() || top > SPECTRUM_START_MAX_MASS {
        return Err(invalid(
            param,
            format!(
                "{}: the spectrum reaches {hi:.4e} (SI), {top:.3e} monomer masses, more than {SPECTRUM_START_MAX_MASS:e}",
                path.display()
            ),
        ));
    }
    let top = top.max(1.0) as usize;
    let mut n = vec![0.0; top + 1];
    for k in 1..top {
        let x = k as f64;
        let (count, mass) = (model.number_in(x, x + 1.0), model.mass_in(x, x + 1.0));
        n[k - 1] += ((x + 1.0) * count - mass).max(0.0);
        n[k] += (mass - x * count).max(0.0);
    }
    Ok(n.into_iter()
        .enumerate()
        .filter(|&(_, c)| c > 0.0)
        .map(|(k, c)| ((k + 1) as f64, c))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::Measure;

    fn cirrus() -> RunOptions {
        RunOptions {
            temperature: Some(Measure(228.15)),
            pressure: Some(Measure(30000.0)),
            monomer: Some("rosettes".into()),
            monomer_length: Some(Measure(100e-6)),
            monomer_width: Some(Measure(30e-6)),
            number: Some(Measure(1e4)),
            duration: Some(Measure(1800.0)),
            ..Default::default()
        }
    }

    /// The cloud's factors are smolsed_cloud's, the duration's outputs
    /// every sixth of it in the model's time, and the law the crossover of
    /// the monomer's Best number.
    #[test]
    fn a_cirrus_cloud_maps_onto_the_model() {
        let c = Cloud::resolve(&cirrus(), Engine::Ode).unwrap().unwrap();
        let p = c.problem;
        assert_eq!(c.units, p.units(Frame::MeanField, 1.0));
        let t = c.output_times().unwrap();
        assert_eq!(t.len(), DURATION_OUTPUTS);
        assert!((t[5] * c.units.time_s / 1800.0 - 1.0).abs() < 1e-15);
        let law = fall_speed(&cirrus(), Some(&c), 0.55).unwrap();
        assert_eq!(law, p.crossover());
        // the air of the gas law and Sutherland's law at −45 °C, 300 hPa
        assert!((p.air.density - 30000.0 / (287.05 * 228.15)).abs() < 1e-12);
        let particles = Cloud::resolve(&cirrus(), Engine::Particles)
            .unwrap()
            .unwrap();
        assert_eq!(particles.units, p.units(Frame::Particles, 1.0));
    }

    #[test]
    fn an_incomplete_cloud_is_refused_naming_what_is_missing() {
        let o = RunOptions {
            number: None,
            ..cirrus()
        };
        let e = Cloud::resolve(&o, Engine::Ode).unwrap_err().to_string();
        assert!(e.starts_with("number is needed"), "{e}");
        let o = RunOptions {
            temperature: None,
            ..cirrus()
        };
        assert!(Cloud::resolve(&o, Engine::Ode).is_err());
        assert!(
            Cloud::resolve(&RunOptions::default(), Engine::Ode)
                .unwrap()
                .is_none()
        );
        let e = fall_speed(
            &RunOptions {
                fall_speed: Some("crossover".into()),
                ..Default::default()
            },
            None,
            0.55,
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("best_number is needed"), "{e}");
        let e = fall_speed(
            &RunOptions {
                fall_speed: Some("crossover".into()),
                alpha: Some(0.5),
                best_number: Some(10.0),
                ..Default::default()
            },
            None,
            0.5,
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("alpha is the power law's exponent"), "{e}");
    }
}
