"""smolsed: aggregation by differential sedimentation from Python.

The kinetics of irreversible aggregation by differential sedimentation at
three levels of physics, as in Westbrook, Ball, Field & Heymsfield, *A
theory of growth by differential sedimentation, with application to
snowflake formation*, Phys. Rev. E 70, 021403 (2004):

* :func:`run` — the Smoluchowski rate equations (paper eq. 6) for the
  kernel K(i, j) = |i^a − j^a| (i^{1/d_f} + j^{1/d_f})², a = α − 1/d_f
  (paper eq. 7), or a built-in test kernel, or your own callable;
* :func:`mc` — the Marcus–Lushnikov Monte Carlo of the same kernel;
* :func:`particles` — the paper's 3-D simulation of rod clusters;
* :meth:`Run.analyze` — τ, the tail, the growth law and d_f, as
  ``smolsed analyze``; :func:`theory` — the mean-field exponents.

Every function takes the options of the matching ``smolsed`` command, with
underscores for dashes and the same defaults, and returns a :class:`Run`
whose tables are dictionaries of read-only numpy arrays keyed by the CSV
files' column names (int64 for the integer columns, float64 for the
others, the files' values to the last digit); ``Run.to_xarray()`` gives
them as a labelled Dataset with units, ``Run.to_netcdf(path)`` a netCDF
file, ``Run.save(path)`` the run directory the CLI writes (so ``smolsed
analyze``, ``plot`` and ``merge`` work on it), and :func:`load` reads
either back. :func:`scan` runs a scan on this process's threads or any
``concurrent.futures.Executor`` (processes, a Dask cluster);
:mod:`smolsed.exact` has the exact solutions of the test kernels.

Masses are in monomer units, densities per unit volume, and times in the
engine's own unit (the ODE and MC: 1/K_0, the inverse of the kernel's
prefactor; the particles: their own collision-rate unit), so compare
engines at equal s = M2/M1, not at equal t.

Bad input raises ``ValueError`` (an unknown keyword ``TypeError``), a
numerical failure :class:`SolverError`, Ctrl-C ``KeyboardInterrupt`` within
a second. xarray, pandas, matplotlib, dask and tqdm are optional: the
functions that need one say what to install (``pip install
./python[xarray]``).
"""

from __future__ import annotations

import inspect
import warnings
import textwrap

import numpy as np
from typing import Any, Callable, Optional, Union

from . import _core, exact
from ._core import IncompleteRunError, SolverError, __version__
from ._progress import Bar
from ._run import Analysis, Run, load
from ._scan import scan
from ._types import Theory

__all__ = [
    "run",
    "mc",
    "particles",
    "scan",
    "merge",
    "theory",
    "load",
    "exact",
    "Run",
    "Analysis",
    "SolverError",
    "IncompleteRunError",
    "RunWarning",
    "__version__",
]

KernelArg = Union[str, Callable[[Any, Any], Any], None]

# The keywords of run, mc and particles are the library's run options
# (_core.option_specs(): one table in the Rust library gives the CLI's
# flags, the config file's keys and these keywords, with their help and
# defaults); the signatures and docstrings below are built from it.
_SPECS = _core.option_specs()

