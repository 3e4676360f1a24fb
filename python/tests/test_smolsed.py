"""The Python package against the CLI, exact solutions and bad input.

The CLI binary is the one ``./test.sh`` builds (``target/ci/smolsed``, or
``target/release/smolsed`` from ``cargo build --release``); ``SMOLSED_BIN``
overrides its path.
"""

from __future__ import annotations

import inspect
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import smolsed

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("SMOLSED_BIN", ROOT / "target" / "release" / "smolsed"))
if "SMOLSED_BIN" not in os.environ and not BIN.exists():
    BIN = ROOT / "target" / "ci" / "smolsed"


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    if not BIN.exists():
        pytest.skip(f"the CLI binary {BIN} is not built (cargo build --release)")
    return subprocess.run([str(BIN), *args], capture_output=True, text=True, check=check)


# The columns the library holds as whole numbers (indices and counts); the
# masses of clusters.csv are rod lengths, real numbers even when whole.
INTEGER_COLUMNS = {"bin", "run", "rods", "cluster", "rod", "bins", "clusters"}


def csv_columns(path: Path) -> dict:
    """A CSV file's columns by name, parsed by Python (not by smolsed):
    int64 for INTEGER_COLUMNS (every field an integer literal), float64
    for the others."""
    lines = path.read_text().splitlines()
    names = lines[0].split(",")
    fields = [l.split(",") for l in lines[1:]]
    out = {}
    for k, n in enumerate(names):
        col = [f[k] for f in fields]
        if n in INTEGER_COLUMNS:
            assert all(re.fullmatch(r"[0-9]+", v) for v in col), (path, n)
            out[n] = np.array([int(v) for v in col], dtype=np.int64)
        else:
            out[n] = np.array([float(v) for v in col], dtype=np.float64)
    return out


def assert_same_table(table: dict, path: Path) -> None:
    """Same columns, in the file's order, the file's type (int64 for the
    integer columns) and the same values to the last digit, read-only."""
    expected = csv_columns(path)
    assert list(table) == list(expected)
    for name, col in expected.items():
        assert table[name].dtype == col.dtype, name
        assert not table[name].flags.writeable, name
        np.testing.assert_array_equal(table[name], col, err_msg=name)


# ------------------------------------------------------------------ the CLI's numbers


