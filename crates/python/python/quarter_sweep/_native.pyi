"""The native module (Rust, PyO3): use the functions of quarter_sweep instead."""

from typing import Any, Callable, Optional, Tuple

__version__: str

class SpecError(ValueError):
    path: Optional[str]
    line: Optional[int]
    column: Optional[int]
    key: Optional[str]

class EngineError(RuntimeError): ...
class InternalError(EngineError): ...

def run(
    source: str,
    label: str,
    is_path: bool,
    threads: int = 0,
    shard: Optional[Tuple[int, int]] = None,
    progress: Optional[Callable[[int, int], None]] = None,
    timeseries: bool = False,
    batch_size: int = 0,
) -> Tuple[Any, Optional[Any]]: ...
def plan(source: str, label: str, is_path: bool, shard: Optional[Tuple[int, int]] = None) -> Any: ...
def check(source: str, label: str, is_path: bool, threads: int = 0) -> dict[str, Any]: ...
def evaluate(
    points: str,
    points_label: str,
    points_is_path: bool,
    source: str,
    label: str,
    is_path: bool,
    threads: int = 0,
    progress: Optional[Callable[[int, int], None]] = None,
    batch_size: int = 0,
) -> Any: ...
def section_of(key: str) -> Optional[str]: ...
def model_names() -> list[str]: ...
