//! `smolsed._core`: the Python extension over the smolsed library
//! (`crates/study`). The Python package `smolsed` (python/smolsed) gives
//! these functions their keyword signatures and docstrings and wraps
//! [`PyRunData`] as `smolsed.Run`; everything here is a thin translation:
//!
//! * keyword options → [`RunOptions`] (a callable `kernel` becomes a
//!   [`PyKernel`]), then the library's own validation and engines;
//! * a [`RunData`] → [`PyRunData`], whose tables are dictionaries of
//!   read-only numpy arrays built from the library's typed columns
//!   ([`Column::as_written`]: int64 and float64, the files' values), and
//!   back ([`RunData::from_columns`], for pickles and netCDF files);
//! * a [`Scan`] → [`PyScan`], whose points run here or in other processes;
//! * [`StudyError`] → the Python exception of its kind (`ValueError`,
//!   `FileExistsError`, `SolverError`, `KeyboardInterrupt`, `OSError`).
//!
//! Engines run on a worker thread with the GIL released, in a pool of the
//! threads asked for; the calling thread polls Python's signal handlers and
//! reports progress every 50 ms, so Ctrl-C stops a run within a second
//! (see [`run_stoppable`]).

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{
    PyFileExistsError, PyKeyError, PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyTypeError,
    PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use smolsed_kernel::{Kernel, Outputs};
use smolsed_study::engines::particles::{
    Control, Progress, Start, particles_into_dir, run_particles,
};
use smolsed_study::run_dir::{Column, EngineMeta, UserKernel, Values, Written};
use smolsed_study::scan::{self, Axes, Engine, Row, Scan, ScanControl};
use smolsed_study::{
    McProblem, OdeProblem, ParticleProblem, RunData, RunOptions, StudyError, Window, Windows,
};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

create_exception!(
    _core,
    SolverError,
    PyRuntimeError,
    "A valid run failed numerically (step size underflow, mass drift, a kernel bound violated); the message gives the numbers."
);
create_exception!(
    _core,
    IncompleteRunError,
    PyRuntimeError,
    "A run stopped before its last output (too few clusters left); `err.run` holds what it reached."
);

/// The Python exception for a library error. Parameter names are the
/// keyword names already (`max_mass`), except the user kernel's.
fn py_err(e: StudyError) -> PyErr {
    // the library's mentions of an option (`max_mass`) as keywords
    let spell = |m: &str| smolsed_study::options::spell(m, |name| format!("{name}="));
    match e {
        StudyError::InvalidParameter { param, message } => {
            let message = match param {
                "user_kernel" => message.replacen("user_kernel", "kernel", 1),
                _ => message,
            };
            PyValueError::new_err(spell(&message))
        }
        StudyError::InvalidType { message, .. } => PyTypeError::new_err(spell(&message)),
        StudyError::UnknownOption(name) => {
            PyTypeError::new_err(format!("unexpected keyword argument '{name}'"))
        }
        StudyError::Usage(m) => PyValueError::new_err(spell(&m)),
        StudyError::OutputExists { dir, checkpoint } => PyFileExistsError::new_err(if checkpoint {
            format!(
                "output directory {} holds a checkpoint: continue it with smolsed.particles(resume={:?}), or force=True discards it",
                dir.display(),
                dir.display().to_string()
            )
        } else {
            format!(
                "output directory {} is not empty (force=True overwrites it)",
                dir.display()
            )
        }),
        StudyError::Numerical(m) => SolverError::new_err(spell(&m)),
        StudyError::Incomplete(m) => IncompleteRunError::new_err(m),
        StudyError::Interrupted(m) => PyKeyboardInterrupt::new_err(m),
        e @ StudyError::Io { .. } => PyOSError::new_err(e.to_string()),
    }
}

// ---------------------------------------------------------------- kernels

/// A kernel given as a Python callable `f(x, y)` of two float64 arrays.
///
/// Every evaluation is one call over a batch of points, `f([x; y], [y; x])`,
/// so that symmetry is checked at every point the engines use: a value that
/// is not finite, negative, or differs from its mirror by more than 1e-12
/// relative is recorded as the run's error (a `ValueError` naming the
/// point), and the run is stopped. The ODE builds its tables in one batch
/// per grid ([`Kernel::batched`]); the Monte Carlo asks for single integer
/// pairs, which are cached.
struct PyKernel {
    func: Py<PyAny>,
    error: Mutex<Option<PyErr>>,
    stop: Arc<AtomicBool>,
    cache: Mutex<HashMap<(u64, u64), f64>>,
}

impl std::fmt::Debug for PyKernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("PyKernel")
    }
}

impl PyKernel {
    fn fail(&self, e: PyErr) {
        let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
        if slot.is_none() {
            *slot = Some(e);
        }
        self.stop.store(true, Ordering::Relaxed);
    }

    fn failed(&self) -> bool {
        self.error
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .is_some()
    }

    fn take_error(&self) -> Option<PyErr> {
        self.error.lock().unwrap_or_else(|p| p.into_inner()).take()
    }

    /// `f([x; y], [y; x])`, checked; the first half of the values.
    fn evaluate(&self, py: Python<'_>, x: &[f64], y: &[f64]) -> PyResult<Vec<f64>> {
        let n = x.len();
        let xx: Vec<f64> = x.iter().chain(y).copied().collect();
        let yy: Vec<f64> = y.iter().chain(x).copied().collect();
        let xa = xx.into_pyarray(py);
        let ya = yy.into_pyarray(py);
        let np = py.import("numpy")?;
        let out = self.func.bind(py).call1((xa, ya))?;
        let out = np.call_method1("asarray", (out, "float64"))?;
        let out = np.call_method1("broadcast_to", (out, (2 * n,)))?;
        let out = np.call_method1("ascontiguousarray", (out,))?;
        let out: PyReadonlyArray1<f64> = out.extract().map_err(|_| {
            PyTypeError::new_err(
                "kernel(x, y) must return an array of float64 values of the shape of x",
            )
        })?;
        if out.len() != 2 * n {
            return Err(PyValueError::new_err(format!(
                "kernel(x, y) returned {} values for {} points",
                out.len(),
                2 * n
            )));
        }
        let v = out.as_slice()?;
        for k in 0..n {
            let (a, b) = (v[k], v[n + k]);
            if !(a.is_finite() && a >= 0.0) {
                return Err(PyValueError::new_err(format!(
                    "kernel({}, {}) = {a}: a kernel must be finite and non-negative",
                    x[k], y[k]
                )));
            }
            if (a - b).abs() > 1e-12 * a.abs().max(b.abs()) {
                return Err(PyValueError::new_err(format!(
                    "kernel is not symmetric: kernel({}, {}) = {a} but kernel({}, {}) = {b}",
                    x[k], y[k], y[k], x[k]
                )));
            }
        }
        Ok(v[..n].to_vec())
    }
}

