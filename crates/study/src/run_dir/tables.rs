//! The tables of a run directory, column by column, with their CSV writers
//! (the exact formats of the files) and readers (by column name, so a file
//! with its columns in another order, or with more columns, reads the same).
//!
//! Every table is a list of typed [`Column`]s, each with the [`Format`] its
//! file writes it in: [`write_csv`] writes the file from them, and
//! [`Column::as_written`] gives the values the file holds (integers as
//! integers, numbers rounded to the file's digits) without writing it, so
//! a front end's arrays equal the file's to the last digit by construction.

use crate::error::{Result, usage};
use std::borrow::Cow;
use std::io::Write;
use std::path::Path;

/// How a column's values are written in its CSV file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scientific notation with this many digits after the point
    /// (`{:.12e}`: 13 significant digits).
    Sci(usize),
    /// The shortest text that reads back as the same number (`{}`).
    Shortest,
}

/// The values of one column, as the table holds them.
#[derive(Debug, Clone, PartialEq)]
pub enum Values<'a> {
    /// Real numbers, written in a [`Format`].
    Float(Cow<'a, [f64]>, Format),
    /// Whole numbers ≥ 0 (indices and counts), written as integers.
    Integer(Cow<'a, [usize]>),
}

/// One column of a table: its name in the file's header and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Column<'a> {
    /// The header's name (`t`, `bin`, `count`, …).
    pub name: &'static str,
    /// The values, row by row.
    pub values: Values<'a>,
}

/// A column's values as its file holds them.
#[derive(Debug, Clone, PartialEq)]
pub enum Written {
    /// Real numbers rounded to the file's digits (exactly what parsing the
    /// file's text gives).
    Float(Vec<f64>),
    /// Whole numbers.
    Integer(Vec<i64>),
}

impl<'a> Column<'a> {
    /// A column of real numbers written in `format`.
    pub fn float(name: &'static str, values: impl Into<Cow<'a, [f64]>>, format: Format) -> Self {
        Column {
            name,
            values: Values::Float(values.into(), format),
        }
    }

    /// A column of whole numbers.
    pub fn integer(name: &'static str, values: impl Into<Cow<'a, [usize]>>) -> Self {
        Column {
            name,
            values: Values::Integer(values.into()),
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        match &self.values {
            Values::Float(v, _) => v.len(),
            Values::Integer(v) => v.len(),
        }
    }

    /// True with no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes row `r`'s value as the file does.
    fn write_value(&self, w: &mut dyn Write, r: usize) -> std::io::Result<()> {
        match &self.values {
            Values::Float(v, Format::Sci(p)) => write!(w, "{:.*e}", *p, v[r]),
            Values::Float(v, Format::Shortest) => write!(w, "{}", v[r]),
            Values::Integer(v) => write!(w, "{}", v[r]),
        }
    }

    /// The values the file holds: integers as they are, real numbers
    /// rounded to the digits written (formatted and read back, which is
    /// the exact decimal rounding; the shortest format is exact already).
    pub fn as_written(&self) -> Written {
        match &self.values {
            Values::Integer(v) => Written::Integer(v.iter().map(|&i| i as i64).collect()),
            Values::Float(v, Format::Shortest) => Written::Float(v.to_vec()),
            Values::Float(v, Format::Sci(p)) => {
                let mut text = String::with_capacity(32);
                Written::Float(
                    v.iter()
                        .map(|&x| {
                            use std::fmt::Write as _;
                            text.clear();
                            let _ = write!(text, "{:.*e}", *p, x);
                            text.parse().unwrap_or(x)
                        })
                        .collect(),
                )
            }
        }
    }
}

impl Written {
    /// Number of rows.
    pub fn len(&self) -> usize {
        match self {
            Written::Float(v) => v.len(),
            Written::Integer(v) => v.len(),
        }
    }

