#!/usr/bin/env bash
# Peak memory of a 1,000,000-run sweep (sweeps/bench/million.yaml), measured with
# /usr/bin/time -v. Usage: scripts/measure_memory.sh [path/to/sweep]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/target/release/sweep}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
/usr/bin/time -v "$bin" run "$root/sweeps/bench/million.yaml" --out "$out/million" --quiet 2> "$out/time.txt"
rss_kb=$(awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); print $2}' "$out/time.txt")
wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$out/time.txt")
size=$(stat -c %s "$out/million/results.parquet")
echo "1,000,000 runs: peak RSS $((rss_kb / 1024)) MB, wall $wall, results.parquet $((size / 1024 / 1024)) MB"
