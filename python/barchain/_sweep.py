"""``barchain.sweep``: run a sweep spec (a file, or a dict shaped like one) into a pandas DataFrame
or a dataset on disk, with a progress bar where one can be shown."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, Optional, Union

import pandas as pd

from . import _barchain


def _progress_bar() -> Optional[Callable[[int, int], None]]:
    """A tqdm bar (the notebook one under Jupyter) fed by ``(done, total)``, or None without tqdm."""
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    bar: Dict[str, Any] = {}

    def update(done: int, total: int) -> None:
        if "bar" not in bar:
            bar["bar"] = tqdm(total=total, unit="design", desc="barchain sweep")
        bar["bar"].n = done
        bar["bar"].refresh()
        if done >= total:
            bar["bar"].close()

    return update


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, str)):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    raise ValueError(f"sweep spec: cannot write {value!r} ({type(value).__name__}) to TOML")


def _spec_text(spec: Dict[str, Any]) -> str:
    """TOML text of a spec dict; the case path is made absolute (the spec file is temporary)."""
    lines = []
    for key, value in spec.items():
        if key in ("axis", "axes"):
            continue
        if key == "case":
            value = os.path.abspath(value)
        lines.append(f"{key} = {_toml_value(value)}")
    for axis in spec.get("axis", spec.get("axes", [])):
        lines.append("\n[[axis]]")
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in axis.items())
    return "\n".join(lines) + "\n"


def sweep(
    spec: Union[str, "os.PathLike[str]", Dict[str, Any]],
    backend: str = "auto",
    out: Union[str, "os.PathLike[str]", None] = None,
    *,
    chunk: int = 256,
    resume: bool = False,
    force: bool = False,
    progress: Union[bool, Callable[[int, int], None]] = True,
    plot: bool = False,
) -> Union[pd.DataFrame, Path]:
    """Runs a sweep as ``barchain sweep`` does.

    spec: a spec file, or a dict with its keys (``case``, ``aero``, ``flow``, ``speeds``,
    ``sampling``, ``samples``, ``seed``, ``axis``: a list of dicts). backend: ``auto`` (a hardware
    GPU when the package is built with the ``gpu`` feature, else the CPU — the default build of
    ``pip install ./python`` screens on the CPU), ``gpu``, ``cpu``. out: without it the dataset is
    returned as a DataFrame (its manifest in ``df.attrs["manifest"]``); with it the dataset, its
    manifest (``OUT.manifest.json``) and sidecars are written there (never over an existing
    dataset unless ``force``; ``resume`` continues an interrupted run) and ``out`` is returned;
    an ``out`` ending in ``.parquet`` is written as Parquet (typed, nullable columns, the manifest
    in the metadata under ``barchain.manifest``; ``pd.read_parquet(out)``), any other as CSV.
    progress: a tqdm bar when tqdm is installed (``True``), none (``False``), or a callable
    ``(done, total)``; an exception it raises stops the run and is raised again, as Ctrl-C's
    KeyboardInterrupt is (the chunk being evaluated is lost, chunks written stay written and
    ``resume=True`` completes them).
    plot: with ``out``, also draw the CLI's summary plot beside the dataset.
    """
    if callable(progress):
        callback: Optional[Callable[[int, int], None]] = progress
    else:
        callback = _progress_bar() if progress else None
    with tempfile.TemporaryDirectory(prefix="barchain-sweep-") as scratch:
        if isinstance(spec, dict):
            spec_path = Path(scratch) / "spec.toml"
            spec_path.write_text(_spec_text(spec))
        else:
            spec_path = Path(spec)
        target = Path(out) if out is not None else Path(scratch) / "dataset.csv"
        manifest = _barchain.sweep(str(spec_path), str(target), backend, chunk, resume, force, callback, plot and out is not None)
        if out is not None:
            return target
        frame = pd.read_csv(target, keep_default_na=True)
        frame.attrs["manifest"] = manifest
        return frame