impl Kernel for PyKernel {
    fn rate(&self, x: f64, y: f64) -> f64 {
        let key = (x.to_bits(), y.to_bits());
        if let Some(&v) = self
            .cache
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .get(&key)
        {
            return v;
        }
        let mut out = [0.0];
        self.rates(&[x], &[y], &mut out);
        if !self.failed() {
            self.cache
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .insert(key, out[0]);
        }
        out[0]
    }

    fn rates(&self, x: &[f64], y: &[f64], out: &mut [f64]) {
        if self.failed() {
            out.fill(f64::NAN);
            return;
        }
        match Python::attach(|py| self.evaluate(py, x, y)) {
            Ok(v) => out.copy_from_slice(&v),
            Err(e) => {
                self.fail(e);
                out.fill(f64::NAN);
            }
        }
    }

    fn batched(&self) -> bool {
        true
    }

    fn name(&self) -> &str {
        "user"
    }
}

// ---------------------------------------------------------------- options

/// The keyword options as [`RunOptions`]; a callable kernel becomes a
/// [`PyKernel`] (returned too, to read its error after the run).
fn options(
    kw: &Bound<'_, PyDict>,
    stop: &Arc<AtomicBool>,
) -> PyResult<(RunOptions, Option<Arc<PyKernel>>)> {
    let mut o = RunOptions::default();
    let mut user = None;
    for (key, value) in kw.iter() {
        let key: String = key.extract()?;
        if value.is_none() {
            continue;
        }
        match key.as_str() {
            "kernel" => {
                if let Ok(name) = value.extract::<String>() {
                    o.kernel = Some(name);
                } else if value.is_callable() {
                    let k = Arc::new(PyKernel {
                        func: value.clone().unbind(),
                        error: Mutex::new(None),
                        stop: stop.clone(),
                        cache: Mutex::new(HashMap::new()),
                    });
                    let description = value.repr()?.to_string();
                    o.user_kernel = Some(UserKernel::new(description, k.clone()));
                    user = Some(k);
                } else {
                    return Err(PyTypeError::new_err(
                        "kernel must be a name (diffsed, constant, sum, product) or a callable f(x, y)",
                    ));
                }
            }
            "init" if !value.is_instance_of::<pyo3::types::PyString>() => {
                o.init_points = Some(init_points(&value)?);
            }
            name => {
                // a value of no option type names the option it was given for
                let json = to_json(&value).map_err(|e| {
                    if e.is_instance_of::<PyTypeError>(value.py()) {
                        PyTypeError::new_err(format!("{name}: {}", e.value(value.py())))
                    } else {
                        e
                    }
                })?;
                o.set(name, &json).map_err(py_err)?
            }
        }
    }
    Ok((o, user))
}

/// `init=(m, n)`: two one-dimensional arrays of equal length, the point
/// masses and their numbers per unit volume.
fn init_points(value: &Bound<'_, PyAny>) -> PyResult<Vec<(f64, f64)>> {
    let wrong = || {
        PyTypeError::new_err(
            "init must be a name (rods, monodisperse) or a pair (m, n) of one-dimensional arrays of equal length: the masses and their numbers per unit volume",
        )
    };
    let (m, n): (Bound<'_, PyAny>, Bound<'_, PyAny>) = value.extract().map_err(|_| wrong())?;
    let np = value.py().import("numpy")?;
    let as_f64 = |a: Bound<'_, PyAny>| -> PyResult<Vec<f64>> {
        // numbers as numbers: a bool (or a numpy array of them) is refused
        let boolean = a.hasattr("dtype")?
            && a.getattr("dtype")?.getattr("kind")?.extract::<String>()? == "b"
            || a.try_iter().is_ok_and(|items| {
                items.flatten().any(|v| {
                    v.is_instance_of::<pyo3::types::PyBool>()
                        || v.get_type().name().is_ok_and(|n| n == "bool_")
                })
            });
        if boolean {
            return Err(PyTypeError::new_err(format!(
                "init: masses and numbers must be numbers, got {}",
                a.repr()?
            )));
        }
        let a = np.call_method1("ascontiguousarray", (a, "float64"))?;
        let a: PyReadonlyArray1<f64> = a.extract().map_err(|_| wrong())?;
        Ok(a.as_slice()?.to_vec())
    };
    let (m, n) = (as_f64(m)?, as_f64(n)?);
    if m.len() == n.len() + 1 {
        return points_of_bins(&m, &n);
    }
    if m.len() != n.len() {
        return Err(PyValueError::new_err(format!(
            "init: {} masses and {} numbers (one number per mass, or bin edges: one more edge than numbers)",
            m.len(),
            n.len()
        )));
    }
    Ok(m.into_iter().zip(n).collect())
}

/// `init=(edges, n)`: numbers per unit volume in the mass bins
/// [edges_k, edges_{k+1}), each shared equally by the whole masses of its bin
/// (the library's [`smolsed_study::problem::points_of_bins`]).
fn points_of_bins(edges: &[f64], n: &[f64]) -> PyResult<Vec<(f64, f64)>> {
    let bins: Vec<(f64, f64, f64)> = (0..n.len())
        .map(|k| (edges[k], edges[k + 1], n[k]))
        .collect();
    smolsed_study::problem::points_of_bins(&bins)
        .map_err(|(k, why)| PyValueError::new_err(format!("init: bin {k}: {why}")))
}

