"""The notebook API against the CLI: typed cached columns, labelled arrays
and netCDF files, the full analysis, pickles, the exact solutions and the
scan on an executor.

Every expected value is the CLI's file (parsed by Python here) or an
independent closed form, never smolsed's own output read back.
"""

from __future__ import annotations

import concurrent.futures
import csv
import json
import math
import pickle
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import smolsed
from test_smolsed import INTEGER_COLUMNS, assert_same_table, cli, csv_columns

S_VALUES = [20, 50, 150]


@pytest.fixture(scope="module")
def ode_pair(tmp_path_factory):
    """A short default-kernel ODE run from Python and the CLI's run of it."""
    d = tmp_path_factory.mktemp("ode") / "cli"
    cli("run", "--s-values", "20,50,150", "--out", str(d))
    return smolsed.run(s_values=S_VALUES), d


# ------------------------------------------------------------------ columns


def test_columns_are_typed_cached_read_only_and_the_files(ode_pair):
    r, d = ode_pair
    for name in ("moments", "distribution", "fall_speed"):
        assert_same_table(getattr(r, name), d / f"{name}.csv")
    # built once: the same array objects on every access
    assert r.distribution["count"] is r.distribution["count"]
    assert r.distribution["bin"].dtype == np.int64
    with pytest.raises(ValueError):
        r.moments["s"][0] = 0.0
    # the dict is a copy: changing it does not change the run
    m = r.moments
    m["s"] = None
    assert r.moments["s"] is not None


def test_particle_columns_are_typed_as_the_library_holds_them(tmp_path):
    cli("particles", "--monomers", "2000", "--s-values", "4,8", "--seed", "3", "--out", str(tmp_path / "c"))
    r = smolsed.particles(monomers=2000, s_values=[4, 8], seed=3)
    for name in ("moments", "distribution", "clusters", "projections", "samples"):
        table = getattr(r, name)
        assert_same_table(table, tmp_path / "c" / f"{name}.csv")
        for col, v in table.items():
            assert v.dtype == (np.int64 if col in INTEGER_COLUMNS else np.float64), (name, col)


# ------------------------------------------------------------------ xarray and netCDF

try:
    import xarray as xr
except ImportError:  # the xarray tests skip; the package works without it
    xr = None
needs_xarray = pytest.mark.skipif(xr is None, reason="xarray is not installed (pip install ./python[xarray])")


@needs_xarray
def test_to_xarray_has_the_dims_coords_units_and_values(ode_pair):
    r, d = ode_pair
    ds = r.to_xarray()
    assert ds["count"].dims == ("time", "bin")
    assert ds["m0"].dims == ("time",)
    for c in ("t", "s", "m", "m_lo", "m_hi"):
        assert c in ds.coords
        assert ds[c].attrs["units"] == "1" and ds[c].attrs["long_name"]
    for v in ds.data_vars.values():
        assert "units" in v.attrs and v.attrs["long_name"]
    # every row of the CLI's distribution.csv at its (time, bin)
    f = csv_columns(d / "distribution.csv")
    t = ds["t"].values
    for k in range(0, len(f["t"]), 7):
        i = int(np.flatnonzero(t == f["t"][k])[0])
        cell = ds["count"].isel(time=i).sel(bin=f["bin"][k])
        assert float(cell) == f["count"][k]
        assert float(ds["m"].sel(bin=f["bin"][k])) == f["m"][k]
    np.testing.assert_array_equal(ds["s"].values, csv_columns(d / "moments.csv")["s"])
    # parameters as attributes, run.json whole
    assert ds.attrs["engine"] == "ode"
    assert ds.attrs["parameters.kernel.alpha"] == 0.55
    assert json.loads(ds.attrs["run_json"])["engine"] == "ode"
    # one output by label, no float equality
    assert float(ds["count"].isel(time=-1).sum("bin")) == pytest.approx(
        csv_columns(d / "moments.csv")["m0"][-1], rel=1e-10)


