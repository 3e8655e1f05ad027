"""The Python package against the CLI: same bits, same errors, Ctrl-C, memory.

Needs the package installed (``pip install ./crates/python``) and the CLI binary
(``SWEEP_BIN``, default ``target/release/sweep`` of this repository).
"""

from __future__ import annotations

import _thread
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import quarter_sweep as qs

REPO = Path(__file__).resolve().parents[3]
SMOKE = REPO / "sweeps" / "smoke.yaml"
SWEEP_BIN = os.environ.get("SWEEP_BIN", str(REPO / "target" / "release" / "sweep"))


def cli_run(spec: Path, out: Path) -> Path:
    subprocess.run([SWEEP_BIN, "run", str(spec), "--out", str(out), "--quiet"], check=True)
    return out


def assert_same_bits(a: pl.DataFrame, b: pl.DataFrame) -> None:
    """Every column equal: the same dtype, the same nulls, floats bit for bit."""
    assert a.columns == b.columns
    assert a.height == b.height
    for name in a.columns:
        x, y = a[name], b[name]
        assert x.dtype == y.dtype, name
        assert (x.is_null() == y.is_null()).all(), name
        if x.dtype == pl.Float64:
            xb = x.fill_null(0.0).to_numpy().view(np.uint64)
            yb = y.fill_null(0.0).to_numpy().view(np.uint64)
            assert np.array_equal(xb, yb), name
        else:
            assert x.cast(pl.String).equals(y.cast(pl.String)) if x.dtype == pl.Categorical else x.equals(y), name


@pytest.fixture(scope="module")
def smoke_cli(tmp_path_factory) -> Path:
    return cli_run(SMOKE, tmp_path_factory.mktemp("cli") / "smoke")


# ---- run: the CLI's bits ------------------------------------------------------------


class TestRun:
    def test_equals_cli_results_bit_for_bit(self, smoke_cli):
        cli = pl.read_parquet(smoke_cli / "results.parquet")
        for threads in (1, 2):
            assert_same_bits(qs.run(SMOKE, threads=threads), cli)

    def test_shards_union_to_the_full_run(self, smoke_cli):
        cli = pl.read_parquet(smoke_cli / "results.parquet")
        parts = [qs.run(SMOKE, shard=(k, 3)) for k in (1, 2, 3)]
        assert all(p.height > 0 for p in parts)
        assert_same_bits(pl.concat(parts), cli)

    def test_spec_as_text_and_dict_give_the_same_rows(self, smoke_cli):
        cli = pl.read_parquet(smoke_cli / "results.parquet")
        text = SMOKE.read_text()
        assert_same_bits(qs.run(text), cli)
        spec = {
            "name": "smoke",
            "simulation": {"dt_s": 0.001, "duration_s": 3.0, "warmup_s": 0.5, "control": "per_step", "seed": 1},
            "air_spring": {"p0_pa": [0.6e6, 0.8e6]},
            "skyhook": {"zeta_sky": [0.3, 1.0]},
            "models": ["linear_passive", "linear_skyhook", "air_passive", "air_skyhook"],
            "roads": [
                {"iso8608": {"class": ["C"], "speed_mps": 20, "replicates": 2}},
                {"sine": {"amplitude_m": 0.02, "frequency_hz": 1.5}},
                {"step": {"amplitude_m": 0.05}},
                {"bump": {"height_m": 0.05, "length_m": 1.0, "speed_mps": 10}},
            ],
        }
        assert_same_bits(qs.run(spec), cli)

    def test_arrow_output_carries_the_footer_metadata(self, smoke_cli):
        table = qs.run(SMOKE, output="arrow")
        assert isinstance(table, pa.Table)
        ours = table.schema.metadata
        footer = pq.read_metadata(smoke_cli / "results.parquet").metadata
        for key in (b"quarter_sweep.spec", b"quarter_sweep.version"):
            assert ours[key] == footer[key]
        assert ours[b"quarter_sweep.spec"] == SMOKE.read_bytes()
        assert ours[b"quarter_sweep.version"].decode() == qs.__version__

    def test_timeseries_of_the_record_filters(self, smoke_cli):
        results, series = qs.run(SMOKE, timeseries=True)
        cli = pl.read_parquet(smoke_cli.parent / "smoke.timeseries" / "results.parquet")
        assert_same_bits(series, cli)
        assert results.height == 45


# ---- plan, check ---------------------------------------------------------------------


