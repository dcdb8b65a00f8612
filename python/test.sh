#!/usr/bin/env bash
# Builds the Python package's wheel (maturin, release, abi3) into a venv of
# its own and runs its tests with pytest. The README's test command runs
# it after `cargo test --release`; needs
# python3 with venv and the package registry (maturin, numpy, pytest, pandas).
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/python-venv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    "maturin==1.16.0" "pytest>=8" "numpy>=1.21" "pandas>=2" \
    "ipykernel>=6" "nbclient>=0.10" "nbformat>=5" "dask[distributed]>=2024" "sympy>=1.12"
rm -rf target/wheels
"$venv/bin/maturin" build --release --quiet -m python/Cargo.toml -o target/wheels
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps target/wheels/mech-*.whl
# From the tests' folder, so that `import mech` is the installed wheel.
cd python/tests
"../../$venv/bin/python" -m pytest -q --doctest-modules --pyargs mech .