@needs_xarray
def test_to_netcdf_round_trips_through_xarray_and_load(ode_pair, tmp_path):
    r, _ = ode_pair
    path = r.to_netcdf(tmp_path / "run.nc")
    with xr.open_dataset(path) as back:
        ds = r.to_xarray()
        for name in list(ds.data_vars) + list(ds.coords):
            np.testing.assert_array_equal(back[name].values, ds[name].values, err_msg=name)
            assert back[name].attrs["units"] == ds[name].attrs["units"]
    loaded = smolsed.load(path)
    for name in r.table_names():
        a, b = getattr(r, name), getattr(loaded, name)
        assert list(a) == list(b), name
        for col in a:
            assert a[col].dtype == b[col].dtype, (name, col)
            np.testing.assert_array_equal(a[col], b[col], err_msg=f"{name}.{col}")
    # the loaded run analyses as the original does
    assert loaded.analyze().exponents == r.analyze().exponents


@needs_xarray
def test_a_particle_run_round_trips_through_netcdf(tmp_path):
    r = smolsed.particles(monomers=2000, s_values=[4, 8], seed=3)
    loaded = smolsed.load(r.to_netcdf(tmp_path / "p.nc"))
    assert loaded.table_names() == r.table_names()
    for name in r.table_names():
        for col, v in getattr(r, name).items():
            np.testing.assert_array_equal(getattr(loaded, name)[col], v, err_msg=f"{name}.{col}")
    assert r.clusters_dataset()["rg"].attrs["long_name"].startswith("radius of gyration")


def test_load_reads_a_cli_run_directory(ode_pair):
    _, d = ode_pair
    r = smolsed.load(d)
    assert r.path == d
    assert_same_table(r.distribution, d / "distribution.csv")


def test_without_xarray_the_error_says_what_to_install(ode_pair, monkeypatch):
    r, _ = ode_pair
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(ImportError, match=r"pip install \./python\[xarray\]"):
        r.to_xarray()


PHYSICAL = ["--temperature", "-45C", "--pressure", "300hPa", "--monomer-length", "100um",
            "--number", "10/L", "--duration", "30min"]


def test_measures_take_units_or_si_numbers_as_the_cli_does(tmp_path):
    cli("run", *PHYSICAL, "--out", str(tmp_path / "c"))
    texts = smolsed.run(temperature="-45C", pressure="300hPa", monomer_length="100um",
                        number="10/L", duration="30min")
    # the same quantities as numbers in SI (K, Pa, m, m^-3, s)
    numbers = smolsed.run(temperature=228.15, pressure=30000.0, monomer_length=1e-4,
                          number=1e4, duration=1800.0)
    assert {"bulk", "spectrum", "fall_speed"} <= set(texts.table_names())
    # -45C is 273.15 - 45 = 228.14999999999998 K, not the literal 228.15: the
    # numbers are compared with the CLI given the same numbers
    cli("run", "--temperature", "228.15", "--pressure", "30000", "--monomer-length", "1e-4",
        "--number", "1e4", "--duration", "1800", "--out", str(tmp_path / "si"))
    for r, d in ((texts, "c"), (numbers, "si")):
        for name in ("moments", "distribution", "bulk", "spectrum", "fall_speed"):
            assert_same_table(getattr(r, name), tmp_path / d / f"{name}.csv")
    with pytest.raises(TypeError, match="temperature"):
        smolsed.run(temperature="warm")
    with pytest.raises(ValueError, match="temperature"):
        smolsed.run(temperature="-400C")