    /// True with no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Writes a table as CSV: the header of the columns' names, then one line
/// per row. Every column must have the same length.
pub fn write_csv(w: &mut dyn Write, columns: &[Column]) -> std::io::Result<()> {
    let names: Vec<&str> = columns.iter().map(|c| c.name).collect();
    writeln!(w, "{}", names.join(","))?;
    let rows = columns.first().map_or(0, Column::len);
    debug_assert!(columns.iter().all(|c| c.len() == rows), "ragged table");
    for r in 0..rows {
        for (k, c) in columns.iter().enumerate() {
            if k > 0 {
                w.write_all(b",")?;
            }
            c.write_value(w, r)?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Means and moments are written to 13 significant digits.
const MEANS: Format = Format::Sci(12);
/// Standard errors (and the lost mass) to 7.
const ERRORS: Format = Format::Sci(6);
/// The particles' times and lengths to 10.
const GEOMETRY: Format = Format::Sci(9);

/// `moments.csv`: one row per output. Every engine writes `t,m0,m1,m2,s`
/// (time, number, mass and second moment per unit volume, s = M2/M1); the
/// ODE adds `m3,lost_mass` (third moment, mass formed past the grid's top),
/// the ensembles (MC, particles) the standard errors over runs
/// `m0_se,m1_se,m2_se,s_se,t_se`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Moments {
    /// Time of each output.
    pub t: Vec<f64>,
    /// M0, the number of clusters per unit volume.
    pub m0: Vec<f64>,
    /// M1, the mass per unit volume.
    pub m1: Vec<f64>,
    /// M2.
    pub m2: Vec<f64>,
    /// s = M2/M1 (the ensembles: the mean over runs of each run's s).
    pub s: Vec<f64>,
    /// M3 (ODE).
    pub m3: Option<Vec<f64>>,
    /// Mass per unit volume formed past the grid's top (ODE).
    pub lost_mass: Option<Vec<f64>>,
    /// Standard errors over runs (ensembles).
    pub se: Option<MomentErrors>,
    /// The time in seconds (a physical run: t × the time unit of run.json's
    /// `units`).
    pub t_s: Option<Vec<f64>>,
}

/// Standard errors of the ensemble means of [`Moments`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MomentErrors {
    /// Of M0.
    pub m0: Vec<f64>,
    /// Of M1.
    pub m1: Vec<f64>,
    /// Of M2.
    pub m2: Vec<f64>,
    /// Of s.
    pub s: Vec<f64>,
    /// Of the time at which each output (s-value) was reached.
    pub t: Vec<f64>,
}

/// `distribution.csv`: one row per (output, bin): `t,bin,m_lo,m_hi,m,count,density`
/// (bin edges and pivot in monomer masses, number per unit volume in the
/// bin, and per unit mass), then `mean_mass` (ODE: the mean mass of the
/// clusters in the bin) or `count_se` (ensembles: standard error of count).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DistributionTable {
    /// Time of the output each row belongs to.
    pub t: Vec<f64>,
    /// Bin index on the run's grid.
    pub bin: Vec<usize>,
    /// Lower edge.
    pub m_lo: Vec<f64>,
    /// Upper edge.
    pub m_hi: Vec<f64>,
    /// Pivot (bin centre).
    pub m: Vec<f64>,
    /// Number per unit volume in the bin.
    pub count: Vec<f64>,
    /// count / (m_hi − m_lo).
    pub density: Vec<f64>,
    /// Mean mass of the bin's clusters (ODE).
    pub mean_mass: Option<Vec<f64>>,
    /// Standard error of count over runs (ensembles).
    pub count_se: Option<Vec<f64>>,
}

/// `clusters.csv` (particles): every cluster formed,
/// `run,t,mass,rods,rg,r_enc,parent_a,parent_b` (mass, radii and the parents'
/// masses in rod length).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClusterTable {
    /// Run of the ensemble.
    pub run: Vec<usize>,
    /// Time of the collision that formed it.
    pub t: Vec<f64>,
    /// Total rod length.
    pub mass: Vec<f64>,
    /// Number of rods.
    pub rods: Vec<usize>,
    /// Radius of gyration.
    pub rg: Vec<f64>,
    /// Enclosing radius about the centre of mass.
    pub r_enc: Vec<f64>,
    /// Mass of the first parent.
    pub parent_a: Vec<f64>,
    /// Mass of the second parent.
    pub parent_b: Vec<f64>,
}

/// `projections.csv` (particles): one random projection of every cluster
/// present at each output, `run,t,cluster,mass,d_max,d_width,aspect` (D, D_w ⊥
/// D, D_w/D; lengths in rod length).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProjectionTable {
    /// Run of the ensemble.
    pub run: Vec<usize>,
    /// Time of the output.
    pub t: Vec<f64>,
    /// Index of the cluster among the live ones at that output.
    pub cluster: Vec<usize>,
    /// Mass in rod length.
    pub mass: Vec<f64>,
    /// Maximum dimension D of the projected image.
    pub d_max: Vec<f64>,
    /// Extent D_w perpendicular to D.
    pub d_width: Vec<f64>,
    /// D_w/D (0 for a point).
    pub aspect: Vec<f64>,
}