/// A keyword's value as the JSON value the library's options take
/// ([`RunOptions::set`]): bools stay bools (the library refuses them where
/// a number is meant), integers stay exact (beyond 64 bits they become the
/// nearest float, which the library refuses as out of range), numpy
/// scalars and arrays become numbers and (nested) lists, non-finite floats
/// the names `NaN`, `inf` and `-inf`; texts (a measure with its unit,
/// `"-45C"`) and paths (`os.PathLike`) become strings. Anything else is a
/// `TypeError`.
fn to_json(value: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
    use pyo3::types::{PyBool, PyFloat, PyInt, PyString};
    use serde_json::Value;
    if value.is_instance_of::<PyBool>() || value.get_type().name()? == "bool_" {
        return Ok(Value::Bool(value.is_truthy()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(Value::String(value.extract()?));
    }
    if value.hasattr("__fspath__")? {
        // a path option given as a pathlib.Path (or any os.PathLike)
        let path = value.py().import("os")?.call_method1("fspath", (value,))?;
        return Ok(Value::String(path.extract()?));
    }
    // a numpy array of one or more dimensions is its list (before the
    // integer test: an array has `__index__`, which fails unless 0-d)
    if value.hasattr("ndim")? && value.getattr("ndim")?.extract::<usize>().unwrap_or(0) > 0 {
        return to_json(&value.call_method0("tolist")?);
    }
    let is_int = value.is_instance_of::<PyInt>() || value.hasattr("__index__")?;
    if is_int && !value.is_instance_of::<PyFloat>() {
        if let Ok(i) = value.extract::<i64>() {
            return Ok(Value::from(i));
        }
        if let Ok(u) = value.extract::<u64>() {
            return Ok(Value::from(u));
        }
        let f: f64 = value.call_method0("__float__")?.extract()?;
        return Ok(float_json(f));
    }
    if value.is_instance_of::<PyFloat>()
        || value.hasattr("__float__")? && !value.hasattr("tolist")?
    {
        return Ok(float_json(value.extract()?));
    }
    if value.hasattr("tolist")? {
        let list = value.call_method0("tolist")?;
        if !list.is(value) {
            return to_json(&list);
        }
    }
    if let Ok(items) = value.try_iter() {
        return items
            .map(|item| to_json(&item?))
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array);
    }
    Err(PyTypeError::new_err(format!(
        "expected a number, a name or a list of numbers, got {} of type {}",
        value.repr()?,
        value.get_type().name()?
    )))
}

fn float_json(f: f64) -> serde_json::Value {
    match serde_json::Number::from_f64(f) {
        Some(n) => serde_json::Value::Number(n),
        None if f.is_nan() => serde_json::Value::String("NaN".into()),
        None if f > 0.0 => serde_json::Value::String("inf".into()),
        None => serde_json::Value::String("-inf".into()),
    }
}

// ---------------------------------------------------------------- running

/// The payload that unwinds an engine's stack from its progress callback
/// when a stop is asked for (Ctrl-C, a failed user kernel). The ODE and the
/// Monte Carlo have no stop flag of their own; `resume_unwind` does not run
/// the panic hook, so nothing is printed.
struct Stopped;

/// Stops the engine from inside its progress callback when `stop` is set.
fn check_stop(stop: &AtomicBool) {
    if stop.load(Ordering::Relaxed) {
        std::panic::resume_unwind(Box::new(Stopped));
    }
}

/// Where a run stands, for a progress display: the fraction done (of the
/// last output time, or of ln s from its first value to the last s-value)
/// and a line of text. Written by the engine's progress callbacks, read by
/// the thread that waits for the engine.
#[derive(Default)]
struct Status {
    state: Mutex<(f64, String)>,
    s_start: Mutex<Option<f64>>,
}

impl Status {
    fn set(&self, fraction: f64, text: String) {
        let mut st = self.state.lock().unwrap_or_else(|p| p.into_inner());
        // the ensembles' runs report in turn: the display follows the furthest
        if fraction.is_finite() && fraction >= st.0 {
            *st = (fraction.min(1.0), text);
        }
    }

    /// The fraction of the way from the first s reported to `s_end`, on
    /// a log scale.
    fn s_fraction(&self, s: f64, s_end: f64) -> f64 {
        let mut start = self.s_start.lock().unwrap_or_else(|p| p.into_inner());
        let s0 = *start.get_or_insert(s);
        if s_end > s0 {
            (s / s0).ln() / (s_end / s0).ln()
        } else {
            0.0
        }
    }

    /// Where a kernel engine (ODE, MC) stands at time `t` and `s`.
    fn kernel_engine(&self, outputs: &Outputs, t: f64, s: f64) {
        let fraction = match outputs {
            Outputs::Times(v) => t / v.last().copied().unwrap_or(f64::NAN),
            Outputs::SValues(v) => self.s_fraction(s, v.last().copied().unwrap_or(f64::NAN)),
        };
        self.set(fraction, format!("t = {t:.4e}, s = {s:.4e}"));
    }

    fn get(&self) -> (f64, String) {
        self.state.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}

/// How a call into an engine is run: on how many threads, and who is told
/// where it stands.
struct Session {
    /// Threads of the engine (`None`: every core).
    threads: Option<usize>,
    /// `progress(fraction, text)`, called from the waiting thread about
    /// every 50 ms, and once with the end.
    progress: Option<Py<PyAny>>,
    status: Arc<Status>,
}

impl Session {
    fn new(threads: Option<usize>, progress: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        if threads == Some(0) {
            return Err(PyValueError::new_err(
                "threads must be at least 1 (None uses every core)",
            ));
        }
        Ok(Session {
            threads,
            progress: progress
                .filter(|p| !p.is_none())
                .map(|p| p.clone().unbind()),
            status: Arc::new(Status::default()),
        })
    }

    fn report(&self, py: Python<'_>) -> PyResult<()> {
        if let Some(p) = &self.progress {
            let (fraction, text) = self.status.get();
            p.call1(py, (fraction, text))?;
        }
        Ok(())
    }
}

/// A scan point that failed: its name and the error's message.
type FailedPoint = (String, String);

/// Runs `engine` on a worker thread (in a pool of `session.threads`
/// threads) with the GIL released, polling Python's signal handlers and
/// reporting progress every 50 ms: a `KeyboardInterrupt` sets `stop`,
/// which the engine sees at its next progress call, and is raised once it
/// returns. The worker wakes the waiting thread when it ends, so a short
/// run returns at once rather than at the next poll.
fn run_stoppable<T: Send>(
    py: Python<'_>,
    stop: &Arc<AtomicBool>,
    session: &Session,
    engine: impl FnOnce() -> Result<T, StudyError> + Send,
) -> PyResult<T> {
    let pool = match session.threads {
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| PyRuntimeError::new_err(format!("cannot start {n} threads: {e}")))?,
        ),
        None => None,
    };
    let mut interrupt: Option<PyErr> = None;
    let mut callback: Option<PyErr> = None;
    let waiter = std::thread::current();
    let done = AtomicBool::new(false);
    let result = py.detach(|| {
        std::thread::scope(|scope| {
            let (waiter, done, pool) = (&waiter, &done, &pool);
            let worker = scope.spawn(move || {
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match pool {
                    Some(pool) => pool.install(engine),
                    None => engine(),
                }));
                done.store(true, Ordering::Release);
                waiter.unpark();
                r
            });
            while !done.load(Ordering::Acquire) {
                std::thread::park_timeout(Duration::from_millis(50));
                if interrupt.is_some() {
                    continue;
                }
                Python::attach(|py| {
                    if let Err(e) = py.check_signals() {
                        interrupt = Some(e);
                        stop.store(true, Ordering::Relaxed);
                    } else if callback.is_none()
                        && let Err(e) = session.report(py)
                    {
                        // a failing progress callback stops the run and is raised
                        callback = Some(e);
                        stop.store(true, Ordering::Relaxed);
                    }
                });
            }
            worker.join().unwrap_or_else(Err)
        })
    });
    if let Some(e) = interrupt.or(callback) {
        return Err(e);
    }
    let r = match result {
        Ok(r) => r.map_err(py_err),
        Err(payload) if payload.is::<Stopped>() => Err(PyKeyboardInterrupt::new_err("run stopped")),
        Err(payload) => {
            let what = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(PyRuntimeError::new_err(format!(
                "smolsed failed internally: {what}"
            )))
        }
    };
    if r.is_ok() {
        session.status.set(1.0, "done".into());
        session.report(py)?;
    }
    r
}