def test_a_size_spectrum_table_starts_a_physical_run_as_on_the_cli(tmp_path):
    # columns from the monomer's 100 um with an exponential tail of 300 um,
    # 10 per litre, units in the header; the Python run is the CLI's
    rows = [(100.0 + 10.0 * k, 10.0 / 300.0 * np.exp(-10.0 * k / 300.0)) for k in range(291)]
    table = tmp_path / "spectrum.csv"
    table.write_text("D [um],dNdD [L^-1 um^-1]\n" + "".join(f"{d},{n:e}\n" for d, n in rows))
    args = ["--temperature", "-45C", "--pressure", "300hPa", "--monomer-length", "100um",
            "--init-file", str(table), "--duration", "30min"]
    cli("run", *args, "--out", str(tmp_path / "c"))
    r = smolsed.run(temperature="-45C", pressure="300hPa", monomer_length="100um",
                    init_file=str(table), duration="30min")
    for name in ("moments", "distribution", "bulk", "spectrum"):
        assert_same_table(getattr(r, name), tmp_path / "c" / f"{name}.csv")
    with pytest.raises(ValueError, match="not both"):
        smolsed.run(temperature="-45C", pressure="300hPa", monomer_length="100um",
                    init_file=str(table), number="10/L", duration="30min")
    # the same table as arrays in SI (D in m, dN/dD in m^-4): the run of the
    # file to the rounding of the file's unit conversion (measured: equal)
    d = np.array([r[0] for r in rows]) * 1e-6
    n = np.array([float(f"{r[1]:e}") for r in rows]) * 1e9  # the file's digits
    a = smolsed.run(temperature="-45C", pressure="300hPa", monomer_length="100um",
                    init=(d, n), duration="30min")
    for name in ("m0", "m1", "m2"):
        np.testing.assert_allclose(a.moments[name], r.moments[name], rtol=1e-14, err_msg=name)
    np.testing.assert_allclose(a.bulk["iwc_kg_m3"], r.bulk["iwc_kg_m3"], rtol=1e-14)
    with pytest.raises(ValueError, match="below the monomer's size"):
        smolsed.run(temperature="-45C", pressure="300hPa", monomer_length="100um",
                    init=(d * 0.5, n), duration="30min")
    # the particle simulation from the file, in Python as on the CLI
    pargs = ["--temperature", "-45C", "--pressure", "300hPa", "--monomer-length", "100um",
             "--init-file", str(table), "--monomers", "20000", "--runs", "1", "--s-values", "20"]
    cli("particles", *pargs, "--out", str(tmp_path / "p"))
    p = smolsed.particles(temperature="-45C", pressure="300hPa", monomer_length="100um",
                          init_file=str(table), monomers=20000, runs=1, s_values=[20])
    for name in ("moments", "distribution", "bulk"):
        assert_same_table(getattr(p, name), tmp_path / "p" / f"{name}.csv")


@needs_xarray
def test_a_physical_run_has_si_units_and_round_trips(tmp_path):
    r = smolsed.run(temperature="-45C", pressure="300hPa", monomer_length="100um",
                    number="10/L", duration="30min")
    ds = r.to_xarray()
    assert ds["t_s"].attrs["units"] == "s"
    bulk = r.table_dataset("bulk")
    assert bulk["iwc_kg_m3"].attrs["units"] == "kg m-3"
    assert bulk["flux_kg_m2_s"].attrs["units"] == "kg m-2 s-1"
    back = smolsed.load(r.to_netcdf(tmp_path / "phys.nc"))
    assert back.table_names() == r.table_names()
    for name in r.table_names():
        for col, v in getattr(r, name).items():
            np.testing.assert_array_equal(getattr(back, name)[col], v, err_msg=f"{name}.{col}")


# ------------------------------------------------------------------ the analysis


def test_analyze_is_smolsed_analyze_with_every_table(ode_pair):
    r, d = ode_pair
    cli("analyze", str(d))
    a = r.analyze()
    expected = json.loads((d / "exponents.json").read_text())
    for key in a:
        if key in ("files", "run_files"):
            continue
        assert key in expected, key
        assert a[key] == expected[key], key
    for name, table in a.tables.items():
        assert_same_table(table, d / f"{name}.csv")
    assert set(a.tables) >= {"scaling", "tau_s", "local_slope", "cumulative"}


# ------------------------------------------------------------------ pickles