/// `samples.csv` (particles): rod end points of the largest clusters,
/// `run,t,cluster,mass,rod,x1,y1,z1,x2,y2,z2`, in the frame of their
/// projection in `projections.csv`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SampleTable {
    /// Run of the ensemble.
    pub run: Vec<usize>,
    /// Time of the output.
    pub t: Vec<f64>,
    /// Index of the cluster (joins with `projections.csv`).
    pub cluster: Vec<usize>,
    /// Its mass in rod length.
    pub mass: Vec<f64>,
    /// Index of the rod in the cluster.
    pub rod: Vec<usize>,
    /// First end (x, y, z).
    pub a: Vec<[f64; 3]>,
    /// Second end.
    pub b: Vec<[f64; 3]>,
}

impl Moments {
    /// Number of outputs.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True with no outputs.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The columns of `moments.csv`, in the file's order.
    pub fn columns(&self) -> Vec<Column<'_>> {
        let mut c = vec![
            Column::float("t", &self.t[..], MEANS),
            Column::float("m0", &self.m0[..], MEANS),
            Column::float("m1", &self.m1[..], MEANS),
            Column::float("m2", &self.m2[..], MEANS),
            Column::float("s", &self.s[..], MEANS),
        ];
        if let Some(m3) = &self.m3 {
            c.push(Column::float("m3", &m3[..], MEANS));
        }
        if let Some(l) = &self.lost_mass {
            c.push(Column::float("lost_mass", &l[..], ERRORS));
        }
        if let Some(se) = &self.se {
            c.extend([
                Column::float("m0_se", &se.m0[..], ERRORS),
                Column::float("m1_se", &se.m1[..], ERRORS),
                Column::float("m2_se", &se.m2[..], ERRORS),
                Column::float("s_se", &se.s[..], ERRORS),
                Column::float("t_se", &se.t[..], ERRORS),
            ]);
        }
        if let Some(t) = &self.t_s {
            c.push(Column::float("t_s", &t[..], MEANS));
        }
        c
    }

    /// Writes `moments.csv`.
    pub fn write(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_csv(w, &self.columns())
    }

    /// Reads `moments.csv` by column name.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_csv(&Csv::read(path)?)
    }

    /// The table from its columns read by name, with the reader's checks.
    pub fn from_csv(t: &Csv) -> Result<Self> {
        let path = t.path();
        let se = if t.has("m0_se") {
            Some(MomentErrors {
                m0: t.f64("m0_se")?,
                m1: t.f64("m1_se")?,
                m2: t.f64("m2_se")?,
                s: t.f64("s_se")?,
                t: t.f64("t_se")?,
            })
        } else {
            None
        };
        let m = Moments {
            t: t.f64("t")?,
            m0: t.f64("m0")?,
            m1: t.f64("m1")?,
            m2: t.f64("m2")?,
            s: t.f64("s")?,
            m3: t.f64_opt("m3")?,
            lost_mass: t.f64_opt("lost_mass")?,
            se,
            t_s: t.f64_opt("t_s")?,
        };
        check_range(path, "t", &m.t, 0.0, false)?;
        check_range(path, "m0", &m.m0, 0.0, false)?;
        check_range(path, "m1", &m.m1, 0.0, true)?;
        check_range(path, "m2", &m.m2, 0.0, true)?;
        check_range(path, "s", &m.s, 0.0, true)?;
        Ok(m)
    }
}

impl DistributionTable {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True with no rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Appends one row.
    pub fn push(&mut self, t: f64, bin: usize, bin_def: &smolsed_kernel::Bin, count: f64) {
        self.t.push(t);
        self.bin.push(bin);
        self.m_lo.push(bin_def.lo);
        self.m_hi.push(bin_def.hi);
        self.m.push(bin_def.pivot);
        self.count.push(count);
        self.density.push(count / bin_def.width());
    }

