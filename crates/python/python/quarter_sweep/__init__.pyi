"""Type stubs of quarter_sweep (see the module's docstring and each function's)."""

import os
from typing import Any, Literal, Mapping, Optional, Tuple, TypedDict, Union, overload

import polars
import pyarrow

__version__: str
MODELS: Tuple[str, ...]

SpecLike = Union[str, os.PathLike[str], Mapping[str, Any]]
PointsLike = Union[str, os.PathLike[str], polars.DataFrame, pyarrow.Table, Mapping[str, Any], Any]

class SpecError(ValueError):
    """A spec that cannot be run; the message names file, line, column and key."""

    path: Optional[str]
    line: Optional[int]
    column: Optional[int]
    key: Optional[str]

class EngineError(RuntimeError):
    """The engine could not finish a run."""

class InternalError(EngineError):
    """A bug in the engine (a Rust panic), caught at the boundary."""

class Simulation(TypedDict):
    dt_s: float
    duration_s: float
    warmup_s: float
    n_steps: int
    control: str
    seed: int

class CheckResult(TypedDict):
    valid: bool
    name: str
    file: str
    simulation: Simulation
    runs: dict[str, dict[str, int]]
    total_runs: int
    road_realisations: int
    car_steps: int
    swept_columns: list[str]
    recorded_runs: int
    results_bytes: float
    timeseries_bytes: float
    peak_disk_bytes: float
    peak_memory_bytes: float
    threads: int
    estimated_s: float
    warnings: list[str]
    text: str

@overload
def run(
    spec: SpecLike,
    *,
    threads: Optional[int] = ...,
    shard: Optional[Tuple[int, int]] = ...,
    progress: bool = ...,
    output: Literal["polars"] = ...,
    timeseries: Literal[False] = ...,
) -> polars.DataFrame: ...
@overload
def run(
    spec: SpecLike,
    *,
    threads: Optional[int] = ...,
    shard: Optional[Tuple[int, int]] = ...,
    progress: bool = ...,
    output: Literal["arrow"],
    timeseries: Literal[False] = ...,
) -> pyarrow.Table: ...
@overload
def run(
    spec: SpecLike,
    *,
    threads: Optional[int] = ...,
    shard: Optional[Tuple[int, int]] = ...,
    progress: bool = ...,
    output: Literal["polars"] = ...,
    timeseries: Literal[True],
) -> Tuple[polars.DataFrame, polars.DataFrame]: ...
@overload
def run(
    spec: SpecLike,
    *,
    threads: Optional[int] = ...,
    shard: Optional[Tuple[int, int]] = ...,
    progress: bool = ...,
    output: Literal["arrow"],
    timeseries: Literal[True],
) -> Tuple[pyarrow.Table, pyarrow.Table]: ...
@overload
def plan(spec: SpecLike, *, shard: Optional[Tuple[int, int]] = ..., output: Literal["polars"] = ...) -> polars.DataFrame: ...
@overload
def plan(spec: SpecLike, *, shard: Optional[Tuple[int, int]] = ..., output: Literal["arrow"]) -> pyarrow.Table: ...
def check(spec: SpecLike, *, threads: Optional[int] = ...) -> CheckResult: ...
@overload
def simulate(model: str, road: Union[str, Mapping[str, Any]], *, output: Literal["polars"] = ..., **params: Any) -> polars.DataFrame: ...
@overload
def simulate(model: str, road: Union[str, Mapping[str, Any]], *, output: Literal["arrow"], **params: Any) -> pyarrow.Table: ...
@overload
def evaluate(
    points: PointsLike, base: SpecLike, *, threads: Optional[int] = ..., progress: bool = ..., output: Literal["polars"] = ...
) -> polars.DataFrame: ...
@overload
def evaluate(
    points: PointsLike, base: SpecLike, *, threads: Optional[int] = ..., progress: bool = ..., output: Literal["arrow"]
) -> pyarrow.Table: ...