# What the table's one-line help does not say about a keyword in Python.
_NOTES = {
    "kernel": (
        "Or a callable ``f(x, y)`` of two float64 arrays of equal shape "
        "returning K at each pair (masses in monomer units); it must be "
        "symmetric and non-negative, which is checked at every point "
        "evaluated (a violation raises ``ValueError`` naming the point). "
        "The ODE calls it once per table build, on the full pair tables, "
        "where the built-in kernels use the scaled tables of a homogeneous "
        "kernel: it costs about 10× a built-in's run on fine grids (the "
        "sum kernel at 200 bins per decade: 36 s against 3.6 s, 17.6 s of "
        "it the table build). The Monte Carlo calls it per new mass pair, "
        "cached, with the library's numerical majorant checked at every "
        "proposal; a callable whose degree of homogeneity, sampled at "
        "large masses, exceeds 1 (a gelling kernel, such as x*y) stops "
        "with ``SolverError`` naming the time once one cluster holds 10% "
        "of the mass beside a sol of small ones."
    ),
    "runs": "The tables are the means over runs, with standard errors in the ``_se`` columns.",
    "init": (
        "Or a pair ``(m, n)`` of arrays: point masses m (monomer units, "
        "≥ 1, increasing; whole for the Monte Carlo) and their numbers per "
        "unit volume n, whose total is n0 (so ``n0`` is not given with it); "
        "for the mean field ``init=([1, 2], [0.5, 0.5])`` is ``init='rods'`` "
        "to the bit (the particles' mixture alternates its two kinds, a "
        "start of points does not). "
        "Or ``(edges, n)`` with one more edge than numbers: the number per "
        "unit volume of each mass bin [edges[k], edges[k+1]), shared equally "
        "by the whole masses in it. In a physical run (the cloud keywords) "
        "a pair ``(D, dNdD)`` is a measured size spectrum in SI: maximum "
        "dimensions D in m from the monomer's size up, dN/dD in m^-4, its "
        "number the run's number concentration (as ``init_file``)."
    ),
}


def _type(spec: dict) -> str:
    if spec["name"] == "kernel":
        return "str or callable"
    if spec["name"] == "init":
        return "str or (array_like, array_like)"
    return {
        "float": "float",
        "int": "int",
        "str": "str",
        "Sequence[float]": "sequence of float",
        "float | str": "float or str",
        "str | os.PathLike": "str or os.PathLike",
    }.get(spec["type"], spec["type"])


def _parameter_doc(spec: dict) -> str:
    text = spec["help"]
    if spec["choices"]:
        text += " One of " + ", ".join(f"``{c!r}``" for c in spec["choices"]) + "."
    if spec["name"] in _NOTES:
        text += " " + _NOTES[spec["name"]]
    if spec["default"] is not None:
        text += f" Default: {spec['default']}."
    wrapped = textwrap.fill(text, 72, initial_indent="    ", subsequent_indent="    ")
    return f"{spec['name']} : {_type(spec)}, optional\n{wrapped}"


def _engine_function(engine, name, summary, extras, call, returns, raises, examples):
    """A function taking the run options of ``engine`` as keywords (and the
    ``extras``, (parameter, type, doc) triples), calling ``call(options,
    **extras)`` with the options given (None takes the default)."""
    specs = [s for s in _SPECS if engine in s["engines"]]
    names = [s["name"] for s in specs]
    extra_names = [p.name for p, _, _ in extras]

    extras = list(extras) + _SESSION

    def f(**kwargs):
        for key in kwargs:
            if key not in names and key not in extra_names and key not in ("threads", "progress"):
                raise TypeError(f"{name}() got an unexpected keyword argument '{key}'")
        options = {k: v for k, v in kwargs.items() if k in names and v is not None}
        extra = {p.name: kwargs.get(p.name, p.default) for p, _, _ in extras}
        with Bar(bool(extra.pop("progress")), name) as bar:
            result = call(options, progress=bar.callback, **extra)
        _warn_of(result)
        return result

    params = [
        inspect.Parameter(s["name"], inspect.Parameter.KEYWORD_ONLY, default=None,
                          annotation=f"Optional[{_type(s)}]")
        for s in specs
    ] + [p for p, _, _ in extras]
    f.__name__ = f.__qualname__ = name
    f.__module__ = __name__
    f.__signature__ = inspect.Signature(params, return_annotation="Run")
    docs = [_parameter_doc(s) for s in specs] + [
        f"{p.name} : {t}\n" + textwrap.fill(d, 72, initial_indent="    ", subsequent_indent="    ")
        for p, t, d in extras
    ]
    f.__doc__ = "\n\n".join([
        summary.strip(),
        "Parameters\n----------\n" + "\n".join(docs),
        "Returns\n-------\n" + returns.strip(),
        "Raises\n------\n" + raises.strip(),
        "Warns\n-----\nRunWarning\n    Each warning of the run (``parameters['warnings']``, the CLI's\n"
        "    stderr): mass lost past a capped grid, a grid or tolerance outside the\n"
        "    validated range, a kernel that gels instantly; the files are complete.",
        "Examples\n--------\n" + examples.strip(),
    ])
    return f