class TestPlanAndCheck:
    def test_plan_is_the_leading_columns_of_the_results(self, smoke_cli):
        cli = pl.read_parquet(smoke_cli / "results.parquet")
        plan = qs.plan(SMOKE)
        assert plan.columns == cli.columns[: cli.columns.index("status")]
        assert_same_bits(plan, cli.select(plan.columns))

    def test_check_gives_the_cli_figures_as_data(self):
        report = qs.check(SMOKE, threads=2)
        printed = subprocess.run(
            [SWEEP_BIN, "check", str(SMOKE), "--threads", "2"], check=True, capture_output=True, text=True
        ).stdout
        assert report["valid"] is True
        assert report["total_runs"] == 45
        assert report["runs"]["air_skyhook"] == {"step": 4, "bump": 4, "sine": 4, "iso8608": 8, "total": 20}
        assert report["car_steps"] == 45 * 3000
        assert report["swept_columns"] == ["p0_pa", "zeta_sky", "amplitude_m"]
        assert report["recorded_runs"] == 4
        assert report["estimated_s"] > 0
        # The text is what the CLI prints, but for the time estimate (measured anew).
        strip = lambda t: [l for l in t.splitlines() if not l.startswith(("estimated time", "output:", "memory:"))]
        assert strip(report["text"]) == strip(printed)[: len(strip(report["text"]))]
        assert any("c_min_n_s_per_m = 0" in w for w in report["warnings"])


# ---- simulate ------------------------------------------------------------------------


class TestSimulate:
    def test_equals_the_cli_recorded_series(self, tmp_path):
        spec = tmp_path / "one.yaml"
        spec.write_text(
            textwrap.dedent(
                """\
                name: one
                simulation: {dt_s: 0.0005, duration_s: 2.0, warmup_s: 0.5}
                vehicle: {sprung_mass_kg: 600}
                air_spring: {p0_pa: 7.0e5}
                control: {zeta_sky: 0.4}
                models: [air_skyhook]
                roads: [{bump: {height_m: 0.04, length_m: 1.5, speed_mps: 8}}]
                record: [{model: air_skyhook}]
                """
            )
        )
        out = cli_run(spec, tmp_path / "one")
        cli = pl.read_parquet(out.parent / "one.timeseries" / "results.parquet")
        ours = qs.simulate(
            "air_skyhook",
            {"bump": {"height_m": 0.04, "length_m": 1.5, "speed_mps": 8}},
            dt_s=0.0005,
            duration_s=2.0,
            warmup_s=0.5,
            sprung_mass_kg=600,
            p0_pa=7.0e5,
            zeta_sky=0.4,
        )
        assert ours.height == 4001
        assert_same_bits(ours, cli)

    def test_one_car_only(self):
        with pytest.raises(ValueError, match="single values"):
            qs.simulate("linear_passive", "step", sprung_mass_kg=[300, 400])
        with pytest.raises(ValueError, match="one car"):
            qs.simulate("linear_passive", {"iso8608": {"class": ["A", "B"]}}, duration_s=1.0, warmup_s=0.5)

    def test_unknown_parameter_is_a_spec_error(self):
        with pytest.raises(qs.SpecError, match="sprung_mas_kg"):
            qs.simulate("linear_passive", "step", sprung_mas_kg=300)


# ---- evaluate ------------------------------------------------------------------------


class TestEvaluate:
    def test_a_table_equals_the_cli_on_its_csv(self, tmp_path):
        points = pl.DataFrame({"sprung_mass_kg": [350.0, 420.5, 600.0], "zeta_sky": [0.2, 0.5, 0.9]})
        csv = tmp_path / "points.csv"
        points.write_csv(csv)
        base = tmp_path / "base.yaml"
        base.write_text(
            "simulation: {dt_s: 0.001, duration_s: 2.0, warmup_s: 0.5}\n"
            "models: [linear_skyhook]\nroads: [{sine: {amplitude_m: 0.01, frequency_hz: 1.5}}]\n"
        )
        out = tmp_path / "ev"
        subprocess.run([SWEEP_BIN, "evaluate", str(csv), "--base", str(base), "--out", str(out), "--quiet"], check=True)
        cli = pl.read_parquet(out / "results.parquet")
        assert_same_bits(qs.evaluate(csv, base), cli)
        from_table = qs.evaluate(points, base)
        assert from_table.height == 3
        assert_same_bits(from_table, cli)
        assert from_table["sample_id"].to_list() == [0, 1, 2]

    def test_a_bad_point_names_its_row_and_column(self, tmp_path):
        base = "models: [linear_passive]\nroads: [{step: {}}]\n"
        with pytest.raises(ValueError, match=r"row 2.*sprung_mass_kg"):
            qs.evaluate({"sprung_mass_kg": [300.0, -1.0]}, base)


# ---- errors --------------------------------------------------------------------------


