import os
import pathlib
import sys

# OpenMDAO writes HTML reports into the working directory unless told not to.
os.environ.setdefault("OPENMDAO_REPORTS", "0")

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python" / "examples"))


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def goland(root):
    import barchain

    return barchain.Case.load(root / "cases" / "goland.toml")
