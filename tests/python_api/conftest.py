"""Shared fixtures of the Python API tests: small scenes that step in milliseconds."""

import os
import shutil
from pathlib import Path

import pytest

import meniscus

REPO = Path(__file__).resolve().parents[2]


def small_dam_break(radius=0.02):
    """The built-in dam break at a coarse radius (~300 particles at 0.02 m)."""
    scene = meniscus.Scene.builtin("dam_break")
    scene.particle_radius = radius
    return scene


@pytest.fixture
def scene():
    return small_dam_break()


@pytest.fixture
def world(scene):
    return meniscus.World(scene, threads=2)


@pytest.fixture
def meniscus_bin():
    """The CLI binary (MENISCUS_BIN, target/release/meniscus, or on PATH) for comparing messages."""
    candidates = [os.environ.get("MENISCUS_BIN"), str(REPO / "target" / "release" / "meniscus"), shutil.which("meniscus")]
    for c in candidates:
        if c and Path(c).is_file():
            return c
    pytest.skip("no meniscus binary (set MENISCUS_BIN) to compare error messages with")