class TestErrors:
    def test_spec_errors_carry_line_column_and_key(self, tmp_path):
        cases = [
            # (spec text, line, column, key, message part)
            ("roads: [{step: {amplitude_m: 0.05}}]\nvehicle: {sprung_mass_kg: -5}\n", 2, None, "vehicle.sprung_mass_kg", "not allowed"),
            ("roads: [{step: {}}]\nvehicle:\n  sprung_mas_kg: 300\n", 3, 18, "vehicle.sprung_mas_kg", "unknown key"),
            ("roads: [{step: {}}]\nsimulation: {dt_s: fast}\n", 2, None, "dt_s", "number"),
            ("roads: [{step: {}}]\nmodels: [air_passiv]\n", 2, None, None, "air_passiv"),
        ]
        for text, line, column, key, part in cases:
            with pytest.raises(qs.SpecError) as info:
                qs.run(text)
            e = info.value
            assert isinstance(e, ValueError)
            assert e.line == line, (text, str(e))
            if column is not None:
                assert e.column == column, (text, str(e))
            assert e.key == key or (key is None), (text, str(e), e.key)
            assert part in str(e).lower() or part in str(e), str(e)
            assert e.path == "<spec text>"
            # The CLI's message, word for word.
            f = tmp_path / "bad.yaml"
            f.write_text(text)
            cli = subprocess.run([SWEEP_BIN, "check", str(f)], capture_output=True, text=True)
            assert cli.returncode != 0
            with pytest.raises(qs.SpecError) as from_file:
                qs.check(f)
            assert cli.stderr.strip() == f"Error: {from_file.value}"
            assert from_file.value.path == str(f)

    def test_dict_spec_with_a_wrong_type_names_the_key(self):
        with pytest.raises(qs.SpecError) as info:
            qs.run({"roads": [{"step": {}}], "vehicle": {"sprung_mass_kg": "heavy"}})
        assert "sprung_mass_kg" in str(info.value)
        assert info.value.key == "vehicle.sprung_mass_kg"
        assert info.value.line is not None
        with pytest.raises(qs.SpecError, match="cannot be written as YAML"):
            qs.run({"roads": [{"step": {}}], "vehicle": {"sprung_mass_kg": float("nan")}})

    def test_missing_file_and_bad_arguments(self, tmp_path):
        with pytest.raises(qs.SpecError, match="cannot read"):
            qs.run(tmp_path / "nope.yaml")
        with pytest.raises(ValueError, match="shard"):
            qs.run(SMOKE, shard=(3, 2))
        with pytest.raises(ValueError, match="threads"):
            qs.run(SMOKE, threads=0)
        with pytest.raises(TypeError):
            qs.run(42)  # type: ignore[arg-type]

    def test_a_panic_in_the_engine_is_an_exception(self, monkeypatch):
        # The engine's test hook panics on a worker thread after its first batch.
        monkeypatch.setenv("QUARTER_SWEEP_TEST_PANIC", "1")
        with pytest.raises(qs.InternalError, match="panicked.*QUARTER_SWEEP_TEST_PANIC") as info:
            qs.run(SMOKE)
        assert isinstance(info.value, RuntimeError)
        monkeypatch.delenv("QUARTER_SWEEP_TEST_PANIC")
        assert qs.run(SMOKE).height == 45

    def test_a_back_end_that_cannot_be_had_is_an_engine_error(self, monkeypatch):
        monkeypatch.setenv("QUARTER_SWEEP_BACKEND", "sse9")
        with pytest.raises(qs.EngineError, match="QUARTER_SWEEP_BACKEND=.*sse9.*not a back end"):
            qs.run(SMOKE)
        # A word the CPU runs is accepted (the back end itself is fixed at the first run
        # of the process).
        monkeypatch.setenv("QUARTER_SWEEP_BACKEND", "portable")
        assert qs.run(SMOKE).height == 45

    def test_engine_errors_are_runtime_errors(self):
        with pytest.raises(qs.EngineError, match="oversubscribe") as info:
            qs.run(SMOKE, threads=100_000)
        assert isinstance(info.value, RuntimeError)
        assert issubclass(qs.InternalError, qs.EngineError)


# ---- Ctrl-C, threads, progress ---------------------------------------------------------

LONG = """\
name: long
simulation: {dt_s: 0.001, duration_s: 20.0, warmup_s: 1.0}
air_spring: {p0_pa: {start: 0.5e6, stop: 0.9e6, steps: 400}}
control: {zeta_sky: {start: 0.1, stop: 1.0, steps: 400}}
models: [air_skyhook]
roads: [{iso8608: {class: C, speed_mps: 20}}]
"""


def engine_threads() -> int:
    return len(os.listdir("/proc/self/task"))


