"""docs/python.md's notebook-style example runs as written, and produces what it says."""

import os
import re

import numpy as np
import pytest

from conftest import REPO


def test_the_dam_break_example_runs(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    text = (REPO / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 5
    monkeypatch.chdir(tmp_path)
    namespace = {}
    for block in blocks:
        exec(compile(block, "docs/python.md", "exec"), namespace)
    for name in ("surge_front.png", "dam_break_1s.png", "dam_break_1s.vtu"):
        assert (tmp_path / name).stat().st_size > 1000, name
    T, Z = namespace["T"], namespace["Z"]
    assert Z[0] == pytest.approx(1.0, abs=0.1) and np.all(np.diff(Z) > -0.05)  # starts at the column, advances
    # By T = 2 the front has surged forward (Martin & Moyce 1952 measure Z ≈ 2.2 there; Meniscus leads them).
    assert 2.0 < np.interp(2.0, T, Z) < 3.5
    image = namespace["image"]
    assert image.shape == (360, 640, 4) and image.dtype == np.uint8
