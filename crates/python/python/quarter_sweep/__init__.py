"""quarter-sweep from Python: massively parallel quarter-car suspension sweeps.

The same engine as the ``sweep`` command line, in this process: a spec (a YAML file, YAML
text or a dict) goes in, a Polars DataFrame with one row per run comes out, with the
columns and the bits of the CLI's ``results.parquet``. The tables cross from Rust by the
Arrow C data interface, without a copy and without temporary files.

>>> import quarter_sweep as qs
>>> spec = {
...     "simulation": {"dt_s": 0.001, "duration_s": 2.0, "warmup_s": 0.5},
...     "air_spring": {"p0_pa": [6e5, 8e5]},
...     "models": ["linear_passive", "air_passive"],
...     "roads": [{"step": {"amplitude_m": 0.05}}],
... }
>>> df = qs.run(spec)
>>> df.height                      # 1 linear run + 2 air runs (p0_pa multiplies the air spring)
3
>>> ts = qs.simulate("air_passive", {"step": {"amplitude_m": 0.05}}, p0_pa=7e5,
...                  duration_s=2.0, warmup_s=0.5)
>>> ts.columns[:3]
['run_id', 't_s', 'x_s_m']

Functions: :func:`run`, :func:`plan`, :func:`check`, :func:`simulate`, :func:`evaluate`.
Errors: :class:`SpecError` (a ``ValueError``) for a spec that cannot be run, with
``path``, ``line``, ``column`` and ``key``; :class:`EngineError` (a ``RuntimeError``)
when the engine cannot finish; :class:`InternalError` (an ``EngineError``) for a bug in
the engine, never a crash of the interpreter. Ctrl-C raises ``KeyboardInterrupt`` within
a fraction of a second and leaves no engine thread running.
"""

from __future__ import annotations

import json
import os
import sys
import time
from typing import TYPE_CHECKING, Any, Callable, Literal, Mapping, Optional, Tuple, Union

from . import _native
from ._native import EngineError, InternalError, SpecError

if TYPE_CHECKING:  # pragma: no cover
    import polars
    import pyarrow

__version__: str = _native.__version__

__all__ = [
    "run",
    "plan",
    "check",
    "simulate",
    "evaluate",
    "SpecError",
    "EngineError",
    "InternalError",
    "MODELS",
    "__version__",
]

#: Every model name, in the order of ``models: all``.
MODELS: Tuple[str, ...] = tuple(_native.model_names())

SpecLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]

# Keys of the `simulation:` section (the car's parameters have their sections in the
# engine's registry, see `_native.section_of`).
_SIMULATION_KEYS = ("dt_s", "duration_s", "warmup_s", "control", "seed")