/// The error a failed user kernel recorded, in place of what it caused.
fn kernel_first<T>(user: &Option<Arc<PyKernel>>, r: PyResult<T>) -> PyResult<T> {
    match user.as_ref().and_then(|k| k.take_error()) {
        Some(e) => Err(e),
        None => r,
    }
}

fn command_line(engine: &str, kw: &Bound<'_, PyDict>) -> Vec<String> {
    let mut v = vec!["python".to_string(), format!("smolsed.{engine}")];
    for (k, val) in kw.iter() {
        if !val.is_none() {
            v.push(format!(
                "{}={}",
                k,
                val.repr().map(|r| r.to_string()).unwrap_or_default()
            ));
        }
    }
    v
}

/// `smolsed.run`: the rate equations.
#[pyfunction]
#[pyo3(signature = (kw, threads = None, progress = None))]
fn run_ode(
    py: Python<'_>,
    kw: &Bound<'_, PyDict>,
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyRunData> {
    let session = Session::new(threads, progress)?;
    let stop = Arc::new(AtomicBool::new(false));
    let (o, user) = options(kw, &stop)?;
    let problem = OdeProblem::resolve(&o).map_err(py_err)?;
    let cl = command_line("run", kw);
    let outputs = &problem.setup.outputs;
    let status = session.status.clone();
    let r = run_stoppable(py, &stop, &session, || {
        smolsed_study::run_ode(&problem, cl, |t, s| {
            check_stop(&stop);
            status.kernel_engine(outputs, t, s);
        })
    });
    let data = kernel_first(&user, r)?;
    Ok(PyRunData { data })
}

/// `smolsed.mc`: the Marcus–Lushnikov Monte Carlo; a run that stopped early
/// raises [`IncompleteRunError`] with the run attached unless
/// `allow_partial`.
#[pyfunction]
#[pyo3(signature = (kw, allow_partial = false, threads = None, progress = None))]
fn run_mc(
    py: Python<'_>,
    kw: &Bound<'_, PyDict>,
    allow_partial: bool,
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyRunData> {
    let session = Session::new(threads, progress)?;
    let stop = Arc::new(AtomicBool::new(false));
    let (o, user) = options(kw, &stop)?;
    let problem = McProblem::resolve(&o).map_err(py_err)?;
    let cl = command_line("mc", kw);
    let outputs = &problem.setup.outputs;
    let status = session.status.clone();
    let progress = |_: usize, p: &smolsed_mc::Process| {
        check_stop(&stop);
        status.kernel_engine(outputs, p.t(), p.s());
    };
    let r = run_stoppable(py, &stop, &session, || {
        smolsed_study::run_mc(&problem, cl, &progress)
    });
    let data = kernel_first(&user, r)?;
    let message = match &data.meta.engine {
        EngineMeta::Mc(m) => m.message.clone(),
        _ => None,
    };
    let run = PyRunData { data };
    match message {
        Some(m) if !allow_partial => {
            let err = IncompleteRunError::new_err(format!(
                "{m}; the outputs reached are in err.run (allow_partial=True accepts them)"
            ));
            err.value(py).setattr("run", Py::new(py, run)?)?;
            Err(err)
        }
        _ => Ok(run),
    }
}

fn seconds(v: Option<f64>, name: &str) -> PyResult<Option<Duration>> {
    match v {
        None => Ok(None),
        Some(s) if s.is_finite() && s > 0.0 && s < 1e9 => Ok(Some(Duration::from_secs_f64(s))),
        Some(s) => Err(PyValueError::new_err(format!(
            "{name} must be a positive number of seconds, got {s}"
        ))),
    }
}

/// Where a particle run writes and when it checkpoints and stops: the
/// keywords of `smolsed.particles` beside the run options.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct Checkpoints {
    out: Option<PathBuf>,
    force: bool,
    checkpoint_every: Option<f64>,
    time_limit: Option<f64>,
    resume: Option<PathBuf>,
}

/// `smolsed.particles`: the rod-cluster simulation, in memory, or into
/// `out` with checkpoints, or resumed from `resume`'s checkpoint.
#[pyfunction]
#[pyo3(signature = (kw, checkpoints, threads = None, progress = None))]
fn run_particles_py(
    py: Python<'_>,
    kw: &Bound<'_, PyDict>,
    checkpoints: Checkpoints,
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<(PyRunData, Option<PathBuf>)> {
    let Checkpoints {
        out,
        force,
        checkpoint_every,
        time_limit,
        resume,
    } = checkpoints;
    let session = Session::new(threads, progress)?;
    let stop = Arc::new(AtomicBool::new(false));
    let (o, _) = options(kw, &stop)?;
    let every = seconds(checkpoint_every, "checkpoint_every")?;
    let limit = seconds(time_limit, "time_limit")?;
    let cl = command_line("particles", kw);
    let status = session.status.clone();
    let progress = move |p: Progress| {
        let fraction = status.s_fraction(p.s, p.s_end);
        status.set(
            fraction,
            format!(
                "s = {:.1} of {}, {} clusters in run {}",
                p.s, p.s_end, p.clusters, p.run
            ),
        );
    };
    let started = Instant::now();
    // the package draws no sample images (`smolsed plot` does): no images/
    let ctl = Control {
        checkpoints: None,
        every,
        deadline: limit.map(|d| started + d),
        stop: &stop,
        progress: &progress,
        images: None,
    };
    if let Some(dir) = resume {
        if o != RunOptions::default() || out.is_some() || force {
            return Err(PyValueError::new_err(
                "resume continues the run as it was started: give no other option with it",
            ));
        }
        let (dir, data) = run_stoppable(py, &stop, &session, || {
            particles_into_dir(Start::Resume(dir), ctl, cl)
        })?;
        return Ok((PyRunData { data }, Some(dir)));
    }
    let plan = ParticleProblem::resolve(&o).map_err(py_err)?;
    match out {
        Some(out) => {
            smolsed_study::run_dir::check_out_dir(Some(&out), force).map_err(py_err)?;
            let (dir, data) = run_stoppable(py, &stop, &session, || {
                particles_into_dir(
                    Start::Fresh {
                        plan,
                        out: Some(out),
                        force,
                    },
                    ctl,
                    cl,
                )
            })?;
            Ok((PyRunData { data }, Some(dir)))
        }
        None => {
            if every.is_some() || limit.is_some() {
                return Err(PyValueError::new_err(
                    "checkpoint_every and time_limit need an output directory (out=...) for the checkpoint",
                ));
            }
            let data = run_stoppable(py, &stop, &session, || run_particles(&plan, None, &ctl, cl))?;
            Ok((PyRunData { data }, None))
        }
    }
}

/// The library's run options (`smolsed_study::OPTIONS`), one dict each:
/// `name`, `help`, `default` (in words, or None), `engines` (the engines
/// that take it), `type` (the Python type of its value), `choices` (the
/// names a name option takes, else None), `group` and `axis` (whether a
/// scan can run over it). The package builds its functions' signatures and
/// docstrings from them.
#[pyfunction]
fn option_specs(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    use smolsed_study::options::{Engine, ValueKind};
    let list = PyList::empty(py);
    for spec in smolsed_study::OPTIONS {
        let d = PyDict::new(py);
        d.set_item("name", spec.name)?;
        d.set_item("help", spec.help)?;
        d.set_item("default", spec.default_text())?;
        let engines: Vec<&str> = Engine::ALL
            .iter()
            .filter(|e| spec.applies_to(**e))
            .map(|e| e.name())
            .collect();
        d.set_item("engines", engines)?;
        d.set_item("type", spec.kind.python_type())?;
        let choices = match spec.kind {
            ValueKind::Name(names) => Some(names.to_vec()),
            _ => None,
        };
        d.set_item("choices", choices)?;
        d.set_item("group", spec.group)?;
        d.set_item("axis", spec.axis)?;
        list.append(d)?;
    }
    Ok(list)
}

/// `smolsed.load(path)` of a run directory the CLI (or `Run.save`) wrote.
#[pyfunction]
fn load(path: PathBuf) -> PyResult<PyRunData> {
    let data = RunData::load(&path).map_err(py_err)?;
    Ok(PyRunData { data })
}

/// `smolsed.theory(alpha, df=None)`: the mean-field exponents (paper eqs.
/// 8–11), the keys of `smolsed theory --json`.
#[pyfunction]
#[pyo3(signature = (alpha, df = None))]
fn theory(py: Python<'_>, alpha: f64, df: Option<f64>) -> PyResult<Py<PyAny>> {
    let row = smolsed_study::theory::theory_row(alpha, df).map_err(py_err)?;
    to_python(py, &row)
}

/// A serialisable value as Python objects (through JSON, so the keys and
/// values are those of the files).
fn to_python(py: Python<'_>, v: &impl serde::Serialize) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// A Python value as a deserialisable one (through JSON).
fn from_python<T: serde::de::DeserializeOwned>(
    py: Python<'_>,
    v: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<T> {
    let text: String = py.import("json")?.call_method1("dumps", (v,))?.extract()?;
    serde_json::from_str(&text).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

// ---------------------------------------------------------------- tables

/// A numpy array that cannot be written to.
fn frozen_array<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> PyResult<Bound<'py, PyAny>> {
    let a = PyArray1::from_vec(py, v).into_any();
    let kw = PyDict::new(py);
    kw.set_item("write", false)?;
    a.call_method("setflags", (), Some(&kw))?;
    Ok(a)
}

/// A table's columns as a dict of read-only numpy arrays, by the file's
/// column names in its order: int64 for the integer columns, float64 for
/// the others, each the file's value ([`Column::as_written`]), or with
/// `exact` the table's own (full precision, for a pickle).
fn columns_dict<'py>(
    py: Python<'py>,
    columns: &[Column],
    exact: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for c in columns {
        let values = if exact {
            match &c.values {
                Values::Float(v, _) => Written::Float(v.to_vec()),
                Values::Integer(v) => Written::Integer(v.iter().map(|&i| i as i64).collect()),
            }
        } else {
            py.detach(|| c.as_written())
        };
        let array = match values {
            Written::Float(v) => frozen_array(py, v)?,
            Written::Integer(v) => frozen_array(py, v)?,
        };
        d.set_item(c.name, array)?;
    }
    Ok(d)
}

/// A dict of arrays as columns: integer arrays as integers, every other as
/// float64.
fn columns_of(table: &Bound<'_, PyAny>) -> PyResult<Vec<(String, Written)>> {
    let py = table.py();
    let np = py.import("numpy")?;
    let mut out = Vec::new();
    for item in table.call_method0("items")?.try_iter()? {
        let (name, values): (String, Bound<'_, PyAny>) = item?.extract()?;
        let a = np.call_method1("asarray", (values,))?;
        let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
        let written = if kind == "i" || kind == "u" {
            let a = np.call_method1("ascontiguousarray", (a, "int64"))?;
            let a: PyReadonlyArray1<i64> = a.extract()?;
            Written::Integer(a.as_slice()?.to_vec())
        } else {
            let a = np.call_method1("ascontiguousarray", (a, "float64"))?;
            let a: PyReadonlyArray1<f64> = a.extract().map_err(|_| {
                PyTypeError::new_err(format!("column {name} must be a one-dimensional array"))
            })?;
            Written::Float(a.as_slice()?.to_vec())
        };
        out.push((name, written));
    }
    Ok(out)
}

/// The table names of a run, with their files.
const RUN_TABLES: [(&str, &str); 5] = [
    ("moments", "moments.csv"),
    ("distribution", "distribution.csv"),
    ("clusters", "clusters.csv"),
    ("projections", "projections.csv"),
    ("samples", "samples.csv"),
];

/// The run's other tables ([`RunData::extra`]), with their files.
const EXTRA_TABLES: [(&str, &str); 3] = [
    ("fall_speed", "fall_speed.csv"),
    ("bulk", "bulk.csv"),
    ("spectrum", "spectrum.csv"),
];

/// A dict of read-only arrays from `(column, values)`.
fn written_dict<'py>(
    py: Python<'py>,
    columns: Vec<(String, Written)>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, values) in columns {
        let array = match values {
            Written::Float(v) => frozen_array(py, v)?,
            Written::Integer(v) => frozen_array(py, v)?,
        };
        d.set_item(name, array)?;
    }
    Ok(d)
}

/// One run in memory: what an engine returned or a run directory holds
/// (the package's `smolsed.Run` wraps it).
#[pyclass(module = "smolsed._core", name = "RunData", frozen)]
struct PyRunData {
    data: RunData,
}

impl PyRunData {
    /// The run as its files hold it (every value rounded to the digits
    /// written): what `smolsed analyze` of the saved directory reads, so
    /// an analysis here is the CLI's to the last digit.
    fn as_read(&self) -> Result<RunData, StudyError> {
        let mut tables: Vec<(&str, Vec<(String, Written)>)> = Vec::new();
        let present = self.table_names();
        for &(name, file) in RUN_TABLES.iter().filter(|t| present.contains(&t.0)) {
            if let Ok(Some(columns)) = self.columns(name) {
                let written = columns
                    .iter()
                    .map(|c| (c.name.to_string(), c.as_written()))
                    .collect();
                tables.push((file, written));
            }
        }
        for (file, t) in &self.data.extra {
            tables.push((file.as_str(), t.as_written()));
        }
        let mut meta = self.data.meta.clone();
        // the digests are of the files; a run in memory is checked by its tables
        meta.files.clear();
        RunData::from_columns(meta, &tables)
    }

    fn columns(&self, name: &str) -> PyResult<Option<Vec<Column<'_>>>> {
        let p = self.data.particles.as_ref();
        Ok(match name {
            "moments" => Some(self.data.moments.columns()),
            "distribution" => Some(self.data.distribution.columns()),
            "clusters" => p.map(|p| p.clusters.columns()),
            "projections" => p.map(|p| p.projections.columns()),
            "samples" => p.map(|p| p.samples.columns()),
            other => {
                return Err(PyKeyError::new_err(format!(
                    "a run has no table '{other}' (moments, distribution, clusters, projections, samples)"
                )));
            }
        })
    }
}

#[pymethods]
impl PyRunData {
    /// The tables this run has: `moments`, `distribution`, for a
    /// particle run `clusters`, `projections`, `samples` (those its
    /// directory held), and `fall_speed`, `bulk`, `spectrum` when the run
    /// has them.
    fn table_names(&self) -> Vec<&'static str> {
        let mut names: Vec<&'static str> = RUN_TABLES
            .iter()
            .filter(|(name, file)| match (&self.data.particles, *name) {
                (_, "moments" | "distribution") => true,
                (Some(p), _) => !p.lacks(file),
                (None, _) => false,
            })
            .map(|(name, _)| *name)
            .collect();
        names.extend(
            EXTRA_TABLES
                .iter()
                .filter(|(_, file)| self.data.extra.contains_key(*file))
                .map(|(name, _)| *name),
        );
        names
    }

    /// Table `name` as a dict of read-only arrays, the file's columns in
    /// its order with the file's values (None for a table the run does
    /// not have).
    fn table<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Option<Bound<'py, PyDict>>> {
        if let Some((_, file)) = EXTRA_TABLES.iter().find(|t| t.0 == name) {
            return self
                .data
                .extra
                .get(*file)
                .map(|t| written_dict(py, t.as_written()))
                .transpose();
        }
        self.columns(name)?
            .map(|c| columns_dict(py, &c, false))
            .transpose()
    }

    /// `(run.json's text, {table: {column: array}})` with the tables'
    /// full precision: what [`from_state`](Self::from_state) rebuilds the
    /// run from (a pickle).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<(String, Bound<'py, PyDict>)> {
        let meta = serde_json::to_string(&self.data.meta)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let tables = PyDict::new(py);
        for name in self.table_names() {
            if let Some((_, file)) = EXTRA_TABLES.iter().find(|t| t.0 == name) {
                let t = &self.data.extra[*file];
                let exact = t
                    .columns
                    .iter()
                    .map(|(n, v)| (n.clone(), Written::Float(v.clone())));
                tables.set_item(name, written_dict(py, exact.collect())?)?;
            } else if let Some(c) = self.columns(name)? {
                tables.set_item(name, columns_dict(py, &c, true)?)?;
            }
        }
        Ok((meta, tables))
    }

    /// A run from `run.json`'s text and its tables (`{table: {column:
    /// array}}`), checked as a run directory is read (and against the
    /// digests `run.json` records, if any).
    #[staticmethod]
    fn from_state(py: Python<'_>, meta: &str, tables: &Bound<'_, PyDict>) -> PyResult<Self> {
        let meta: smolsed_study::RunMeta = serde_json::from_str(meta)
            .map_err(|e| PyValueError::new_err(format!("not a smolsed run.json: {e}")))?;
        let mut given = Vec::new();
        for &(name, file) in RUN_TABLES.iter().chain(&EXTRA_TABLES) {
            if let Some(t) = tables.get_item(name)? {
                given.push((file, columns_of(&t)?));
            }
        }
        let data = py
            .detach(|| RunData::from_columns(meta, &given))
            .map_err(py_err)?;
        Ok(PyRunData { data })
    }

    /// The digest of every table (`{file: {"bytes", "fnv1a64"}}`), as its
    /// file written now would have.
    fn digests(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let d: std::collections::BTreeMap<_, _> = py
            .detach(|| self.data.table_digests())
            .into_iter()
            .collect();
        to_python(py, &d)
    }

    /// `run.json` as a dict: the parameters after defaults, counters,
    /// diagnostics.
    #[getter]
    fn meta(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_python(py, &self.data.meta)
    }

    /// `ode`, `mc` or `particles`.
    #[getter]
    fn engine(&self) -> &'static str {
        self.data.meta.engine_name()
    }

    /// The run's label: engine, monomer, α (`particles (rods), α = 0.55`).
    #[getter]
    fn label(&self) -> String {
        self.data.meta.label()
    }

    /// Writes the run directory the CLI writes into `path` (absent or
    /// empty, or any directory with `force`, which removes an earlier
    /// run's files); returns the directory.
    #[pyo3(signature = (path, force = false))]
    fn save(&self, py: Python<'_>, path: PathBuf, force: bool) -> PyResult<PathBuf> {
        py.detach(|| self.data.save(Some(&path), force))
            .map_err(py_err)
    }

    /// The analysis of `smolsed analyze`: `(exponents.json as a dict,
    /// {table: {column: array}})`, each table with the columns and values
    /// of its file; each window is `(lo, hi)` or None for the default.
    #[pyo3(signature = (*, tau_window = None, tail_window = None, collapse_window = None, df_window = None))]
    fn analyze<'py>(
        &self,
        py: Python<'py>,
        tau_window: Option<(f64, f64)>,
        tail_window: Option<(f64, f64)>,
        collapse_window: Option<(f64, f64)>,
        df_window: Option<(f64, f64)>,
    ) -> PyResult<(Py<PyAny>, Bound<'py, PyDict>)> {
        let w = |v: Option<(f64, f64)>| v.map(|(lo, hi)| Window { lo, hi });
        let windows = Windows {
            tau: w(tau_window),
            tail: w(tail_window),
            collapse: w(collapse_window),
            df: w(df_window),
        };
        windows.check().map_err(py_err)?;
        let a = py
            .detach(|| smolsed_study::analyze(&self.as_read()?, &windows))
            .map_err(py_err)?;
        let tables = PyDict::new(py);
        for (file, columns) in a.tables() {
            tables.set_item(
                file.trim_end_matches(".csv"),
                columns_dict(py, &columns, false)?,
            )?;
        }
        Ok((to_python(py, &a.exponents)?, tables))
    }
}