    /// The columns of `distribution.csv`, in the file's order.
    pub fn columns(&self) -> Vec<Column<'_>> {
        let mut c = vec![
            Column::float("t", &self.t[..], MEANS),
            Column::integer("bin", &self.bin[..]),
            Column::float("m_lo", &self.m_lo[..], MEANS),
            Column::float("m_hi", &self.m_hi[..], MEANS),
            Column::float("m", &self.m[..], MEANS),
            Column::float("count", &self.count[..], MEANS),
            Column::float("density", &self.density[..], MEANS),
        ];
        // an ODE run has the mean mass, an ensemble the counts' errors
        if let Some(v) = &self.mean_mass {
            c.push(Column::float("mean_mass", &v[..], MEANS));
        } else if let Some(v) = &self.count_se {
            c.push(Column::float("count_se", &v[..], ERRORS));
        }
        c
    }

    /// Writes `distribution.csv`.
    pub fn write(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_csv(w, &self.columns())
    }

    /// Reads `distribution.csv` by column name.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_csv(&Csv::read(path)?)
    }

    /// The table from its columns read by name, with the reader's checks.
    pub fn from_csv(t: &Csv) -> Result<Self> {
        let path = t.path();
        let d = DistributionTable {
            t: t.f64("t")?,
            bin: t.usize("bin")?,
            m_lo: t.f64("m_lo")?,
            m_hi: t.f64("m_hi")?,
            m: t.f64("m")?,
            count: t.f64("count")?,
            density: t.f64("density")?,
            mean_mass: t.f64_opt("mean_mass")?,
            count_se: t.f64_opt("count_se")?,
        };
        check_range(path, "t", &d.t, 0.0, false)?;
        check_range(path, "m_lo", &d.m_lo, 0.0, true)?;
        check_range(path, "count", &d.count, 0.0, false)?;
        check_range(path, "density", &d.density, 0.0, false)?;
        if let Some(r) = (0..d.len()).find(|&r| !(d.m_hi[r] > d.m_lo[r] && d.m_hi[r].is_finite())) {
            return Err(usage(format!(
                "{} data row {}, column m_hi: {} is not above m_lo = {}",
                path.display(),
                r + 1,
                d.m_hi[r],
                d.m_lo[r]
            )));
        }
        Ok(d)
    }

    /// The rows grouped by output time, in file order, as the analysis
    /// crate's distributions (`m` is the bins' mean mass where known, else
    /// the pivot).
    pub fn by_output(&self) -> Vec<smolsed_analysis::Distribution> {
        let mut out: Vec<smolsed_analysis::Distribution> = Vec::new();
        for r in 0..self.len() {
            let m = match &self.mean_mass {
                Some(v) if v[r].is_finite() => v[r],
                _ => self.m[r],
            };
            let bin = smolsed_analysis::BinCount {
                lo: self.m_lo[r],
                hi: self.m_hi[r],
                m,
                count: self.count[r],
            };
            match out.last_mut() {
                Some(d) if d.t == self.t[r] => d.bins.push(bin),
                _ => out.push(smolsed_analysis::Distribution {
                    t: self.t[r],
                    bins: vec![bin],
                }),
            }
        }
        out
    }
}

impl ClusterTable {
    /// Number of clusters.
    pub fn len(&self) -> usize {
        self.run.len()
    }

    /// True with no clusters.
    pub fn is_empty(&self) -> bool {
        self.run.is_empty()
    }

    /// Appends one record of run `run`.
    pub fn push(&mut self, run: usize, c: &smolsed_particles::ClusterRecord) {
        self.run.push(run);
        self.t.push(c.t);
        self.mass.push(c.mass);
        self.rods.push(c.rods);
        self.rg.push(c.rg);
        self.r_enc.push(c.r_enc);
        self.parent_a.push(c.parents.0);
        self.parent_b.push(c.parents.1);
    }

