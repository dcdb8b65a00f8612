"""Shared paths and models for the Python package's tests (everything they
read is in the repository: the reference states are those of
`tests/data/reference/`, copied there from the independent tools' runs)."""

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "tests" / "data" / "reference"


def n_link(n: int) -> str:
    """The planar n-link pendulum the reference states were computed for
    (unit masses and rods, g = 9.81, every angle 0.5 at rest), written as
    `../shared/baseline/npendulum.py` writes it."""
    qs = [f"q{i}" for i in range(1, n + 1)]
    lines = ["param g = 9.81", "coord " + ", ".join(f"{q}: angle" for q in qs)]
    previous = None
    for i, q in enumerate(qs, 1):
        link = f"(sin({q}), -cos({q}))"
        lines.append(f"let p{i} = " + (link if previous is None else f"{previous} + {link}"))
        lines.append(f"particle b{i} mass 1 at p{i}")
        previous = f"p{i}"
    lines.append("gravity (0, -g)")
    lines.append("init " + ", ".join(f"{q} = 0.5" for q in qs))
    return "\n".join(lines) + "\n"


@pytest.fixture
def examples() -> pathlib.Path:
    return ROOT / "examples"