def test_runs_and_analyses_pickle(ode_pair):
    r, _ = ode_pair
    back = pickle.loads(pickle.dumps(r))
    assert back.parameters == r.parameters
    for name in r.table_names():
        for col, v in getattr(r, name).items():
            np.testing.assert_array_equal(getattr(back, name)[col], v)
    a = r.analyze()
    b = pickle.loads(pickle.dumps(a))
    assert b.exponents == a.exponents
    np.testing.assert_array_equal(b.scaling["phi"], a.scaling["phi"])
    assert not b.scaling["phi"].flags.writeable


def test_a_pickled_run_goes_to_another_process(ode_pair):
    r, _ = ode_pair
    with concurrent.futures.ProcessPoolExecutor(1) as ex:
        s = ex.submit(_final_s, r).result()
    assert s == r.moments["s"][-1]


def _final_s(run):
    return float(run.moments["s"][-1])


# ------------------------------------------------------------------ array starts


def _same_run(a, b):
    for name in ("moments", "distribution"):
        ta, tb = getattr(a, name), getattr(b, name)
        assert list(ta) == list(tb)
        for col in ta:
            assert ta[col].tobytes() == tb[col].tobytes(), (name, col)


def test_an_array_start_is_the_named_rods_to_the_bit():
    rods = smolsed.run(s_values=S_VALUES)
    _same_run(smolsed.run(s_values=S_VALUES, init=([1, 2], [0.5, 0.5])), rods)
    _same_run(smolsed.run(s_values=S_VALUES, init=(np.array([1.0, 2.0]), np.array([0.5, 0.5]))), rods)
    mc = dict(particles=20_000, runs=2, seed=4, s_values=[5, 10])
    _same_run(smolsed.mc(init=([1, 2], [0.5, 0.5]), **mc), smolsed.mc(init="rods", **mc))
    # numbers on bin edges: the bins [0.5, 1.5) and [1.5, 2.5) hold the masses 1 and 2
    _same_run(smolsed.run(s_values=S_VALUES, init=([0.5, 1.5, 2.5], [0.5, 0.5])), rods)


def test_numbers_on_bin_edges_are_shared_by_the_whole_masses_of_each_bin():
    # [1, 3) holds 1 and 2, [3, 4) holds 3: the same run as the points
    a = smolsed.run(s_values=[20], init=([1, 3, 4], [0.6, 0.4]))
    b = smolsed.run(s_values=[20], init=([1, 2, 3], [0.3, 0.3, 0.4]))
    _same_run(a, b)


def test_an_array_start_meets_the_exact_solution_at_another_n0():
    # 2 clusters of mass 1 per unit volume: K = 1 gives n_k = n0 T^(k-1)/(1+T)^(k+1), T = n0 t/2
    t = [0.5, 2.0]
    r = smolsed.run(kernel="constant", init=([1.0], [2.0]), max_mass=2000, exact_below=2000, times=t)
    d = r.distribution
    rows = d["m"] <= 20
    want = smolsed.exact.constant(d["m"][rows], d["t"][rows], 2.0)
    rel = np.max(np.abs(d["count"][rows] - want) / want)
    assert rel < 1e-6, rel  # measured 1.4e-7


@pytest.mark.parametrize("init, words", [
    (([1, 2, 3], [0.5]), "one number per mass"),
    (([1.2, 1.8, 3], [0.5, 0.5]), "holds no whole mass"),
    (([1, 3, 2], [0.5, 0.5]), "do not increase"),
    (([0.5, 2], [0.5, 0.5]), "mass 0.5"),
    (([2, 1], [0.5, 0.5]), "increase"),
    (([1, 2], [0.5, -0.5]), "number -0.5"),
    ("rods-ish", "init"),
])
def test_a_bad_array_start_is_refused_with_its_numbers(init, words):
    with pytest.raises((ValueError, TypeError), match=words):
        smolsed.run(init=init, s_values=[20])


