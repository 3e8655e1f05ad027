"""The Python helper against real output of the sweep binary."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import polars as pl
import pyarrow.parquet as pq
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import load_results  # noqa: E402

SPEC = """
name: py
simulation: {dt_s: 0.001, duration_s: 3.0, warmup_s: 0.5, seed: 3}
air_spring: {p0_pa: [0.6e6, 0.7e6, 0.8e6]}
skyhook: {zeta_sky: [0.3, 0.6]}
models: [linear_passive, air_passive, air_skyhook]
roads:
  - iso8608: {class: C, speed_mps: 20, replicates: 2}
  - step: {amplitude_m: 0.05}
"""


def sweep_binary() -> str:
    env = os.environ.get("SWEEP_BIN")
    if env:
        return env
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "sweep"
        if p.exists():
            return str(p)
    pytest.skip("no sweep binary: build it first (cargo build --release)")


@pytest.fixture(scope="module")
def result_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("py")
    spec = d / "py.yaml"
    spec.write_text(SPEC)
    out = d / "out"
    subprocess.run([sweep_binary(), "run", str(spec), "--out", str(out), "--quiet"], check=True)
    return out


def test_polars_reads_the_table_with_categoricals(result_dir):
    df = load_results.load(str(result_dir))
    # (1 + 3 + 6) runs per road realisation x 3 realisations.
    assert df.height == 30
    for col in ("model", "spring", "damper", "road", "status"):
        assert df.schema[col] == pl.Categorical, col
    assert df["run_id"].to_list() == list(range(30))
    assert df["rms_acc_m_s2"].is_not_null().all()


def test_pandas_reads_the_table_with_categories(result_dir):
    pdf = load_results.load_pandas(str(result_dir))
    assert len(pdf) == 30
    for col in ("model", "road", "status"):
        assert str(pdf[col].dtype) == "category", col
    assert pdf["run_id"].is_unique


def test_spec_is_in_the_footer(result_dir):
    assert load_results.spec_text(str(result_dir)) == SPEC
    meta = pq.read_metadata(result_dir / "results.parquet").metadata
    assert b"quarter_sweep.version" in meta and b"quarter_sweep.summary" in meta


def test_pivot_over_p0_and_zeta(result_dir):
    pv = load_results.pivot_rms_acc(load_results.load(str(result_dir)))
    assert pv["p0_pa"].to_list() == [0.6e6, 0.7e6, 0.8e6]
    assert pv.columns == ["p0_pa", "0.3", "0.6"]
    assert all(v > 0 for v in pv["0.3"].to_list())


def test_improvement_of_baseline_is_zero_and_others_are_finite(result_dir):
    imp = load_results.improvement(load_results.load(str(result_dir)))
    base = imp.filter(pl.col("model") == "linear_passive")
    assert base.height == 2  # iso8608 and step
    assert all(abs(v) < 1e-9 for v in base["rms_acc_m_s2_improvement_pct"].to_list())
    sky = imp.filter((pl.col("model") == "air_skyhook") & (pl.col("road") == "iso8608"))
    # One row per configuration (3 pressures x 2 skyhook ratios), none pooled.
    assert sky.height == 6
    # The seed's central claim, on real output: skyhook lowers RMS body acceleration.
    assert (sky["rms_acc_m_s2_improvement_pct"] > 0).all()


def report_table(md: str, heading: str) -> list[list[str]]:
    lines = md[md.index(f"## {heading}"):].splitlines()
    end = next((i for i, l in enumerate(lines) if i > 0 and l.startswith("## ")), len(lines))
    rows = [l for l in lines[:end] if l.startswith("|")][2:]
    return [[c.strip() for c in r.strip("|").split("|")] for r in rows]


def test_improvement_equals_the_reports(result_dir):
    """One definition: the script's improvement is the report's, configuration by
    configuration (paired per road realisation, then the mean)."""
    subprocess.run([sweep_binary(), "report", str(result_dir)], check=True, capture_output=True)
    md = (result_dir.parent / f"{result_dir.name}.report" / "report.md").read_text()
    rows = report_table(md, "Improvement relative to linear_passive")
    imp = load_results.improvement(load_results.load(str(result_dir)))
    assert len(rows) == imp.filter(pl.col("model") != "linear_passive").height
    checked = 0
    for road_label, model, config, _runs, acc, *_ in rows:
        road, _, cls = road_label.partition(" ")
        sel = imp.filter((pl.col("model") == model) & (pl.col("road") == road))
        sel = sel.filter(pl.col("road_class") == cls) if cls else sel.filter(pl.col("road_class").is_null())
        if config != "-":
            for pair in config.split(", "):
                k, v = pair.split("=")
                sel = sel.filter(pl.col(k) == float(v))
        for col in ("p0_pa", "zeta_sky"):
            if col not in config:
                sel = sel.filter(pl.col(col).is_null())
        assert sel.height == 1, (road_label, model, config, sel)
        want = sel["rms_acc_m_s2_improvement_pct"][0]
        # "+12.3 ± 1.4 %": the mean, then the spread across replicates.
        mean_pct = float(acc.split(" ± ")[0].rstrip(" %"))
        assert abs(mean_pct - want) <= 0.051, (road_label, model, config, acc, want)
        checked += 1
    assert checked >= 10


def test_missing_column_error_lists_available(result_dir):
    df = load_results.load(str(result_dir)).drop("zeta_sky")
    with pytest.raises(KeyError, match="available: run_id"):
        load_results.pivot_rms_acc(df)


def test_command_line_runs(result_dir):
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "load_results.py"), str(result_dir)], check=True, capture_output=True, text=True).stdout
    assert "30 runs" in out and "improvement relative to linear_passive" in out


def test_shards_read_as_one_table_from_the_directory(result_dir, tmp_path):
    """`--shard K/N` into one directory: Polars reads results*.parquet as the whole sweep."""
    spec = tmp_path / "py.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "sharded"
    for k in (1, 2, 3):
        subprocess.run(
            [sweep_binary(), "run", str(spec), "--out", str(out), "--quiet", "--shard", f"{k}/3"],
            check=True,
        )
    sharded = pl.read_parquet(str(out / "results*.parquet")).sort("run_id")
    full = pl.read_parquet(str(result_dir / "results.parquet"))
    assert sharded.height == full.height == 30
    assert sharded.equals(full)
    assert load_results.load(str(out)).sort("run_id").equals(load_results.load(str(result_dir)))