def test_default_run_is_the_cli_default_run(tmp_path):
    cli("run", "--out", str(tmp_path / "cli"))
    r = smolsed.run()
    assert_same_table(r.moments, tmp_path / "cli" / "moments.csv")
    assert_same_table(r.distribution, tmp_path / "cli" / "distribution.csv")
    p = r.parameters
    assert p["engine"] == "ode" and p["parameters"]["kernel"]["alpha"] == 0.55
    # the saved directory is the CLI's, byte for byte but for run.json's
    # command line and wall times
    d = r.save(tmp_path / "py")
    for name in ("moments.csv", "distribution.csv"):
        assert (d / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    a = json.loads((d / "run.json").read_text())
    b = json.loads((tmp_path / "cli" / "run.json").read_text())
    assert a["parameters"] == b["parameters"]
    assert a["command_line"][:2] == ["python", "smolsed.run"]


def test_options_are_the_cli_flags(tmp_path):
    opts = dict(kernel="sum", init="monodisperse", times=[0.5, 1.0, 2.0], bins_per_decade=30,
                exact_below=40, rtol=1e-8, scheme="fixed-pivot", method="rodas4", n0=2.0)
    cli("run", "--kernel", "sum", "--init", "monodisperse", "--times", "0.5,1,2",
        "--bins-per-decade", "30", "--exact-below", "40", "--rtol", "1e-8",
        "--scheme", "fixed-pivot", "--method", "rodas4", "--n0", "2", "--out", str(tmp_path / "c"))
    r = smolsed.run(**opts)
    assert_same_table(r.moments, tmp_path / "c" / "moments.csv")
    assert_same_table(r.distribution, tmp_path / "c" / "distribution.csv")


def test_discrete_sums_are_the_cli_flag(tmp_path):
    cli("run", "--kernel", "sum", "--init", "monodisperse", "--exact-below", "300", "--max-mass", "300",
        "--times", "0.5", "--discrete-sums", "direct", "--out", str(tmp_path / "c"))
    r = smolsed.run(kernel="sum", init="monodisperse", exact_below=300, max_mass=300, times=[0.5],
                    discrete_sums="direct")
    assert_same_table(r.distribution, tmp_path / "c" / "distribution.csv")
    assert r.parameters["solver"]["sums"] == "direct"
    with pytest.raises(ValueError, match="discrete_sums"):
        smolsed.run(discrete_sums="magic")


def test_mc_with_the_same_seed_is_the_cli_mc(tmp_path):
    cli("mc", "--particles", "4000", "--runs", "3", "--seed", "7", "--s-values", "3,8",
        "--out", str(tmp_path / "c"))
    r = smolsed.mc(particles=4000, runs=3, seed=7, s_values=[3, 8])
    assert_same_table(r.moments, tmp_path / "c" / "moments.csv")
    assert_same_table(r.distribution, tmp_path / "c" / "distribution.csv")
    assert "m0_se" in r.moments and "count_se" in r.distribution


def test_particles_with_the_same_seed_are_the_cli_particles(tmp_path):
    cli("particles", "--monomers", "3000", "--runs", "2", "--seed", "5", "--s-values", "4,10",
        "--alpha", "0.55", "--out", str(tmp_path / "c"))
    r = smolsed.particles(monomers=3000, runs=2, seed=5, s_values=[4, 10], alpha=0.55)
    for name in ("moments", "distribution", "clusters", "projections", "samples"):
        assert_same_table(getattr(r, name), tmp_path / "c" / f"{name}.csv")
    assert smolsed.run().clusters is None


def test_saved_run_works_with_every_cli_command(tmp_path):
    r = smolsed.run(s_values=[20, 50, 150])
    d = r.save(tmp_path / "d")
    cli("analyze", str(d))
    cli("plot", str(d))
    assert (d / "figures" / "phi_collapse.png").exists()
    # the analysis from Python is the CLI's exponents.json: the same keys,
    # the same numbers to 1e-9 (the run in memory holds the engine's full
    # precision, the CLI reads the files' 13 digits), and exactly the same
    # from the run read back; the file alone records the digests of the
    # tables it analysed and wrote (`analysed`)
    on_disk = json.loads((d / "exponents.json").read_text())
    assert set(on_disk["analysed"]["run_files"]) == {"moments.csv", "distribution.csv"}
    mine = r.analyze()
    assert set(mine) == set(on_disk) - {"analysed"}
    assert math.isclose(mine["tau"], on_disk["tau"], rel_tol=1e-9)
    assert smolsed.load(d).analyze()["tau"] == on_disk["tau"]
    # and load() reads it back with the same tables
    again = smolsed.load(d)
    for name in ("moments", "distribution"):
        for col, v in getattr(r, name).items():
            np.testing.assert_array_equal(getattr(again, name)[col], v)
    assert again.path == d


def test_analyze_windows_are_the_cli_windows(tmp_path):
    r = smolsed.run(s_values=[20, 50, 150, 400])
    d = r.save(tmp_path / "d")
    cli("analyze", str(d), "--tau-window", "0.01:0.1", "--tail-window", "1:4")
    on_disk = json.loads((d / "exponents.json").read_text())
    mine = smolsed.load(d).analyze(tau_window=(0.01, 0.1), tail_window=(1, 4))
    assert mine["tau"] == on_disk["tau"] and mine["theta"] == on_disk["theta"]


def test_theory_is_smolsed_theory_json():
    out = json.loads(cli("theory", "--alpha", "0.55", "--json").stdout)
    row = out[0] if isinstance(out, list) else out
    assert smolsed.theory(0.55) == row
    t = smolsed.theory(0.4, df=2.5)
    assert t["df"] == 2.5 and math.isclose(t["nu"], max(0.4 + 1 / 2.5, 2 / 2.5))


# ------------------------------------------------------------------ user kernels


def relative_difference(a: dict, b: dict, columns) -> float:
    worst = 0.0
    for c in columns:
        x, y = a[c], b[c]
        scale = np.maximum(np.abs(x), np.abs(y))
        nz = scale > 0
        worst = max(worst, float(np.max(np.abs(x - y)[nz] / scale[nz], initial=0.0)))
    return worst


def test_a_callable_reproduces_the_builtin_sum_kernel():
    o = dict(init="monodisperse", times=[0.5, 1.0, 2.0], rtol=1e-8)
    # a callable has no degree of homogeneity, so it takes the full pair
    # tables; the built-in kernel on the same tables (its default, the
    # scaled tables, agrees to rounding but steps differently)
    builtin = smolsed.run(kernel="sum", discrete_sums="tables", **o)
    mine = smolsed.run(kernel=lambda x, y: x + y, **o)
    assert relative_difference(mine.moments, builtin.moments, ["m0", "m1", "m2", "m3"]) <= 1e-9
    assert relative_difference(mine.distribution, builtin.distribution, ["count"]) <= 1e-9
    assert mine.parameters["parameters"]["kernel"]["name"] == "user"
    assert mine.parameters["kernel"]["name"] == "user"


def test_a_callable_reproduces_the_builtin_diffsed_kernel():
    a, df = 0.55, 1 / (1 - 0.55)

    def diffsed(x, y):
        e = a - 1 / df
        return np.abs(x**e - y**e) * (x ** (1 / df) + y ** (1 / df)) ** 2

    builtin = smolsed.run(s_values=[20, 50])
    mine = smolsed.run(kernel=diffsed, s_values=[20, 50])
    assert relative_difference(mine.moments, builtin.moments, ["t", "m0", "m2"]) <= 1e-9


def test_a_callable_constant_kernel_meets_the_exact_discrete_solution():
    # K = 1 from monomers, n0 = 1: n_k(t) = (t/2)^(k-1) / (1 + t/2)^(k+1)
    # (Smoluchowski 1916); the solver issue's accuracy: every n_k above
    # 1e-12 within 10 × rtol on the fully discrete grid.
    rtol = 1e-8
    r = smolsed.run(kernel=lambda x, y: np.ones_like(x), init="monodisperse", times=[1.0, 5.0],
                    exact_below=200, max_mass=200, rtol=rtol, atol=1e-20)
    d = r.distribution
    worst = 0.0
    for t in (1.0, 5.0):
        at = d["t"] == t
        k, n = d["m"][at], d["count"][at]
        exact = (t / 2) ** (k - 1) / (1 + t / 2) ** (k + 1)
        keep = exact > 1e-12
        worst = max(worst, float(np.max(np.abs(n[keep] / exact[keep] - 1))))
    assert worst <= 10 * rtol, worst
    m = r.moments
    np.testing.assert_allclose(m["m0"], 1 / (1 + m["t"] / 2), rtol=10 * rtol)


def test_a_callable_kernel_drives_the_monte_carlo():
    # the MC's mean M0 against the exact 1/(1 + t/2) of K = 1 at 4 standard errors
    r = smolsed.mc(kernel=lambda x, y: np.ones_like(x), init="monodisperse", times=[1.0, 3.0],
                   particles=20000, runs=4, seed=3)
    m = r.moments
    exact = 1 / (1 + m["t"] / 2)
    assert np.all(np.abs(m["m0"] - exact) <= 4 * m["m0_se"] + 1e-12)
    # the majorant is the library's numerical bound, 1.5 × the largest value
    # on each box: for K = 1 exactly 2 proposals in 3 are accepted
    c = r.parameters["counters"]
    p = 1 / 1.5
    assert abs(c["acceptance_ratio"] - p) <= 5 * math.sqrt(p * (1 - p) / c["proposals"])


def test_a_callable_sum_kernel_in_the_monte_carlo_meets_the_exact_moments():
    # K = x + y from a monodisperse start: M0 = e^-t, M2 = e^2t (M1 = 1), at
    # 4 standard errors; a kernel that uses its arguments, so a Monte Carlo
    # handing it wrong masses would miss
    r = smolsed.mc(kernel=lambda x, y: x + y, init="monodisperse", times=[0.5, 1.0],
                   particles=20000, runs=4, seed=5)
    m = r.moments
    t = np.asarray(m["t"])
    assert np.all(np.abs(m["m0"] - np.exp(-t)) <= 4 * m["m0_se"])
    assert np.all(np.abs(m["m2"] - np.exp(2 * t)) <= 4 * m["m2_se"])


def test_a_peak_the_default_majorant_misses_raises_naming_the_bound():
    # K = 1 with a plateau of 101 on the whole masses 34..63, where the
    # default majorant's 9 x 9 grid of the class box (32, 64] has no point:
    # the bound is 1.5 there, and the first such pair proposed must raise
    def plateau(x, y):
        x, y = np.asarray(x), np.asarray(y)
        inside = lambda m: (m == np.round(m)) & (m >= 34) & (m <= 63)
        return np.where(inside(x) & inside(y), 101.0, 1.0)
    with pytest.raises(smolsed.SolverError, match=r"exceeds its bound 1\.500000e0: the majorant misses a peak"):
        smolsed.mc(kernel=plateau, init="monodisperse", times=[20, 60], particles=20000, runs=2, seed=1)


def test_a_gelling_callable_in_the_monte_carlo_stops_at_its_gel():
    # K = xy gels at t = 1 (the built-in is refused past it before it starts);
    # the callable's degree 2 is sampled and the run stops once one cluster
    # holds 10% of the mass beside a sol of small clusters, shortly after t = 1
    with pytest.raises(smolsed.SolverError, match=r"gels: by t = 1\.[01]"):
        smolsed.mc(kernel=lambda x, y: x * y, init="monodisperse", times=[0.5, 3.0],
                   particles=20000, runs=2, seed=5)
    # and below the gel time it runs
    r = smolsed.mc(kernel=lambda x, y: x * y, init="monodisperse", times=[0.5],
                   particles=20000, runs=2, seed=5)
    assert abs(r.moments["m2"][0] - 2.0) <= 4 * r.moments["m2_se"][0]


def test_a_scalar_returning_callable_is_broadcast():
    r = smolsed.run(kernel=lambda x, y: 1.0, init="monodisperse", times=[1.0])
    assert math.isclose(r.moments["m0"][0], 1 / 1.5, rel_tol=1e-6)


@pytest.mark.parametrize(
    "kernel, words",
    [
        (lambda x, y: x, "not symmetric"),
        (lambda x, y: -(x + y), "non-negative"),
        (lambda x, y: np.full_like(x, np.nan), "finite"),
    ],
)
def test_a_bad_callable_is_a_value_error_naming_a_point(kernel, words):
    with pytest.raises(ValueError, match=words) as e:
        smolsed.run(kernel=kernel, init="monodisperse", times=[1.0])
    assert re.search(r"kernel\([0-9.e+-]+, [0-9.e+-]+\)", str(e.value))


def test_a_raising_callable_raises_its_own_error():
    def broken(x, y):
        raise ZeroDivisionError("my kernel")

    with pytest.raises(ZeroDivisionError, match="my kernel"):
        smolsed.run(kernel=broken, init="monodisperse", times=[1.0])


# ------------------------------------------------------------------ bad input


@pytest.mark.parametrize(
    "call, error, words",
    [
        (lambda: smolsed.run(alpha=float("nan")), ValueError, "alpha"),
        (lambda: smolsed.run(alpha=1.5), ValueError, "alpha"),
        (lambda: smolsed.run(max_mass=-3), ValueError, "max_mass"),
        (lambda: smolsed.run(times=[2, 1]), ValueError, "times must be strictly increasing"),
        (lambda: smolsed.run(times=[1], s_values=[20]), ValueError, "either"),
        (lambda: smolsed.run(kernel="nope"), ValueError, "nope"),
        (lambda: smolsed.run(kernel="sum", alpha=0.5), ValueError, "diffsed kernel only"),
        (lambda: smolsed.run(kernel=lambda x, y: x + y, alpha=0.5), ValueError, "diffsed kernel only"),
        (lambda: smolsed.run(exact_below=-3), ValueError, "exact_below"),
        (lambda: smolsed.run(kernel=3), TypeError, "kernel must be"),
        (lambda: smolsed.run(bogus=1), TypeError, "bogus"),
        (lambda: smolsed.run(0.5), TypeError, "positional"),
        (lambda: smolsed.mc(runs=0), ValueError, "runs"),
        (lambda: smolsed.mc(seed=-1), ValueError, "seed"),
        (lambda: smolsed.particles(monomers=1), ValueError, "monomers"),
        (lambda: smolsed.particles(monomer="cubes"), ValueError, "cubes"),
        (lambda: smolsed.particles(checkpoint_every=5), ValueError, "out="),
        (lambda: smolsed.theory(2.0), ValueError, "alpha"),
        (lambda: smolsed.load("/nonexistent/run"), ValueError, "nonexistent"),
        # numbers are numbers: bools, nested lists and out-of-range integers
        # are refused saying what was given
        (lambda: smolsed.run(alpha=True), TypeError, "alpha must be a number, got true"),
        (lambda: smolsed.run(bins_per_decade=True), TypeError, "bins_per_decade .* got true"),
        (lambda: smolsed.run(s_values=[[20, 50], [150, 400]]), TypeError, r"s_values must be a list of numbers, got \[\[20,50\]"),
        (lambda: smolsed.mc(seed=2**70), ValueError, "seed must be a whole number, at least 0 and below 2\\^64 .*, got 1180591620717411303424"),
        (lambda: smolsed.run(alpha="0.5"), TypeError, "alpha must be a number, got '0.5'"),
        (lambda: smolsed.run(df=3, s_values=[20]), ValueError, None),
        (lambda: smolsed.particles(df=2.2), TypeError, "unexpected keyword argument 'df'"),
    ],
)
def test_bad_input_raises_with_a_one_line_message(call, error, words):
    if words is None:
        # a valid value: no error of the conversion (df = 3 is an int, a number)
        call()
        return
    with pytest.raises(error, match=words) as e:
        call()
    assert "\n" not in str(e.value)


def test_help_shows_numpydoc_sections_and_every_keyword_of_the_library():
    for f, engine in [(smolsed.run, "ode"), (smolsed.mc, "mc"), (smolsed.particles, "particles")]:
        doc = f.__doc__
        for section in ("Parameters\n----------", "Returns\n-------", "Raises\n------", "Examples\n--------"):
            assert section in doc, (f.__name__, section)
        names = [o["name"] for o in smolsed._core.option_specs() if engine in o["engines"]]
        params = list(inspect.signature(f).parameters)
        assert params[: len(names)] == names
        for n in names:
            assert f"\n{n} : " in doc, (f.__name__, n)


def test_a_taken_directory_is_refused_and_force_replaces_it(tmp_path):
    r = smolsed.run(s_values=[20])
    r.save(tmp_path / "d")
    with pytest.raises(FileExistsError, match="force=True"):
        r.save(tmp_path / "d")
    r.save(tmp_path / "d", force=True)


def test_an_mc_that_stops_early_says_so():
    with pytest.raises(smolsed.IncompleteRunError, match="allow_partial") as e:
        smolsed.mc(particles=1000, runs=2, s_values=[20, 50, 150, 400, 1000])
    assert len(e.value.run.moments["t"]) < 5
    ok = smolsed.mc(particles=1000, runs=2, s_values=[20, 50, 150, 400, 1000], allow_partial=True)
    assert len(ok.moments["t"]) == len(e.value.run.moments["t"])


def test_a_numerical_failure_is_a_solver_error():
    # a step size that underflows: atol far below round-off with rtol at its floor
    with pytest.raises(smolsed.SolverError):
        smolsed.run(kernel="product", init="monodisperse", times=[0.999999], exact_below=60,
                    max_mass=60, rtol=1e-12, atol=1e-300)


def test_to_pandas_needs_pandas():
    r = smolsed.run(s_values=[20])
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pip install pandas"):
            r.to_pandas()
    else:
        frames = r.to_pandas()
        assert list(frames["moments"].columns) == list(r.moments)


# ------------------------------------------------------------------ Ctrl-C


def test_ctrl_c_stops_a_long_run_within_a_second(tmp_path):
    # the signal goes once the engine is running: the child's progress
    # callback (called every 50 ms while the engine works) says so; a fixed
    # sleep raced the run's speed under load
    script = (
        "import signal, smolsed, sys, time\n"
        # a shell that starts a job in the background (as a CI script may)
        # hands it SIGINT ignored, and Python then keeps it ignored: restore
        # Python's own Ctrl-C, which is what a user has
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "class Seen:\n"
        "    def __init__(self, enabled, description):\n"
        "        self.first = True\n"
        "    callback = property(lambda self: self)\n"
        "    def __call__(self, fraction, text):\n"
        "        if self.first:\n"
        "            self.first = False\n"
        "            print('running', flush=True)\n"
        "    def __enter__(self):\n"
        "        return self\n"
        "    def __exit__(self, *exc):\n"
        "        pass\n"
        "smolsed.Bar = Seen\n"
        "try:\n"
        # 16 s unloaded (5 600 steps on ~1600 bins): still going when the signal comes
        "    smolsed.run(s_values=[1e11], bins_per_decade=120, rtol=1e-12, atol=1e-20, progress=True)\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', time.time(), flush=True)\n"
        "    sys.exit(7)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "running"
    time.sleep(0.5)
    sent = time.time()
    p.send_signal(signal.SIGINT)
    try:
        out, _ = p.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("the run did not stop within 30 s of SIGINT")
    assert p.returncode == 7, out
    stopped = float(out.split()[1])
    assert stopped - sent < 1.0, f"stopped {stopped - sent:.2f} s after SIGINT"


# ------------------------------------------------------------------ the README's example


def test_the_readme_example_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    m = re.search(r"<!-- python-example -->\s*```python\n(.*?)```", text, re.S)
    assert m, "README.md has no python example block"
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    exec(compile(m.group(1), "README.md", "exec"), {"__name__": "__readme__"})
    assert (tmp_path / "phi_collapse.png").stat().st_size > 10_000