def test_an_array_start_sets_n0_and_the_mc_wants_whole_masses():
    with pytest.raises(ValueError, match="n0"):
        smolsed.run(init=([1, 2], [0.5, 0.5]), n0=2.0)
    with pytest.raises(ValueError, match="not whole|whole masses"):
        smolsed.mc(init=([1, 2.5], [0.5, 0.5]), particles=1000, s_values=[5])


# ------------------------------------------------------------------ exact solutions


@pytest.mark.parametrize("kernel", ["constant", "sum", "product"])
def test_exact_solutions_meet_the_cli_exact_kernel_runs(kernel, tmp_path):
    # fully discrete (every mass its own bin up to 2000), monodisperse start, n0 = 1
    times = {"constant": [1.0, 4.0], "sum": [0.5, 1.0], "product": [0.3, 0.6]}[kernel]
    cli("run", "--kernel", kernel, "--init", "monodisperse", "--max-mass", "2000",
        "--exact-below", "2000", "--times", ",".join(map(str, times)), "--out", str(tmp_path / "c"))
    f = csv_columns(tmp_path / "c" / "distribution.csv")
    m = csv_columns(tmp_path / "c" / "moments.csv")
    exact = getattr(smolsed.exact, kernel)
    worst = 0.0
    for t in times:
        rows = (f["t"] == t) & (f["m"] <= 20)
        want = exact(f["m"][rows], t, 1.0)
        worst = max(worst, float(np.max(np.abs(f["count"][rows] - want) / want)))
    # measured: 1.4e-7 (constant), 1.5e-8 (sum), 2.5e-7 (product) relative at masses ≤ 20
    assert worst < 1e-6, worst
    mom = smolsed.exact.moments(kernel, m["t"], 1.0)
    np.testing.assert_allclose(m["m0"], mom["m0"], rtol=2e-9)  # measured 2.7e-10 (constant)
    np.testing.assert_allclose(m["m1"], mom["m1"], rtol=1e-11)  # measured 1.0e-12 (product)
    np.testing.assert_allclose(m["m2"], mom["m2"], rtol=5e-10)  # measured 5.3e-11 (sum)


# ------------------------------------------------------------------ scans


def _cli_summary(path: Path) -> dict:
    with open(path) as fh:
        return list(csv.DictReader(fh))


WALL = ("wall_s", "seconds", "cpu_s")


def _same_summary(got, path: Path) -> None:
    want = _cli_summary(path)
    got_rows = got.to_dict("records") if hasattr(got, "to_dict") else [
        {k: got[k][i] for k in got} for i in range(len(next(iter(got.values()))))
    ]
    assert len(got_rows) == len(want)
    for g, w in zip(got_rows, want):
        assert list(g) == list(w)
        for k, v in w.items():
            if any(x in k for x in WALL):
                continue
            if v == "":
                assert g[k] is None or (isinstance(g[k], float) and math.isnan(g[k])), k
            else:
                try:
                    assert float(g[k]) == float(v), k
                except ValueError:
                    assert str(g[k]) == v, k


SCAN = dict(alpha=[0.5, 0.6], s_values=[20, 50, 150])


@pytest.fixture(scope="module")
def cli_scan(tmp_path_factory):
    d = tmp_path_factory.mktemp("scan") / "cli"
    cli("scan", "--alpha", "0.5,0.6", "--s-values", "20,50,150", "--out", str(d))
    return d


def test_scan_on_threads_is_the_cli_scan(cli_scan):
    _same_summary(smolsed.scan(**SCAN), cli_scan / "summary.csv")


def test_scan_on_a_process_pool_is_the_cli_scan(cli_scan, tmp_path):
    with concurrent.futures.ProcessPoolExecutor(2) as ex:
        got = smolsed.scan(executor=ex, out=tmp_path / "py", **SCAN)
    _same_summary(got, cli_scan / "summary.csv")
    # out= is the CLI's scan directory: the CLI's summary of it is the same
    assert (tmp_path / "py" / "scan.json").is_file()
    _same_summary(got, tmp_path / "py" / "summary.csv")