def _source(spec: SpecLike) -> Tuple[str, str, bool]:
    """(text or path, label for messages, is_path) of a spec given as a path, YAML text
    or a dict."""
    if isinstance(spec, Mapping):
        # JSON is YAML: the engine parses it as any spec, and its messages point into
        # this text, one key per line.
        try:
            text = json.dumps(spec, indent=1, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise SpecError(f"<dict spec>: it cannot be written as YAML: {e}") from None
        return text, "<dict spec>", False
    if isinstance(spec, os.PathLike):
        return os.fspath(spec), os.fspath(spec), True
    if isinstance(spec, str):
        # YAML text has a line break or a `key:`; a path has neither.
        if "\n" in spec or (":" in spec and not os.path.exists(spec)):
            return spec, "<spec text>", False
        return spec, spec, True
    raise TypeError(
        f"spec must be a path, YAML text or a dict, not {type(spec).__name__}"
    )


def _threads(threads: Optional[int]) -> int:
    if threads is None:
        return 0
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads={threads!r}: expected a whole number >= 1, or None for every core")
    return threads


def _shard(shard: Optional[Tuple[int, int]]) -> Optional[Tuple[int, int]]:
    if shard is None:
        return None
    try:
        k, n = shard
        k, n = int(k), int(n)
    except (TypeError, ValueError):
        raise ValueError(f"shard={shard!r}: expected (k, n) with 1 <= k <= n, e.g. (2, 8)") from None
    return k, n


class _Bar:
    """A small progress bar on stderr (tqdm's when it is installed)."""

    def __init__(self, what: str) -> None:
        self.what = what
        self.tqdm = None
        self.last = 0.0
        try:
            from tqdm.auto import tqdm  # type: ignore[import-not-found]

            self.tqdm = tqdm(unit=" runs", desc=what, file=sys.stderr)
        except ImportError:
            pass
        self.started = time.monotonic()

    def __call__(self, done: int, total: int) -> None:
        if self.tqdm is not None:
            self.tqdm.total = total
            self.tqdm.n = done
            self.tqdm.refresh()
            return
        now = time.monotonic()
        if now - self.last < 0.2 and done < total:
            return
        self.last = now
        width = 30
        filled = width if total == 0 else width * done // total
        rate = done / max(now - self.started, 1e-9)
        sys.stderr.write(
            f"\r{self.what} [{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs ({rate:,.0f}/s)"
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self.tqdm is not None:
            self.tqdm.close()
        else:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _with_progress(progress: bool, what: str, call: Callable[[Optional[Callable[[int, int], None]]], Any]) -> Any:
    if not progress:
        return call(None)
    bar = _Bar(what)
    try:
        return call(bar)
    finally:
        bar.close()


def _frame(table: Any, output: str) -> Any:
    if output == "polars":
        import polars as pl

        return pl.DataFrame(table)
    if output == "arrow":
        import pyarrow as pa

        return pa.table(table)
    raise ValueError(f"output={output!r}: expected 'polars' or 'arrow'")


def run(
    spec: SpecLike,
    *,
    threads: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    progress: bool = False,
    output: Literal["polars", "arrow"] = "polars",
    timeseries: bool = False,
) -> Any:
    """Run a sweep and return its results, one row per run.

    Args:
        spec: the sweep: a path to a YAML spec, YAML text, or a dict of the same keys
            (see the README's spec reference).
        threads: worker threads; None uses every core. The results do not depend on it.
        shard: ``(k, n)`` runs only part k of n (as ``sweep run --shard k/n``); the n
            parts' rows together are the whole sweep.
        progress: draw a progress bar on stderr (tqdm's when installed).
        output: ``"polars"`` (a ``polars.DataFrame``) or ``"arrow"`` (a
            ``pyarrow.Table`` whose schema metadata holds the spec text, its file and
            the tool version, as the Parquet footer does).
        timeseries: also return the time series of the runs the spec's ``record:``
            filters select: the result is then ``(results, timeseries)``.

    Returns:
        The results table: the columns of ``results.parquet`` (run_id, model, ...,
        every swept parameter, status, the metrics), the same values bit for bit.

    Raises:
        SpecError: the spec cannot be run (the message names file, line and key).
        EngineError: the engine could not finish (e.g. too many threads asked for).
        KeyboardInterrupt: Ctrl-C; the engine stops after the batches in flight.
    """
    source, label, is_path = _source(spec)
    results, series = _with_progress(
        progress,
        "sweep",
        lambda cb: _native.run(
            source,
            label,
            is_path,
            threads=_threads(threads),
            shard=_shard(shard),
            progress=cb,
            timeseries=timeseries,
        ),
    )
    if timeseries:
        return _frame(results, output), _frame(series, output)
    return _frame(results, output)


def plan(
    spec: SpecLike,
    *,
    shard: Optional[Tuple[int, int]] = None,
    output: Literal["polars", "arrow"] = "polars",
) -> Any:
    """The runs a spec would simulate, without simulating: the leading columns of the
    results (run_id, model, spring, damper, road, road_class, speed_mps, replicate,
    sample_id for designs, and every swept parameter), one row per run."""
    source, label, is_path = _source(spec)
    return _frame(_native.plan(source, label, is_path, shard=_shard(shard)), output)


def check(spec: SpecLike, *, threads: Optional[int] = None) -> dict:
    """What ``sweep check`` says of a spec, as a dict.

    Keys: ``valid`` (True; an invalid spec raises :class:`SpecError`), ``name``,
    ``file``, ``simulation`` (dt_s, duration_s, warmup_s, n_steps, control, seed),
    ``runs`` (per model: runs per road kind and ``total``), ``total_runs``,
    ``road_realisations``, ``car_steps``, ``swept_columns``, ``recorded_runs``,
    ``results_bytes``, ``timeseries_bytes``, ``peak_disk_bytes``, ``peak_memory_bytes``,
    ``threads``, ``estimated_s`` (wall time on those threads), ``warnings`` (the
    ``warning:`` and ``note:`` lines) and ``text`` (the report the CLI prints).
    """
    source, label, is_path = _source(spec)
    return _native.check(source, label, is_path, threads=_threads(threads))


def simulate(
    model: str,
    road: Union[str, Mapping[str, Any]],
    *,
    output: Literal["polars", "arrow"] = "polars",
    **params: Any,
) -> Any:
    """One car's time series (the columns of the CLI's recorded time series).

    Args:
        model: a model name, e.g. ``"air_skyhook"`` (see :data:`MODELS`).
        road: a road kind (``"step"``, ``"bump"``, ``"sine"``, ``"iso8608"``) for its
            defaults, or one road entry of a spec, e.g. ``{"sine": {"amplitude_m": 0.01,
            "frequency_hz": 1.5}}``.
        **params: single values of spec keys: the car's parameters under their spec key
            (``sprung_mass_kg=800``, ``p0_pa=7e5``, ``zeta_sky=0.4``, ...) and the
            simulation's (``dt_s``, ``duration_s``, ``warmup_s``, ``control``, ``seed``).

    Returns:
        The time series, one row per step: run_id, t_s, x_s_m, x_u_m, v_s_m_s, v_u_m_s,
        a_s_m_s2, z_m, tire_force_n, valve_on (and the other recorded columns).
    """
    if isinstance(road, str):
        road = {road: {}}
    spec: dict = {"name": "simulate", "models": [model], "roads": [dict(road)], "record": [{"model": model}]}
    for key, value in params.items():
        if isinstance(value, (list, tuple, dict)):
            raise ValueError(f"simulate({key}={value!r}): one car takes single values; use run() to sweep")
        if key in _SIMULATION_KEYS:
            section: Optional[str] = "simulation"
        else:
            section = _native.section_of(key)
        if section is None:
            raise SpecError(
                f"simulate(): {key!r} is not a parameter; parameters are the spec keys "
                f"of the README's spec reference (e.g. sprung_mass_kg, p0_pa, zeta_sky) "
                f"and the simulation's {', '.join(_SIMULATION_KEYS)}"
            )
        spec.setdefault(section, {})[key] = value
    source, label, is_path = _source(spec)
    results, series = _native.run(source, "<simulate>", False, timeseries=True)
    if results.num_rows != 1:
        raise ValueError(
            f"simulate() runs one car, but this road gives {results.num_rows} runs "
            "(e.g. iso8608 with several replicates or classes): give single values"
        )
    return _frame(series, output)


def evaluate(
    points: Any,
    base: SpecLike,
    *,
    threads: Optional[int] = None,
    progress: bool = False,
    output: Literal["polars", "arrow"] = "polars",
) -> Any:
    """Run the base spec at given points of its parameters (``sweep evaluate``).

    Args:
        points: a ``.csv`` or ``.parquet`` file (a column per spec key, a row per point),
            or a table: a polars or pandas DataFrame, a pyarrow Table, or a dict of
            equal-length lists, keyed by spec key.
        base: the spec the points are applied to (path, YAML text or dict); its other
            axes multiply every point.

    Returns:
        The results, with a ``sample_id`` column: the row of the point.
    """
    source, label, is_path = _source(base)
    if isinstance(points, (str, os.PathLike)):
        p_text, p_label, p_is_path = os.fspath(points), os.fspath(points), True
    else:
        import polars as pl

        frame = points if isinstance(points, pl.DataFrame) else pl.DataFrame(points)
        p_text, p_label, p_is_path = frame.write_csv(), "<points table>", False
    table = _with_progress(
        progress,
        "evaluate",
        lambda cb: _native.evaluate(
            p_text,
            p_label,
            p_is_path,
            source,
            label,
            is_path,
            threads=_threads(threads),
            progress=cb,
        ),
    )
    return _frame(table, output)


# A SpecError raised without a location (e.g. by simulate()) still has the attributes.
for _name in ("path", "line", "column", "key"):
    if not hasattr(SpecError, _name):
        setattr(SpecError, _name, None)
del _name