    /// The columns of `clusters.csv`, in the file's order (masses are
    /// written exactly, in the shortest form).
    pub fn columns(&self) -> Vec<Column<'_>> {
        vec![
            Column::integer("run", &self.run[..]),
            Column::float("t", &self.t[..], GEOMETRY),
            Column::float("mass", &self.mass[..], Format::Shortest),
            Column::integer("rods", &self.rods[..]),
            Column::float("rg", &self.rg[..], GEOMETRY),
            Column::float("r_enc", &self.r_enc[..], GEOMETRY),
            Column::float("parent_a", &self.parent_a[..], Format::Shortest),
            Column::float("parent_b", &self.parent_b[..], Format::Shortest),
        ]
    }

    /// Writes `clusters.csv`.
    pub fn write(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_csv(w, &self.columns())
    }

    /// Reads `clusters.csv` by column name. Only `run`, `mass` and `rg` are
    /// required (what the fractal dimension needs), so records made
    /// elsewhere can be analysed; a missing column reads as NaN (0 rods).
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_csv(&Csv::read(path)?)
    }

    /// The table from its columns read by name, with the reader's checks.
    pub fn from_csv(t: &Csv) -> Result<Self> {
        let path = t.path();
        let n = t.rows();
        let nan = || vec![f64::NAN; n];
        let c = ClusterTable {
            run: t.usize("run")?,
            t: t.f64_opt("t")?.unwrap_or_else(nan),
            mass: t.f64("mass")?,
            rods: if t.has("rods") {
                t.usize("rods")?
            } else {
                vec![0; n]
            },
            rg: t.f64("rg")?,
            r_enc: t.f64_opt("r_enc")?.unwrap_or_else(nan),
            parent_a: t.f64_opt("parent_a")?.unwrap_or_else(nan),
            parent_b: t.f64_opt("parent_b")?.unwrap_or_else(nan),
        };
        check_range(path, "mass", &c.mass, 0.0, true)?;
        check_range(path, "rg", &c.rg, 0.0, true)?;
        Ok(c)
    }

    /// The records as the analysis crate's (run, mass, R_g).
    pub fn records(&self) -> Vec<smolsed_analysis::ClusterRecord> {
        (0..self.len())
            .map(|r| smolsed_analysis::ClusterRecord {
                run: self.run[r],
                mass: self.mass[r],
                rg: self.rg[r],
            })
            .collect()
    }
}

impl ProjectionTable {
    /// Number of projections.
    pub fn len(&self) -> usize {
        self.run.len()
    }

    /// True with no projections.
    pub fn is_empty(&self) -> bool {
        self.run.is_empty()
    }

    /// The columns of `projections.csv`, in the file's order.
    pub fn columns(&self) -> Vec<Column<'_>> {
        vec![
            Column::integer("run", &self.run[..]),
            Column::float("t", &self.t[..], GEOMETRY),
            Column::integer("cluster", &self.cluster[..]),
            Column::float("mass", &self.mass[..], Format::Shortest),
            Column::float("d_max", &self.d_max[..], GEOMETRY),
            Column::float("d_width", &self.d_width[..], GEOMETRY),
            Column::float("aspect", &self.aspect[..], GEOMETRY),
        ]
    }

    /// Writes `projections.csv`.
    pub fn write(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_csv(w, &self.columns())
    }

    /// Reads `projections.csv` by column name.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_csv(&Csv::read(path)?)
    }

    /// The table from its columns read by name, with the reader's checks.
    pub fn from_csv(t: &Csv) -> Result<Self> {
        Ok(ProjectionTable {
            run: t.usize("run")?,
            t: t.f64("t")?,
            cluster: t.usize("cluster")?,
            mass: t.f64("mass")?,
            d_max: t.f64("d_max")?,
            d_width: t.f64("d_width")?,
            aspect: t.f64("aspect")?,
        })
    }
}

impl SampleTable {
    /// Number of rods.
    pub fn len(&self) -> usize {
        self.run.len()
    }

    /// True with no rods.
    pub fn is_empty(&self) -> bool {
        self.run.is_empty()
    }