// ---------------------------------------------------------------- scans

/// A scan of one engine over α (and d_f, bins per decade or monomers):
/// `scan.json` in memory, its points run here or in other processes.
#[pyclass(module = "smolsed._core", name = "Scan", frozen)]
struct PyScan {
    scan: Scan,
}

/// What a scan's points record as their command line.
fn scan_command_line(scan: &Scan) -> Vec<String> {
    vec![
        "python".into(),
        "smolsed.scan".into(),
        format!("engine={:?}", scan.engine.name()),
    ]
}

/// The rows of points as Python dicts (the keys of `point.json`).
fn rows_to_python(py: Python<'_>, rows: &[Row]) -> PyResult<Py<PyAny>> {
    to_python(py, &rows)
}

/// The axes of a scan, as the package passes them (every key given, None
/// where an axis is not scanned).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct ScanAxes {
    alpha: Vec<f64>,
    df: Option<Vec<f64>>,
    bins_per_decade: Option<Vec<u64>>,
    monomers: Option<Vec<u64>>,
}

/// The analysis windows of a scan's points.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct ScanWindows {
    tau_window: Option<(f64, f64)>,
    df_window: Option<(f64, f64)>,
}

#[pymethods]
impl PyScan {
    /// The scan of `engine` over the `axes` (`alpha`, and `df`,
    /// `bins_per_decade` or `monomers` when not None) with the run
    /// `options` shared by every point (a dict of keywords), the analysis
    /// windows (`tau_window`, `df_window`) and a `shard` `(i, n)`; every
    /// point is validated first.
    #[new]
    #[pyo3(signature = (engine, axes, options = None, windows = None, shard = None))]
    fn new(
        engine: &str,
        axes: ScanAxes,
        options: Option<&Bound<'_, PyDict>>,
        windows: Option<ScanWindows>,
        shard: Option<(usize, usize)>,
    ) -> PyResult<Self> {
        let engine = Engine::from_name(engine).map_err(py_err)?;
        let stop = Arc::new(AtomicBool::new(false));
        let o = match options {
            Some(kw) => {
                let (o, user) = self::options(kw, &stop)?;
                if user.is_some() {
                    return Err(PyTypeError::new_err(
                        "a scan takes a kernel by name: scan.json cannot record a callable, so the scan could not be continued or merged",
                    ));
                }
                o
            }
            None => RunOptions::default(),
        };
        let w = |v: Option<(f64, f64)>| v.map(|(lo, hi)| Window { lo, hi });
        let windows = windows.map_or(Windows::default(), |ws| Windows {
            tau: w(ws.tau_window),
            df: w(ws.df_window),
            ..Default::default()
        });
        let axes = Axes {
            alpha: axes.alpha,
            df: axes.df,
            bins_per_decade: axes.bins_per_decade,
            monomers: axes.monomers,
        };
        let scan = Scan::new(engine, axes, o, windows, shard).map_err(py_err)?;
        Ok(PyScan { scan })
    }

