"""Check that the shards of a Slurm array equal a local full run.

    python scripts/slurm/compare_union.py LOCAL_DIR ARRAY_DIR N

LOCAL_DIR holds results.parquet of `sweep run` (and LOCAL_DIR.timeseries/ its time
series); ARRAY_DIR holds results-shard-K-of-N.parquet (and ARRAY_DIR.timeseries/
shard-K-of-N.parquet) for K = 1..N. The shards, in K order, must equal the
local table exactly (every column, every bit), and the directory must read in Polars as
one table with the same rows. Exits 1 with the first difference otherwise.
"""
from __future__ import annotations

import os
import sys

import polars as pl


def main(local_dir: str, array_dir: str, n: int) -> int:
    local_dir, array_dir = local_dir.rstrip("/"), array_dir.rstrip("/")
    layouts = {
        # kind: (suffix of the dataset directory, local file, shard file pattern)
        "results": ("", "results.parquet", "results-shard-{k}-of-{n}.parquet"),
        "timeseries": (".timeseries", "results.parquet", "shard-{k}-of-{n}.parquet"),
    }
    for kind, (suffix, local_name, shard_name) in layouts.items():
        local_path = os.path.join(local_dir + suffix, local_name)
        shard_paths = [
            os.path.join(array_dir + suffix, shard_name.format(k=k, n=n)) for k in range(1, n + 1)
        ]
        glob = os.path.join(array_dir + suffix, "*.parquet")
        if not os.path.exists(local_path):
            continue
        present = [p for p in shard_paths if os.path.exists(p)]
        if kind == "results" and len(present) != n:
            print(f"missing shard files: {sorted(set(shard_paths) - set(present))}")
            return 1
        local = pl.read_parquet(local_path)
        union = pl.concat([pl.read_parquet(p) for p in present])
        if not union.equals(local):
            print(f"{kind}: the union of {len(present)} shards differs from the local run")
            print(f"local {local.shape}, union {union.shape}")
            return 1
        # What users do: the whole directory as one table.
        directory = pl.read_parquet(glob)
        if not directory.sort("run_id", maintain_order=True).equals(local):
            print(f"{kind}: {glob} read as one table differs")
            return 1
        print(f"{kind}: {len(present)} shards, {union.height} rows, equal to the local run")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2], int(sys.argv[3])))