class TestInterrupt:
    def test_keyboard_interrupt_within_a_second_and_no_thread_left(self):
        # Python's own Ctrl-C handler, as in a terminal or a notebook: a process started
        # in the background (as CI may start it) inherits SIGINT ignored, and then
        # interrupt_main() does nothing.
        saved = signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            self.interrupt_a_long_run()
        finally:
            signal.signal(signal.SIGINT, saved)

    def interrupt_a_long_run(self):
        before = engine_threads()
        fired = {}

        def interrupt():
            fired["at"] = time.monotonic()
            _thread.interrupt_main()

        timer = threading.Timer(1.0, interrupt)
        timer.start()
        started = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            qs.run(LONG)  # 160,000 cars x 20,000 steps: 10 s or more of work
        latency = time.monotonic() - fired["at"]
        print(f"KeyboardInterrupt {latency * 1000:.0f} ms after the interrupt")
        assert latency < 1.0
        assert time.monotonic() - started < 5.0
        timer.join()
        deadline = time.monotonic() + 2.0
        while engine_threads() > before and time.monotonic() < deadline:
            time.sleep(0.02)
        assert engine_threads() <= before
        # And the engine still works afterwards.
        assert qs.run(SMOKE).height == 45

    def test_gil_is_released_while_the_engine_runs(self):
        ticks = []
        stop = threading.Event()

        def ticker():
            while not stop.is_set():
                ticks.append(time.monotonic())
                time.sleep(0.01)

        t = threading.Thread(target=ticker)
        t.start()
        spec = LONG.replace("steps: 400", "steps: 100")  # 10,000 cars: most of a second
        qs.run(spec)
        stop.set()
        t.join()
        # A Python thread kept running (~100 ticks a second) while the engine ran.
        assert len(ticks) > 20

    def test_progress_bar_only_when_asked(self, capfd):
        qs.run(SMOKE)
        assert capfd.readouterr().err == ""
        qs.run(SMOKE, progress=True)
        err = capfd.readouterr().err
        assert "45" in err


# ---- zero copy ----------------------------------------------------------------------------

MILLION = """\
name: million_rows
simulation: {dt_s: 0.001, duration_s: 0.01, warmup_s: 0.0}
vehicle: {sprung_mass_kg: {start: 300, stop: 1300, steps: 1000}, damping_n_s_per_m: {start: 500, stop: 3000, steps: 1000}}
models: [linear_passive]
roads: [{sine: {amplitude_m: 0.01, frequency_hz: 1.5}}]
"""

RSS_PROBE = """
import resource, sys, quarter_sweep as qs, polars as pl
def rss():
    for line in open('/proc/self/status'):
        if line.startswith('VmRSS'):
            return int(line.split()[1]) * 1024
pl.DataFrame({'a': [1.0]}).sum()  # polars' lazy parts loaded before the baseline
qs.run(sys.argv[1].replace('steps: 1000', 'steps: 10'))
base = rss()
df = qs.run(sys.argv[1])
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(df.height, df.estimated_size(), base, peak)
"""


class TestZeroCopy:
    def test_a_million_rows_reach_polars_without_a_second_copy(self):
        out = subprocess.run(
            [sys.executable, "-c", RSS_PROBE, MILLION], check=True, capture_output=True, text=True
        ).stdout.split()
        rows, table_bytes, base, peak = map(int, out)
        grew = peak - base
        print(
            f"1,000,000 rows: table {table_bytes / 1e6:.0f} MB, process grew {grew / 1e6:.0f} MB "
            f"at the peak ({grew / table_bytes:.2f}x the table)"
        )
        assert rows == 1_000_000
        assert grew <= 1.5 * table_bytes


# ---- the package itself --------------------------------------------------------------------


class TestPackage:
    def test_docstring_examples_run(self):
        import doctest

        failures, tried = doctest.testmod(qs, verbose=False)
        assert tried >= 4 and failures == 0

    def test_stubs_ship_and_cover_the_api(self):
        import ast

        here = Path(qs.__file__).parent
        assert (here / "py.typed").exists()
        stub = ast.parse((here / "__init__.pyi").read_text())
        names = {n.name for n in ast.walk(stub) if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
        names |= {t.id for n in ast.walk(stub) if isinstance(n, ast.AnnAssign) for t in [n.target] if isinstance(t, ast.Name)}
        for public in qs.__all__:
            assert public in names, public
        assert qs.__version__ == subprocess.run([SWEEP_BIN, "--version"], capture_output=True, text=True).stdout.split()[-1]

    def test_help_is_useful(self):
        doc = qs.run.__doc__
        for word in ("spec", "threads", "shard", "progress", "output", "SpecError", "KeyboardInterrupt"):
            assert word in doc, word
