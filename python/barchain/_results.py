"""The result objects of :func:`barchain.modes` and :func:`barchain.flutter`: the fields of the
CLI's ``barchain modes --json`` / ``barchain flutter --json`` objects, as attributes."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np


@dataclass(frozen=True)
class Mode:
    """A natural mode: index, label (``1B``, ``1T`` …), frequency [Hz], bending-energy fraction."""

    index: int
    label: str
    frequency_hz: float
    bending_fraction: float


@dataclass(frozen=True)
class Crossing:
    """A damping zero crossing: speed [m/s], frequency [Hz], reduced frequency k, mode, kind
    (``onset``/``offset``), and whether the branch is unstable from the first speed."""

    speed_m_s: float
    frequency_hz: float
    reduced_frequency: float
    mode: str
    kind: str
    unstable_at_start: bool


@dataclass(frozen=True)
class Divergence:
    """The divergence speed [m/s]."""

    speed_m_s: float


@dataclass(frozen=True)
class Sensitivity:
    """Derivatives per unit of one parameter (per unit relative change for a group ``a+b``),
    ``None`` where undefined (theory.md §G)."""

    flutter_speed_m_s: Optional[float]
    flutter_frequency_hz: Optional[float]
    divergence_speed_m_s: Optional[float]


@dataclass(frozen=True)
class Locus:
    """The tracked roots, one entry per (speed, mode): speed [m/s], mode label, Re s [1/s],
    Im s [rad/s], damping ratio, frequency [Hz] — the columns of ``flutter --locus``."""

    speed_m_s: np.ndarray
    mode: np.ndarray
    real: np.ndarray
    imag: np.ndarray
    damping_ratio: np.ndarray
    frequency_hz: np.ndarray

    def of_mode(self, label: str) -> "Locus":
        """The points of one mode, in speed order."""
        keep = self.mode == label
        return Locus(**{k: getattr(self, k)[keep] for k in self.__dataclass_fields__})


@dataclass(frozen=True)
class ModesResult:
    """``barchain modes --json``."""

    case: str
    segments: int
    modes: List[Mode]
    version: str

    @staticmethod
    def _of(raw: Dict[str, Any]) -> "ModesResult":
        return ModesResult(raw["case"], raw["segments"], [Mode(**m) for m in raw["modes"]], raw["version"])


@dataclass(frozen=True)
class FlutterResult:
    """``barchain flutter --json`` (same field names), plus the root locus as numpy arrays."""

    case: str
    aero: str
    flow: str
    method: str
    modes: List[Mode]
    flutter: Optional[Crossing]
    crossings: List[Crossing]
    divergence: Optional[Divergence]
    subcritical_damping_ratio: Optional[float]
    warnings: List[str]
    kappa_source: str
    gradient: Optional[Dict[str, Sensitivity]]
    gradient_nonsmooth: Optional[List[str]]
    version: str
    locus: Locus = field(repr=False)
    raw: Dict[str, Any] = field(repr=False, compare=False)

    def to_dict(self) -> Dict[str, Any]:
        """The CLI's JSON object, as a dict."""
        return dict(self.raw)

    @staticmethod
    def _of(raw: Dict[str, Any], arrays: Dict[str, Any]) -> "FlutterResult":
        gradient = raw.get("gradient")
        return FlutterResult(
            case=raw["case"],
            aero=raw["aero"],
            flow=raw["flow"],
            method=raw["method"],
            modes=[Mode(**m) for m in raw["modes"]],
            flutter=Crossing(**raw["flutter"]) if raw["flutter"] else None,
            crossings=[Crossing(**c) for c in raw["crossings"]],
            divergence=Divergence(**raw["divergence"]) if raw["divergence"] else None,
            subcritical_damping_ratio=raw["subcritical_damping_ratio"],
            warnings=list(raw["warnings"]),
            kappa_source=raw["kappa_source"],
            gradient=None if gradient is None else {k: Sensitivity(**v) for k, v in gradient.items()},
            gradient_nonsmooth=raw.get("gradient_nonsmooth"),
            version=raw["version"],
            locus=Locus(**{k: np.asarray(v) for k, v in arrays.items()}),
            raw=raw,
        )