class RunWarning(UserWarning):
    """A run's warning (run.json's ``warnings``, what the CLI prints on
    stderr): its files are complete, and the message says which of their
    numbers to distrust (docs/cli.md lists every warning)."""


def _warn_of(result):
    """Issues each of a finished run's warnings as a :class:`RunWarning`."""
    meta = getattr(result, "parameters", None)
    for w in (meta or {}).get("warnings", []) if isinstance(meta, dict) else []:
        warnings.warn(str(w), RunWarning, stacklevel=3)


def _keyword(name, default):
    return inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=default)


# the keywords of every engine function beside the run options
_SESSION = [
    (_keyword("threads", None), "int, optional",
     "Threads of the engine (default: every core). The numbers do not depend on it."),
    (_keyword("progress", False), "bool, optional",
     "Show a progress bar (tqdm's, a widget in a notebook) of the way to the last output; "
     "nothing if tqdm is not installed."),
]


_RAISES = """
ValueError
    An option out of its range or inconsistent with another (the message
    names it, as the CLI's does).
TypeError
    An unknown keyword, or a value of the wrong type (a bool or a list of
    lists where a number or a list of numbers is meant).
SolverError
    A valid run failed numerically; the message gives the numbers.
KeyboardInterrupt
    Ctrl-C, within a second.
"""

run = _engine_function(
    "ode", "run",
    """Integrates the rate equations (``smolsed run``).

``smolsed.run()`` is the paper's case: the diffsed kernel at α = 0.55 with
the self-consistent d_f = 2.22, rods (masses 1 and 2, equal numbers) at
n0 = 1, outputs at s = M2/M1 = 20, 50, 150, 400, 1000. Every keyword is the
flag of ``smolsed run`` with underscores.""",
    [],
    lambda o, threads, progress: Run(_core.run_ode(o, threads, progress)),
    "Run\n    The run in memory: moments, distribution, parameters (run.json).",
    _RAISES,
    ">>> import smolsed\n>>> r = smolsed.run(s_values=[20, 50])\n>>> r.engine, len(r.moments['s'])\n('ode', 2)\n"
    ">>> r  # doctest: +ELLIPSIS\n<smolsed.Run ode, kernel diffsed (alpha = 0.55, d_f = 2.222): 2 outputs, final s = 50>",
)

mc = _engine_function(
    "mc", "mc",
    """Runs the Marcus–Lushnikov Monte Carlo of the kernel (``smolsed mc``).

The kernel options are those of :func:`run`; run r uses the seed's stream
advanced by r jumps, so the result does not depend on the number of threads.""",
    [(_keyword("allow_partial", False), "bool, optional",
      "A run that stops before the last output (fewer than 100 clusters left) raises "
      ":class:`IncompleteRunError` (its ``run`` attribute holds what was reached) unless "
      "this is True.")],
    lambda o, allow_partial, threads, progress: _mc(o, allow_partial, threads, progress),
    "Run\n    The ensemble's means with standard errors (``_se`` columns).",
    _RAISES + "IncompleteRunError\n    The runs stopped before the last output.\n",
    ">>> import smolsed\n>>> r = smolsed.mc(particles=20_000, runs=2, s_values=[20], seed=1)\n"
    ">>> r.engine\n'mc'",
)

def _mc(options, allow_partial, threads, progress):
    try:
        return Run(_core.run_mc(options, allow_partial, threads, progress))
    except IncompleteRunError as e:
        e.run = Run(e.run)
        raise


