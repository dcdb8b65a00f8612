"""Shared paths and models for the Python package's tests."""

import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared"


def n_link(n: int) -> str:
    """The planar n-link pendulum of `../shared/baseline/npendulum.py` (unit masses and rods, g = 9.81, angles 0.5)."""
    out = subprocess.run([sys.executable, str(SHARED / "baseline" / "npendulum.py"), str(n)], capture_output=True, text=True, check=True)
    return out.stdout


@pytest.fixture
def examples() -> pathlib.Path:
    return ROOT / "examples"
