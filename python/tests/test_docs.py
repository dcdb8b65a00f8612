"""Every ```python block of docs/python.md runs as written (from the project's root)."""

import os
import re

import pytest

from conftest import ROOT

BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "python.md").read_text(), re.S)


@pytest.mark.parametrize("block", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_the_docs_python_blocks_run(block, monkeypatch):
    if "dask" in block:
        pytest.importorskip("distributed")
    monkeypatch.chdir(ROOT)
    exec(compile(block, "docs/python.md", "exec"), {})