    /// The columns of `samples.csv`, in the file's order (the end points'
    /// coordinates as columns `x1,y1,z1,x2,y2,z2`).
    pub fn columns(&self) -> Vec<Column<'_>> {
        let coordinate =
            |ends: &[[f64; 3]], k: usize| -> Vec<f64> { ends.iter().map(|e| e[k]).collect() };
        vec![
            Column::integer("run", &self.run[..]),
            Column::float("t", &self.t[..], GEOMETRY),
            Column::integer("cluster", &self.cluster[..]),
            Column::float("mass", &self.mass[..], Format::Shortest),
            Column::integer("rod", &self.rod[..]),
            Column::float("x1", coordinate(&self.a, 0), GEOMETRY),
            Column::float("y1", coordinate(&self.a, 1), GEOMETRY),
            Column::float("z1", coordinate(&self.a, 2), GEOMETRY),
            Column::float("x2", coordinate(&self.b, 0), GEOMETRY),
            Column::float("y2", coordinate(&self.b, 1), GEOMETRY),
            Column::float("z2", coordinate(&self.b, 2), GEOMETRY),
        ]
    }

    /// Writes `samples.csv`.
    pub fn write(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_csv(w, &self.columns())
    }

    /// Reads `samples.csv` by column name.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_csv(&Csv::read(path)?)
    }

    /// The table from its columns read by name, with the reader's checks.
    pub fn from_csv(t: &Csv) -> Result<Self> {
        let (x1, y1, z1) = (t.f64("x1")?, t.f64("y1")?, t.f64("z1")?);
        let (x2, y2, z2) = (t.f64("x2")?, t.f64("y2")?, t.f64("z2")?);
        Ok(SampleTable {
            run: t.usize("run")?,
            t: t.f64("t")?,
            cluster: t.usize("cluster")?,
            mass: t.f64("mass")?,
            rod: t.usize("rod")?,
            a: (0..x1.len()).map(|k| [x1[k], y1[k], z1[k]]).collect(),
            b: (0..x2.len()).map(|k| [x2[k], y2[k], z2[k]]).collect(),
        })
    }
}

/// Refuses a column whose values are not finite, or below `min` (with
/// `strict`, at or below): the file, the data row and the column are named.
fn check_range(path: &Path, name: &str, values: &[f64], min: f64, strict: bool) -> Result<()> {
    for (row, &v) in values.iter().enumerate() {
        let bad = !v.is_finite() || v < min || (strict && v <= min);
        if bad {
            let need = if strict {
                format!("a finite number > {min}")
            } else {
                format!("a finite number ≥ {min}")
            };
            return Err(usage(format!(
                "{} data row {}, column {name}: {v} is not {need}",
                path.display(),
                row + 1
            )));
        }
    }
    Ok(())
}

/// A CSV file read whole: its header and its records as text, columns
/// looked up by name.
pub struct Csv {
    path: std::path::PathBuf,
    headers: Vec<String>,
    records: Vec<csv::StringRecord>,
}

