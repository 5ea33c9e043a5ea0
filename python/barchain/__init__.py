"""barchain: flutter and divergence of slender wings with Hencky's bar-chain model.

The Python face of the ``barchain`` Rust library and CLI::

    import barchain
    case = barchain.Case.load("cases/goland.toml").with_values({"structure.GJ": 9e5})
    result = barchain.flutter(case, speeds="100:200:1", gradient=["structure.GJ"])
    result.flutter.speed_m_s, result.gradient["structure.GJ"].flutter_speed_m_s
    df = barchain.sweep("cases/sweeps/goland_doe.toml")   # a pandas DataFrame

Bad input raises ``ValueError`` with the CLI's message; a failed analysis raises
:class:`AnalysisError`. The computation runs with the GIL released.
"""

from __future__ import annotations

from typing import List, Optional, Sequence, Union

from . import _barchain
from ._barchain import VERSION, AnalysisError, Case
from ._results import Crossing, Divergence, FlutterResult, Locus, Mode, ModesResult, Sensitivity
from ._sweep import sweep

__version__ = VERSION
__all__ = [
    "AnalysisError", "Case", "Crossing", "Divergence", "FlutterResult", "Locus", "Mode", "ModesResult",
    "Sensitivity", "VERSION", "flutter", "modes", "sweep",
]


def modes(case: Case, dense: bool = False) -> ModesResult:
    """The natural modes (``barchain modes --json``); ``dense`` uses the O(n³) reference solver."""
    return ModesResult._of(_barchain.modes(case, dense))


def flutter(
    case: Case,
    aero: str = "sst",
    flow: str = "unsteady",
    method: Optional[str] = None,
    speeds: Union[str, Sequence[float], None] = None,
    gradient: Optional[List[str]] = None,
) -> FlutterResult:
    """Flutter and divergence (``barchain flutter --json``).

    aero: ``sst``, ``tst`` or ``mst``; flow: ``unsteady`` or ``squ``; method: ``pk``, ``p``,
    ``ss`` (default ``pk`` for unsteady, ``p`` for squ); speeds: ``"FROM:TO:STEP"`` in m/s or an
    increasing sequence of speeds (default: the case's ``analysis.speeds``, else 1 : 2 × divergence
    : 1); gradient: case fields (``structure.GJ``, ``structure.mass+structure.inertia``) whose
    derivatives of the flutter speed, frequency and divergence speed are returned (theory.md §G).
    """
    if isinstance(speeds, str) or speeds is None:
        given = speeds
    else:
        given = [float(u) for u in speeds]
    raw, arrays = _barchain.flutter(case, aero, flow, method, given, None if gradient is None else list(gradient))
    return FlutterResult._of(raw, arrays)