def test_scan_on_a_local_dask_cluster_is_the_cli_scan(cli_scan):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        got = smolsed.scan(executor=client.get_executor(), **SCAN)
    _same_summary(got, cli_scan / "summary.csv")


# ------------------------------------------------------------------ conventions


def test_repr_says_engine_kernel_outputs_and_final_s(ode_pair):
    r, _ = ode_pair
    text = repr(r)
    assert text.startswith("<smolsed.Run ode, kernel diffsed (alpha = 0.55")
    assert "3 outputs" in text and "final s = 150" in text


def test_threads_do_not_change_the_numbers_and_progress_reports(ode_pair):
    r, _ = ode_pair
    one = smolsed.run(s_values=S_VALUES, threads=1)
    for name in ("moments", "distribution"):
        for col, v in getattr(r, name).items():
            np.testing.assert_array_equal(getattr(one, name)[col], v)
    pytest.importorskip("tqdm")
    smolsed.run(s_values=S_VALUES, progress=True)  # draws a bar; must not fail


def test_the_version_is_cargo_s():
    root = Path(__file__).resolve().parents[2]

    def version(path, section):
        text = path.read_text()
        return text.split(f"[{section}]", 1)[1].split('version = "', 1)[1].split('"', 1)[0]

    workspace = version(root / "Cargo.toml", "workspace.package")
    assert smolsed.__version__ == workspace == version(root / "python" / "Cargo.toml", "package")
    from importlib.metadata import version as installed

    assert installed("smolsed") == smolsed.__version__


