"""Type stubs of the native module barchain._barchain (PyO3)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

VERSION: str

class AnalysisError(RuntimeError):
    """An analysis that failed (the CLI's exit code 1)."""

class Case:
    """A validated wing case (the TOML case file of the CLI)."""

    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> Case: ...
    @staticmethod
    def from_dict(data: Mapping[str, Any]) -> Case: ...
    def with_values(self, values: Mapping[str, float]) -> Case: ...
    def get(self, field: str) -> float: ...
    def fields(self) -> List[str]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @property
    def name(self) -> str: ...

def modes(case: Case, dense: bool = False) -> Dict[str, Any]: ...
def flutter(
    case: Case,
    aero: str = "sst",
    flow: str = "unsteady",
    method: Optional[str] = None,
    speeds: Union[str, Sequence[float], None] = None,
    gradient: Optional[List[str]] = None,
) -> Tuple[Dict[str, Any], Dict[str, Any]]: ...
def sweep(
    spec: Union[str, PathLike[str]],
    out: Union[str, PathLike[str]],
    backend: str = "auto",
    chunk: int = 256,
    resume: bool = False,
    force: bool = False,
    progress: Optional[Callable[[int, int], None]] = None,
    plot: bool = False,
) -> Optional[Dict[str, Any]]: ...