    /// The scan from the text of its `scan.json`.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let scan = serde_json::from_str(text)
            .map_err(|e| PyValueError::new_err(format!("not a smolsed scan.json: {e}")))?;
        Ok(PyScan { scan })
    }

    /// The text of its `scan.json`.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.scan).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// Pickles as its `scan.json`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_json = slf.get_type().getattr("from_json")?;
        Ok((from_json, (slf.get().to_json()?,)))
    }

    /// `ode`, `mc` or `particles`.
    #[getter]
    fn engine(&self) -> &'static str {
        self.scan.engine.name()
    }

    /// Every point's name, in scan order.
    #[getter]
    fn points(&self) -> Vec<String> {
        self.scan.points.clone()
    }

    /// The names of the points this scan (or shard) runs.
    fn mine(&self) -> Vec<String> {
        self.scan.mine().into_iter().map(|p| p.name).collect()
    }

    /// Creates the scan directory `dir` with its `scan.json`, or checks
    /// that it holds this same scan.
    fn open(&self, dir: PathBuf) -> PyResult<()> {
        scan::open(&self.scan, &dir).map_err(py_err)
    }

    /// Runs the point `name` into `root/name` (skipped when complete) and
    /// returns its row (the keys of its `point.json`).
    #[pyo3(signature = (name, root, threads = None))]
    fn run_point(
        &self,
        py: Python<'_>,
        name: &str,
        root: PathBuf,
        threads: Option<usize>,
    ) -> PyResult<Py<PyAny>> {
        let session = Session::new(threads, None)?;
        let stop = Arc::new(AtomicBool::new(false));
        let cl = scan_command_line(&self.scan);
        let row = run_stoppable(py, &stop, &session, || {
            let progress = |_: &str, _: String| check_stop(&stop);
            let ctl = ScanControl {
                stop: &stop,
                progress: &progress,
                done: &|_| {},
                command_line: &cl,
                images: None,
            };
            scan::run_point(&self.scan, name, &root, &ctl)
        })?;
        rows_to_python(py, std::slice::from_ref(&row))?
            .bind(py)
            .get_item(0)
            .map(|r| r.unbind())
    }

    /// Runs every point of this scan (or shard) into `dir` on this
    /// process's threads, as `smolsed scan` does, and writes
    /// `summary.csv`; returns `(rows, failed)`, `failed` the
    /// `(point, message)` of the points that failed. `progress(done,
    /// text)` is told the fraction of points finished.
    #[pyo3(signature = (dir, threads = None, progress = None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        dir: PathBuf,
        threads: Option<usize>,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Py<PyAny>, Vec<FailedPoint>)> {
        let session = Session::new(threads, progress)?;
        let stop = Arc::new(AtomicBool::new(false));
        let cl = scan_command_line(&self.scan);
        let total = self.scan.mine().len();
        let finished = std::sync::atomic::AtomicUsize::new(0);
        let status = session.status.clone();
        let outcome = run_stoppable(py, &stop, &session, || {
            let progress = |_: &str, _: String| check_stop(&stop);
            let done = |point: &str| {
                let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                status.set(n as f64 / total.max(1) as f64, format!("{point} done"));
            };
            let ctl = ScanControl {
                stop: &stop,
                progress: &progress,
                done: &done,
                command_line: &cl,
                images: None,
            };
            scan::run_scan(&self.scan, &dir, &ctl)
        })?;
        if outcome.interrupted {
            return Err(PyKeyboardInterrupt::new_err(format!(
                "the scan stopped with checkpoints; the same call continues {}",
                dir.display()
            )));
        }
        let failed = outcome
            .failed
            .iter()
            .map(|(n, e)| {
                let m = smolsed_study::options::spell(&e.to_string(), |n| format!("{n}="));
                (n.clone(), m)
            })
            .collect();
        Ok((rows_to_python(py, &outcome.rows)?, failed))
    }

    /// Writes `summary.csv` of the points complete in `dir` and returns
    /// their rows, in scan order.
    fn finish(&self, py: Python<'_>, dir: PathBuf) -> PyResult<Py<PyAny>> {
        let rows = scan::finish(&self.scan, &dir).map_err(py_err)?;
        rows_to_python(py, &rows)
    }

    /// The text of `summary.csv` for these rows (dicts with the keys of
    /// `point.json`), in scan order.
    fn summary_text(&self, py: Python<'_>, rows: &Bound<'_, PyAny>) -> PyResult<String> {
        let rows: Vec<Row> = from_python(py, rows, "a scan's rows")?;
        Ok(scan::summary_text(&self.scan.points, &rows))
    }
}

/// `smolsed merge`: assembles the shards' directories of one scan into
/// `out`; returns `(shards, points)`.
#[pyfunction]
fn merge(shards: Vec<PathBuf>, out: PathBuf) -> PyResult<(usize, usize)> {
    if shards.is_empty() {
        return Err(PyValueError::new_err("merge needs the shards' directories"));
    }
    scan::merge(&shards, &out).map_err(py_err)
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyRunData>()?;
    m.add_class::<PyScan>()?;
    m.add("SolverError", py.get_type::<SolverError>())?;
    m.add("IncompleteRunError", py.get_type::<IncompleteRunError>())?;
    m.add_function(wrap_pyfunction!(run_ode, m)?)?;
    m.add_function(wrap_pyfunction!(run_mc, m)?)?;
    m.add_function(wrap_pyfunction!(run_particles_py, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(theory, m)?)?;
    m.add_function(wrap_pyfunction!(option_specs, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add("SUMMARY_HEADER", scan::SUMMARY_HEADER)?;
    m.add("__version__", smolsed_study::VERSION)?;
    Ok(())
}