impl Csv {
    /// Reads `path`; a missing file or a malformed record is a usage error
    /// naming the file (and the data line).
    pub fn read(path: &Path) -> Result<Self> {
        let mut reader = csv::Reader::from_path(path)
            .map_err(|e| usage(format!("cannot read {}: {e}", path.display())))?;
        let headers = reader
            .headers()
            .map_err(|e| usage(format!("malformed {}: {e}", path.display())))?
            .iter()
            .map(String::from)
            .collect();
        let records = reader
            .records()
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|e| usage(format!("malformed {}: {e}", path.display())))?;
        Ok(Csv {
            path: path.to_path_buf(),
            headers,
            records,
        })
    }

    /// A table given as columns in memory, `(name, values)`, read as its
    /// file would be (`label` names it in errors): every number is held
    /// as its shortest text, which reads back as the same number, so the
    /// tables built from it hold exactly these values.
    pub fn from_columns(label: &Path, columns: &[(String, Written)]) -> Result<Self> {
        let rows = columns.first().map_or(0, |c| c.1.len());
        if let Some((name, c)) = columns.iter().find(|c| c.1.len() != rows) {
            return Err(usage(format!(
                "{}: column {name} has {} values and the first column {rows}",
                label.display(),
                c.len()
            )));
        }
        let records = (0..rows)
            .map(|r| {
                columns
                    .iter()
                    .map(|(_, c)| match c {
                        Written::Float(v) => v[r].to_string(),
                        Written::Integer(v) => v[r].to_string(),
                    })
                    .collect::<csv::StringRecord>()
            })
            .collect();
        Ok(Csv {
            path: label.to_path_buf(),
            headers: columns.iter().map(|c| c.0.clone()).collect(),
            records,
        })
    }

    /// The file it was read from (or the label of a table in memory).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the file has a column `name`.
    pub fn has(&self, name: &str) -> bool {
        self.headers.iter().any(|h| h == name)
    }

    /// Whether a column's name starts with `prefix` (a header with units,
    /// `D [um]`).
    pub fn has_prefix(&self, prefix: &str) -> bool {
        self.headers.iter().any(|h| h.starts_with(prefix))
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.records.len()
    }

    fn index(&self, name: &str) -> Result<usize> {
        self.headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| usage(format!("{} has no column '{name}'", self.path.display())))
    }

    /// The text of column `name`, row by row.
    pub fn text(&self, name: &str) -> Result<Vec<&str>> {
        let i = self.index(name)?;
        Ok(self
            .records
            .iter()
            .map(|r| r.get(i).unwrap_or(""))
            .collect())
    }

    fn parse<T: std::str::FromStr + Clone>(&self, name: &str, empty: Option<T>) -> Result<Vec<T>> {
        let i = self.index(name)?;
        self.records
            .iter()
            .enumerate()
            .map(|(line, r)| {
                let v = r.get(i).unwrap_or("");
                if v.is_empty()
                    && let Some(e) = &empty
                {
                    return Ok(e.clone());
                }
                v.parse::<T>().map_err(|_| {
                    usage(format!(
                        "malformed {} at data line {}",
                        self.path.display(),
                        line + 1
                    ))
                })
            })
            .collect()
    }

    /// Column `name` as numbers (an empty field reads as NaN).
    pub fn f64(&self, name: &str) -> Result<Vec<f64>> {
        self.parse(name, Some(f64::NAN))
    }

    /// Column `name` as numbers if the file has it.
    pub fn f64_opt(&self, name: &str) -> Result<Option<Vec<f64>>> {
        if self.has(name) {
            self.f64(name).map(Some)
        } else {
            Ok(None)
        }
    }

    /// Column `name` as non-negative integers.
    pub fn usize(&self, name: &str) -> Result<Vec<usize>> {
        self.parse(name, None)
    }
}

/// A table of named numeric columns, written with 13 significant digits
/// and read back by name: the files whose columns are data of the run
/// rather than its state (`fall_speed.csv`, the SI tables of a physical
/// run, `bulk.csv` and `spectrum.csv`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NamedTable {
    /// `(name, column)` in the file's order; all of one length.
    pub columns: Vec<(String, Vec<f64>)>,
}

impl NamedTable {
    /// A table of these column names, empty.
    pub fn with_columns(names: &[&str]) -> Self {
        NamedTable {
            columns: names.iter().map(|n| (n.to_string(), Vec::new())).collect(),
        }
    }

    /// Appends a row (one value per column, in order).
    pub fn push(&mut self, row: &[f64]) {
        assert_eq!(row.len(), self.columns.len(), "a row of the table's width");
        for ((_, col), &v) in self.columns.iter_mut().zip(row) {
            col.push(v);
        }
    }

    /// Rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |c| c.1.len())
    }

    /// True with no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column `name`, if the table has it.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|c| c.0 == name)
            .map(|c| c.1.as_slice())
    }

    /// Every column's values as the file holds them (13 significant
    /// digits, as [`write`](Self::write) writes them), by name.
    pub fn as_written(&self) -> Vec<(String, Written)> {
        self.columns
            .iter()
            .map(|(name, v)| (name.clone(), Column::float("", &v[..], MEANS).as_written()))
            .collect()
    }

    /// Writes the CSV file.
    pub fn write(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let names: Vec<&str> = self.columns.iter().map(|c| c.0.as_str()).collect();
        writeln!(w, "{}", names.join(","))?;
        for r in 0..self.len() {
            for (k, (_, col)) in self.columns.iter().enumerate() {
                if k > 0 {
                    w.write_all(b",")?;
                }
                write!(w, "{:.12e}", col[r])?;
            }
            writeln!(w)?;
        }
        Ok(())
    }

    /// Reads a CSV file of numeric columns.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_csv(&Csv::read(path)?)
    }

    /// The table of a parsed CSV file (every column numeric).
    pub fn from_csv(t: &Csv) -> Result<Self> {
        let columns = t
            .headers
            .iter()
            .map(|n| Ok((n.clone(), t.f64(n)?)))
            .collect::<Result<Vec<_>>>()?;
        Ok(NamedTable { columns })
    }
}