def test_the_python_guide_runs(tmp_path, monkeypatch):
    """Every python block of docs/guide/python.md, in order, in one namespace."""
    root = Path(__file__).resolve().parents[2]
    text = (root / "docs" / "guide" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 5
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__guide__"}
    for k, block in enumerate(blocks):
        exec(compile(block, f"docs/guide/python.md block {k}", "exec"), namespace)
    assert (tmp_path / "scan" / "summary.csv").is_file()


def test_theory_has_the_keys_of_its_typed_dict():
    from smolsed._types import Theory

    assert set(smolsed.theory(0.55)) == set(Theory.__annotations__)


def test_scan_shards_merge_into_the_cli_scan(cli_scan, tmp_path):
    shards = []
    for i in range(2):
        shards.append(tmp_path / f"shard-{i}")
        smolsed.scan(shard=(i, 2), out=shards[-1], **SCAN)
    merged = smolsed.merge(shards, tmp_path / "merged")
    rows = _cli_summary(merged / "summary.csv")
    assert [r["point"] for r in rows] == [r["point"] for r in _cli_summary(cli_scan / "summary.csv")]
    _same_summary(smolsed.scan(out=merged, **SCAN), cli_scan / "summary.csv")  # complete: nothing run again


def test_the_snowflake_guide_python_block_is_the_cli_command(tmp_path, monkeypatch):
    """docs/guide/snowflakes.md's Python twin of its first command gives the
    CLI's bulk.csv numbers (N after 30 minutes, 9.42e3 m^-3 as the guide says)."""
    root = Path(__file__).resolve().parents[2]
    text = (root / "docs" / "guide" / "snowflakes.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 1
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__guide__"}
    exec(compile(blocks[0], "docs/guide/snowflakes.md", "exec"), namespace)
    run = namespace["run"]
    assert f"{run.bulk['n_m3'][-1]:.2e}" == "9.42e+03"
    assert "9.42·10³ m⁻³" in text
    cli("run", "--temperature", "-45C", "--pressure", "300hPa", "--monomer", "rosettes",
        "--monomer-length", "100um", "--number", "10/L", "--duration", "30min", "--out", "cli")
    cli_bulk = np.genfromtxt(tmp_path / "cli" / "bulk.csv", delimiter=",", names=True)
    np.testing.assert_array_equal(cli_bulk["n_m3"], run.bulk["n_m3"])


def test_the_analysis_keys_are_those_of_the_exponents_typed_dict():
    from smolsed._types import Exponents

    keys = set(Exponents.__annotations__)
    ode = smolsed.run(s_values=[20, 50, 150]).analyze()
    rods = smolsed.particles(monomers=20_000, runs=4, s_values=[10, 20, 40], seed=2).analyze()
    assert set(ode) <= keys, set(ode) - keys
    assert set(rods) <= keys, set(rods) - keys
    assert keys <= set(ode) | set(rods) | {"analysed"}, keys - set(ode) - set(rods)


@pytest.mark.parametrize("call", [
    lambda: smolsed.theory(alpha=True),
    lambda: smolsed.theory(0.55, df=True),
    lambda: smolsed.scan(alpha=[True, 0.55], s_values=[20]),
    lambda: smolsed.scan(alpha=[[0.4, 0.55]], s_values=[20]),
    lambda: smolsed.run(init=([True, 2], [0.5, 0.5]), s_values=[20]),
    lambda: smolsed.run(init=(np.array([1, 2]), np.array([True, True])), s_values=[20]),
])
def test_bools_and_nested_lists_are_not_numbers(call):
    with pytest.raises(TypeError):
        call()


def test_numpy_arrays_are_the_lists_they_hold():
    # a 1-D array is its list, the same run as the list (equal moments); a
    # 2-D array or an array where one number is meant names the option
    listed = smolsed.run(s_values=[20, 50]).moments
    for arr in (np.array([20.0, 50.0]), np.array([20, 50])):
        got = smolsed.run(s_values=arr).moments
        assert np.array_equal(got["t"], listed["t"]) and np.array_equal(got["m0"], listed["m0"])
    with pytest.raises(TypeError, match="s_values must be a list of numbers"):
        smolsed.run(s_values=np.array([[20.0], [50.0]]))
    with pytest.raises(TypeError, match="alpha must be a number"):
        smolsed.run(alpha=np.array([0.6]), s_values=[20])
    assert smolsed.run(alpha=np.array(0.6), s_values=[20]).moments["s"][0] == 20.0
    with pytest.raises(TypeError, match="alpha must be a number, got an array"):
        smolsed.theory(np.array([0.5, 0.6]))
    with pytest.raises(TypeError, match="alpha must be a real number"):
        smolsed.theory(0.6 + 0j)
    # a value of no option type names its option
    with pytest.raises(TypeError, match="^n0: expected a number"):
        smolsed.run(n0=1 + 0j)


def test_a_non_whole_mass_in_the_exact_region_is_refused():
    with pytest.raises(ValueError, match="whole masses"):
        smolsed.run(init=([1.3, 2], [0.5, 0.5]), times=[1e-9])


def test_a_runs_warnings_are_python_warnings():
    # the capped grid of the CLI's warning: 74% of the mass lost by s = 100
    with pytest.warns(smolsed.RunWarning, match="left the grid"):
        r = smolsed.run(max_mass=200, s_values=[20, 50, 100])
    assert r.parameters["warnings"], "the warning is in run.json too"
    # a run without warnings issues none
    import warnings as w
    with w.catch_warnings():
        w.simplefilter("error", smolsed.RunWarning)
        smolsed.run(s_values=[20])


def test_a_named_spectrum_is_the_start_of_its_closed_form():
    # exponential:20 binned at unit width is geometric: p_k = q^(k-1) (1 - q),
    # q = e^(-1/20); the same start given as arrays gives the same run
    q = np.exp(-1 / 20)
    k = np.arange(1, 775)
    p = q ** (k - 1) * (1 - q)
    named = smolsed.run(init="exponential:20", s_values=[60, 150]).moments
    arrays = smolsed.run(init=(k.astype(float), p / p.sum()), s_values=[60, 150]).moments
    np.testing.assert_allclose(named["t"], arrays["t"], rtol=1e-9)
    np.testing.assert_allclose(named["m0"], arrays["m0"], rtol=1e-9)
