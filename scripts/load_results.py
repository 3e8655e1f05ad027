# /// script
# requires-python = ">=3.10"
# dependencies = ["polars>=1.0", "pandas>=2.0", "pyarrow>=14"]
# ///
"""Load a quarter-sweep results directory in Polars or pandas, the way users will.

    python scripts/load_results.py out/pressure_vs_zeta

prints the runs per status, a pivot of mean rms_acc_m_s2 over p0_pa x zeta_sky (when both
were swept), and the improvement of every configuration relative to linear_passive:
100 * (baseline - model) / baseline run by run on the same road realisation, then the
mean, positive = better (lower), the numbers `sweep report` prints.

As a library:

    from load_results import load, load_pandas, spec_text, pivot_rms_acc, improvement
    df = load("out/pressure_vs_zeta")          # polars.DataFrame, DIR/*.parquet as one table
"""
from __future__ import annotations

import glob
import os
import sys

import polars as pl
import pyarrow.parquet as pq

METRICS = ["rms_acc_m_s2", "rms_disp_m", "rms_tire_force_n", "peak_acc_m_s2"]
# Columns that identify one road realisation: runs that share them saw the same road.
ROAD_KEYS = ["road", "road_class", "speed_mps", "replicate"]


def parquet_files(result_dir: str) -> list[str]:
    files = sorted(glob.glob(os.path.join(result_dir, "results*.parquet")))
    if not files:
        raise FileNotFoundError(f"no results*.parquet in {result_dir}")
    return files


def load(result_dir: str) -> pl.DataFrame:
    """All result files of a directory (shards included) as one Polars table."""
    return pl.concat([pl.read_parquet(f) for f in parquet_files(result_dir)], how="diagonal_relaxed")


def load_pandas(result_dir: str):
    """The same table in pandas; string columns come back as `category`."""
    import pandas as pd

    return pd.concat([pd.read_parquet(f) for f in parquet_files(result_dir)], ignore_index=True)


def spec_text(result_dir: str) -> str:
    """The spec the results came from, read from the Parquet footer."""
    meta = pq.read_metadata(parquet_files(result_dir)[0]).metadata
    return meta[b"quarter_sweep.spec"].decode()


def ok_runs(df: pl.DataFrame) -> pl.DataFrame:
    """Only runs whose metrics are valid (status ok)."""
    return df.filter(pl.col("status") == "ok")


def pivot_rms_acc(df: pl.DataFrame, model: str = "air_skyhook") -> pl.DataFrame:
    """Mean rms_acc_m_s2 of `model` over p0_pa (rows) x zeta_sky (columns), ok runs only."""
    for col in ("p0_pa", "zeta_sky"):
        if col not in df.columns:
            raise KeyError(f"column {col} was not swept; available: {', '.join(df.columns)}")
    # Grid values such as 0.1 + 2 * 0.9 / 9 = 0.30000000000000004 label columns rounded.
    sub = ok_runs(df).filter(pl.col("model") == model).with_columns(pl.col("zeta_sky").round(9))
    mean = sub.group_by(["p0_pa", "zeta_sky"]).agg(pl.col("rms_acc_m_s2").mean())
    return mean.sort("zeta_sky").pivot(on="zeta_sky", index="p0_pa", values="rms_acc_m_s2").sort("p0_pa")


def swept_columns(df: pl.DataFrame) -> list[str]:
    """The swept parameters' columns: those between `replicate` (or `sample_id`) and
    `status` in the results schema."""
    cols = df.columns
    start = cols.index("sample_id") + 1 if "sample_id" in cols else cols.index("replicate") + 1
    return cols[start:cols.index("status")]


def improvement(df: pl.DataFrame, baseline: str = "linear_passive") -> pl.DataFrame:
    """Percent improvement of each configuration over `baseline`, as `sweep report`
    defines it: 100 * (baseline - model) / baseline for each run against the baseline's
    run on the same road realisation, then the mean per model, road and configuration
    (every combination of the swept columns' values)."""
    ok = ok_runs(df).with_columns(pl.col(c).cast(pl.String) for c in ("model", "road", "road_class"))
    keys = [k for k in ROAD_KEYS if k in ok.columns]
    swept = [c for c in swept_columns(ok) if c not in keys]
    road_params = [c for c in ("amplitude_m", "frequency_hz", "height_m", "length_m", "t0_s") if c in ok.columns]
    join_keys = keys + road_params
    base = ok.filter(pl.col("model") == baseline).select(join_keys + METRICS)
    if base.height == 0:
        raise ValueError(f"no ok runs of the baseline {baseline}")
    joined = ok.join(base, on=join_keys, how="inner", suffix="_base", nulls_equal=True)
    exprs = [(100.0 * (pl.col(f"{m}_base") - pl.col(m)) / pl.col(f"{m}_base")).mean().alias(f"{m}_improvement_pct") for m in METRICS]
    group = ["model", "road", "road_class"] + [c for c in swept if c not in road_params]
    return joined.group_by(group).agg(exprs).sort(group, nulls_last=True)


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__)
        return 2
    result_dir = argv[1]
    df = load(result_dir)
    print(f"{df.height} runs from {', '.join(parquet_files(result_dir))}")
    print(df.group_by(["model", "status"]).len().sort(["model", "status"]))
    if {"p0_pa", "zeta_sky"} <= set(df.columns):
        print("mean rms_acc_m_s2 of air_skyhook, p0_pa (rows) x zeta_sky (columns):")
        print(pivot_rms_acc(df))
    if (df["model"] == "linear_passive").any():
        print("improvement relative to linear_passive, % (positive = lower = better):")
        with pl.Config(tbl_cols=-1, tbl_width_chars=200):
            print(improvement(df))
    pdf = load_pandas(result_dir)
    print(f"pandas: {len(pdf)} rows; model dtype {pdf['model'].dtype}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
