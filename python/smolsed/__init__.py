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
whose tables are dictionaries of numpy arrays keyed by the CSV files'
column names. ``Run.save(path)`` writes the run directory the CLI writes,
so ``smolsed analyze``, ``smolsed plot`` and ``smolsed scan``'s merge work
on it. Masses are in monomer units, densities per unit volume, and times
in the engine's own unit (the ODE and MC: 1/(K_0 n0) of the kernel's
prefactor; the particles: their own collision-rate unit), so compare
engines at equal s = M2/M1, not at equal t.

Bad input raises ``ValueError`` (an unknown keyword ``TypeError``), a
numerical failure :class:`SolverError`, Ctrl-C ``KeyboardInterrupt`` within
a second.
"""

from __future__ import annotations

from typing import Any, Callable, Optional, Sequence, Union

from . import _core
from ._core import IncompleteRunError, Run, SolverError, __version__, load

__all__ = [
    "run",
    "mc",
    "particles",
    "theory",
    "load",
    "Run",
    "SolverError",
    "IncompleteRunError",
    "__version__",
]

KernelArg = Union[str, Callable[[Any, Any], Any], None]


def _given(options: dict) -> dict:
    """The options that were given (None takes the library's default)."""
    return {k: v for k, v in options.items() if v is not None}


def run(
    *,
    kernel: KernelArg = None,
    alpha: Optional[float] = None,
    df: Optional[float] = None,
    init: Optional[str] = None,
    n0: Optional[float] = None,
    exact_below: Optional[int] = None,
    bins_per_decade: Optional[int] = None,
    max_mass: Optional[float] = None,
    times: Optional[Sequence[float]] = None,
    s_values: Optional[Sequence[float]] = None,
    method: Optional[str] = None,
    scheme: Optional[str] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    discrete_sums: Optional[str] = None,
) -> Run:
    """Integrates the rate equations (``smolsed run``).

    ``smolsed.run()`` is the paper's case: the diffsed kernel at α = 0.55
    with the self-consistent d_f = 2.22, rods (masses 1 and 2, equal
    numbers) at n0 = 1, outputs at s = M2/M1 = 20, 50, 150, 400, 1000.

    Parameters (None takes the default in brackets):

    kernel
        ``"diffsed"``, ``"constant"``, ``"sum"``, ``"product"`` or a
        callable ``f(x, y)`` of two float64 arrays of equal shape returning
        K at each pair (masses in monomer units); it must be symmetric and
        non-negative, which is checked at every point evaluated (a
        violation raises ``ValueError`` naming the point). It is called in
        batches (one call per table build), so it runs at the built-in
        kernels' speed. [diffsed]
    alpha
        Fall-speed exponent α in (0, 1], diffsed only. [0.55]
    df
        Fractal dimension d_f in (1, 3], diffsed only.
        [max(2, 1/(1 − α)) for α ≤ ⅔, 3 above]
    init
        ``"rods"`` or ``"monodisperse"``. [rods]
    n0
        Total initial number per unit volume. [1]
    exact_below
        K: the integer masses 1..K have a bin each. [16; more above 40 bins per decade]
    bins_per_decade
        Geometric bins per decade above K. [20]
    max_mass
        Largest mass of the grid. [the grid grows]
    times, s_values
        Output times, or the s = M2/M1 at which to write output (not
        both); the run ends at the last. [s = 20, 50, 150, 400, 1000]
    method
        ``"dopri54"`` or ``"rodas4"``. [dopri54; rodas4 with fixed pivot]
    scheme
        ``"galerkin"`` or ``"fixed-pivot"``. [galerkin]
    rtol, atol
        Tolerances of the integrator. [1e-6, 1e-12 × n0]
    discrete_sums
        How the collision sums are evaluated: ``"auto"``, ``"direct"`` or
        ``"fft"`` (a fully discrete grid, ``exact_below`` ≥ ``max_mass``),
        ``"tables"`` (the pair tables, every grid) or ``"scaled"`` (the
        same tables held once per cell offset: built-in kernels on a hybrid
        grid whose top is a cell edge, galerkin scheme). [auto: fft for a
        separable built-in kernel on a fully discrete grid, scaled for a
        built-in kernel on a hybrid grid, else the pair tables]
    """
    return _core.run_ode(_given(locals()))


def mc(
    *,
    kernel: KernelArg = None,
    alpha: Optional[float] = None,
    df: Optional[float] = None,
    init: Optional[str] = None,
    n0: Optional[float] = None,
    exact_below: Optional[int] = None,
    bins_per_decade: Optional[int] = None,
    times: Optional[Sequence[float]] = None,
    s_values: Optional[Sequence[float]] = None,
    particles: Optional[int] = None,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    allow_partial: bool = False,
) -> Run:
    """Runs the Marcus–Lushnikov Monte Carlo of the kernel (``smolsed mc``).

    The kernel options are those of :func:`run`; a callable kernel gets the
    library's numerical majorant (1.5 × its largest value on a 9 × 9 grid
    of each mass-class box), and every proposal is checked against it.

    particles
        Initial clusters per run. [100000]
    runs
        Independent runs, in parallel; the tables are their means with
        standard errors in the ``_se`` columns. [8]
    seed
        Seed of run 0; run r uses its stream advanced by r jumps, so the
        result does not depend on the number of threads. [20040821]
    allow_partial
        A run that stops before the last output (fewer than 100 clusters
        left) raises :class:`IncompleteRunError` (its ``run`` attribute
        holds what was reached) unless this is True.
    """
    options = _given(locals())
    options.pop("allow_partial")
    return _core.run_mc(options, allow_partial)


def particles(
    *,
    alpha: Optional[float] = None,
    monomers: Optional[int] = None,
    monomer: Optional[str] = None,
    s_values: Optional[Sequence[float]] = None,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    out: Optional[str] = None,
    force: bool = False,
    checkpoint_every: Optional[float] = None,
    time_limit: Optional[float] = None,
    resume: Optional[str] = None,
) -> Run:
    """Runs the paper's rod-cluster simulation (``smolsed particles``).

    alpha
        Fall-speed exponent α in (0, 1]. [0.55]
    monomers
        Primary particles per run. [250000]
    monomer
        ``"rods"`` or ``"rosettes"``. [rods]
    s_values
        Outputs when s = M2/M1 reaches each. [20, 50, 150, 400]
    runs, seed
        Independent runs and the seed of run 0. [1, 20040821]
    out, force
        Write the run directory (with ``checkpoint/`` while running) into
        ``out``; ``force=True`` replaces an earlier run there.
    checkpoint_every, time_limit
        Seconds between checkpoints, and after which to checkpoint and stop
        (both need ``out``).
    resume
        Continue the checkpoint in this directory (no other option).

    The returned run also has ``clusters``, ``projections`` and ``samples``.
    Ctrl-C stops within a second; with ``out`` the checkpoint is kept and
    ``smolsed.particles(resume=out)`` continues it.
    """
    options = _given(locals())
    extras = {k: options.pop(k, None) for k in ("out", "checkpoint_every", "time_limit", "resume")}
    options.pop("force")
    return _core.run_particles_py(
        options,
        out=extras["out"],
        force=force,
        checkpoint_every=extras["checkpoint_every"],
        time_limit=extras["time_limit"],
        resume=extras["resume"],
    )


def theory(alpha: float, df: Optional[float] = None) -> dict:
    """The mean-field exponents for the diffsed kernel (``smolsed theory --json``).

    Returns μ = min(0, α − 1/d_f) (paper eq. 9), ν = max(α + 1/d_f, 2/d_f)
    (eq. 10), λ = α + 1/d_f, the self-consistent d_f of eq. 11, the regime
    and the expected small-x shape, and the exponents measured from the
    kernel itself; ``df`` defaults to the self-consistent one.
    """
    return _core.theory(alpha, df)
