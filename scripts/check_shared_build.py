#!/usr/bin/env python3
"""Checks that the README's two set-up commands share one build of every dependency.

`cargo run --release` resolves the features of the binary's dependencies alone;
`cargo test --release --workspace` adds every member's (the Python package's, the
tests' dev-dependencies). Where a dependency ends up with more features in the second,
cargo builds it, and everything above it (parquet, the engine), a second time: minutes
on 2 cores. The root Cargo.toml pins those features; this script fails, naming each
package, when a change of dependencies makes the two resolutions differ again.

    python3 scripts/check_shared_build.py
"""
import subprocess
import sys


def features(*args):
    out = subprocess.run(
        ["cargo", "tree", "--prefix", "none", "-f", "{p} [{f}]", *args],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    found = {}
    for line in out.splitlines():
        if "[" not in line:
            continue
        name = line.split(" [")[0].replace(" (*)", "").strip()
        found.setdefault(name, set()).add(line[line.index("[") + 1 : line.rindex("]")])
    return found


run = features("-e", "normal,build")
test = features("--workspace", "-e", "normal,build,dev")
differ = [(p, run[p], test[p]) for p in sorted(run) if p in test and run[p] != test[p]]
for package, a, b in differ:
    print(f"{package}: `cargo run --release` features {sorted(a)}, "
          f"`cargo test --release --workspace` {sorted(b)}")
if differ:
    print(f"{len(differ)} dependencies would be built twice: pin their features in the "
          "root Cargo.toml (see its comments)", file=sys.stderr)
    sys.exit(1)
print(f"the two set-up commands share the build of all {len(run)} packages")
