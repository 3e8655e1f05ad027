"""DIR is a dataset of results: after run + record + report + plot, pandas, Polars and
DuckDB read the directory as the results table (time series and report live beside it,
in DIR.timeseries/ and DIR.report/)."""
from __future__ import annotations

import subprocess
from pathlib import Path

import duckdb
import pandas as pd
import polars as pl

from test_load_results import ROOT, sweep_binary


def test_dir_reads_as_the_results_table_in_pandas_polars_and_duckdb(tmp_path: Path) -> None:
    out = tmp_path / "smoke"
    sweep = sweep_binary()
    spec = ROOT / "sweeps" / "smoke.yaml"
    subprocess.run([sweep, "run", str(spec), "--out", str(out), "--quiet"], check=True)
    subprocess.run([sweep, "report", str(out)], check=True, capture_output=True)
    subprocess.run([sweep, "plot", str(out), "pareto"], check=True, capture_output=True)
    subprocess.run([sweep, "plot", str(out), "heatmap", "--metric", "rms_acc_m_s2",
                    "--x", "p0_pa", "--y", "zeta_sky", "--filter", "model=air_skyhook"],
                   check=True, capture_output=True)
    assert (tmp_path / "smoke.timeseries" / "results.parquet").exists()
    assert (tmp_path / "smoke.report" / "report.md").exists()
    assert (tmp_path / "smoke.report" / "figures" / "pareto.png").exists()
    assert sorted(p.name for p in out.iterdir()) == ["results.parquet"]

    want = pl.read_parquet(out / "results.parquet")
    assert want.height == 45

    by_pandas = pd.read_parquet(out)
    assert len(by_pandas) == want.height
    assert list(by_pandas.columns) == want.columns

    by_polars_glob = pl.read_parquet(str(out / "*.parquet"))
    assert by_polars_glob.equals(want)
    by_polars_scan = pl.scan_parquet(str(out)).collect()
    assert by_polars_scan.equals(want)

    n = duckdb.sql(f"select count(*) from read_parquet('{out}/*.parquet')").fetchall()[0][0]
    assert n == want.height
    ok = duckdb.sql(
        f"select count(*) from read_parquet('{out}/*.parquet') where status = 'ok'"
    ).fetchall()[0][0]
    assert ok == want.filter(pl.col("status") == "ok").height