particles = _engine_function(
    "particles", "particles",
    """Runs the paper's rod-cluster simulation (``smolsed particles``).

The returned run also has ``clusters``, ``projections`` and ``samples``.
Ctrl-C stops within a second; with ``out`` the checkpoint is kept and
``smolsed.particles(resume=out)`` continues it. The package draws no
sample images: ``smolsed plot`` of a saved run does.""",
    [
        (_keyword("out", None), "str or Path, optional",
         "Write the run directory (with checkpoint/ while running) into this directory."),
        (_keyword("force", False), "bool, optional",
         "Replace an earlier run in ``out`` (its files, analysis, figures and checkpoint)."),
        (_keyword("checkpoint_every", None), "float, optional",
         "Seconds between checkpoints (needs ``out``)."),
        (_keyword("time_limit", None), "float, optional",
         "Seconds after which to checkpoint and stop (needs ``out``)."),
        (_keyword("resume", None), "str or Path, optional",
         "Continue the checkpoint in this directory (no other option)."),
    ],
    lambda o, threads, progress, **extra: Run(*_core.run_particles_py(o, extra, threads, progress)),
    "Run\n    The ensemble's means with standard errors and the particle tables.",
    _RAISES,
    ">>> import smolsed\n>>> r = smolsed.particles(monomers=20_000, s_values=[10, 20], seed=1)\n"
    ">>> r.engine\n'particles'",
)


def theory(alpha: float, df: Optional[float] = None) -> Theory:
    """The mean-field exponents for the diffsed kernel (``smolsed theory --json``).

    Parameters
    ----------
    alpha : float
        The fall-speed exponent α, in (0, 1].
    df : float, optional
        The fractal dimension d_f in (1, 3]; default the self-consistent
        one of paper eq. 11.

    Returns
    -------
    dict
        μ = min(0, α − 1/d_f) (paper eq. 9), ν = max(α + 1/d_f, 2/d_f)
        (eq. 10), λ = α + 1/d_f, the self-consistent d_f of eq. 11
        (``df_self_consistent``), the regime and the expected small-x
        shape, and the exponents measured from the kernel itself.

    Raises
    ------
    ValueError
        α or d_f out of range.

    Examples
    --------
    >>> import smolsed
    >>> round(smolsed.theory(0.55)["df_self_consistent"], 4)
    2.2222
    """
    for name, value in (("alpha", alpha), ("df", df)):
        if isinstance(value, (bool, np.bool_)):
            raise TypeError(f"{name} must be a number, got {value!r}")
        if isinstance(value, complex) or np.iscomplexobj(value):
            raise TypeError(f"{name} must be a real number, got {value!r}")
        if value is not None and np.ndim(value) > 0:
            raise TypeError(f"{name} must be a number, got an array of shape {np.shape(value)}"
                            " (for many values, call theory once per value)")
    return _core.theory(alpha, df)


def merge(shards, out) -> "Path":
    """Assembles the shards of one scan into one scan directory (``smolsed merge``).

    Parameters
    ----------
    shards : sequence of str or os.PathLike
        The shards' scan directories, all n of them (each from
        ``smolsed.scan(..., shard=(i, n), out=...)`` or ``smolsed scan --shard i/n``).
    out : str or os.PathLike
        The merged scan directory (must not exist or be empty).

    Returns
    -------
    pathlib.Path
        ``out``, which holds the scan one machine would have written.

    Raises
    ------
    ValueError
        Shards of different scans, one given twice, a missing shard or an
        incomplete point.

    Examples
    --------
    >>> import smolsed
    >>> smolsed.merge(["shard-0", "shard-1"], "merged")  # doctest: +SKIP
    PosixPath('merged')
    """
    from pathlib import Path
    import os

    _core.merge([os.fspath(s) for s in shards], os.fspath(out))
    return Path(out)
