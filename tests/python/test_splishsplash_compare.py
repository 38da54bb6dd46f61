"""SPlisHSPlasH's example scenes run in SPlisHSPlasH itself and in Meniscus: the same particles, similar flow.

SPlisHSPlasH comes from its PyPI wheel (`pysplishsplash`), installed by bench/splishsplash_venv.sh into
bench/.work/venv; the test skips, saying so, only when that install fails. Each scene is copied with a short
`stopAt`, partio export on and its model paths made absolute, run headless by SPlisHSPlasH's `splash` and by
`meniscus run` (both writing classic .bgeo frames), and compared frame by frame:

- the particle count, exactly, in every frame;
- the initial positions (in lattice order), to within r / 10 (both sample the same lattice);
- the fluid's centre of mass and its 99.9th-percentile height, within the bounds in SCENES.

The bounds come from measured gaps (printed with `-s`; docs/scene-format.md lists them): they are about 1.5 times
the largest gap measured on the merged code, so that they catch a changed import (a block off by one particle
spacing moves the initial centre of mass by r, and the initial count check fails) or a solver regression without
failing on the known differences between the codes (SPlisHSPlasH: volume-map walls, double precision; Meniscus:
Akinci boundary particles, single precision). SPlisHSPlasH exports frame k at the first step reaching
(k - 1) / fps, Meniscus frame k at the first step reaching k / fps; both are up to one step (<= 5 ms) late.
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from test_bgeo_readback import read_classic_bgeo

ROOT = Path(__file__).resolve().parents[2]
MENISCUS = Path(os.environ.get("MENISCUS_BIN", ROOT / "target" / "release" / "meniscus"))
FPS = 20
THREADS = "2"
GLDISPATCH = Path("/lib/x86_64-linux-gnu/libGLdispatch.so.0")

# Until EARLY (s) the columns have not reached a wall or each other: both codes solve the same collapse from the
# same particles, and the centre of mass and 99.9th-percentile height must agree to EARLY_BOUND (m, a fifth of
# the particle radius r = 0.025 m; measured: at most 2.7 mm, DamBreakModel at 0.05 s, which one step of frame
# timing (5 ms at 0.5 m/s) explains).
EARLY = 0.1
EARLY_BOUND = 0.005
# scene: (simulated time s, centre-of-mass bound m (per axis), 99.9th-percentile height bound m) over the whole
# run: 1.5 times the largest gap measured in two runs (DamBreakModel: centre of mass x 0.054 m, height 0.213 m;
# DoubleDamBreak: y 0.054 m, 0.767 m; Obstacle: y 0.120 m, 1.002 m; SPlisHSPlasH's OpenMP runs vary by a few
# cm in height). The late height gaps come from a few Meniscus particles thrown up to 2-3 m at the walls and at
# the obstacle where SPlisHSPlasH's stay below 1.9 m, and Obstacle's centre of mass drops 12 cm lower in
# Meniscus (docs/scene-format.md): known differences that these bounds only keep from growing.
SCENES = {
    "DamBreakModel": (0.5, 0.08, 0.32),
    "DoubleDamBreak": (1.0, 0.08, 1.15),
    "Obstacle": (0.5, 0.18, 1.5),
}
# The scene copies live here so that SPlisHSPlasH's volume-map cache (Cache/ beside them) outlives a run.
WORK = ROOT / "bench" / ".work" / "compare"


@pytest.fixture(scope="module")
def splash():
    """The venv holding SPlisHSPlasH's wheel (installed on first use)."""
    result = subprocess.run(["bash", "-c", f"source '{ROOT}/bench/splishsplash_venv.sh' && echo \"$VENV\""],
                            capture_output=True, text=True)
    venv = Path(result.stdout.strip().splitlines()[-1]) if result.stdout.strip() else None
    if result.returncode != 0 or venv is None or not (venv / "bin" / "splash").exists():
        pytest.skip(f"SPlisHSPlasH's pip package (pysplishsplash) cannot be installed: {result.stderr[-500:]}")
    return venv


def short_copy(venv, name, stop_at, folder):
    """The scene with `stopAt`, partio export at FPS and absolute model paths, written into `folder`."""
    scenes = venv / "bin" / "data" / "Scenes"
    scene = json.loads((scenes / f"{name}.json").read_text())
    config = scene["Configuration"]
    config.update({"stopAt": stop_at, "enablePartioExport": True, "dataExportFPS": FPS})
    for section in ("RigidBodies", "FluidModels"):
        for entry in scene.get(section, []):
            for key in ("geometryFile", "particleFile"):
                if key in entry:
                    entry[key] = str((scenes / entry[key]).resolve())
    path = folder / f"{name}.json"
    path.write_text(json.dumps(scene, indent=1))
    return path


def positions(path):
    return np.asarray(read_classic_bgeo(path)[2][:, :3], dtype=np.float64)


def run_splishsplash(venv, scene, out):
    env = dict(os.environ, OMP_NUM_THREADS=THREADS)
    if GLDISPATCH.exists():
        # The wheel bundles a libGLdispatch that clashes with the system libGLX (see bench/splishsplash.sh).
        env["LD_PRELOAD"] = str(GLDISPATCH)
    run = subprocess.run([str(venv / "bin" / "splash"), "--no-gui", "--no-initial-pause", "--output-dir", str(out),
                          str(scene)], capture_output=True, text=True, env=env, timeout=600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    frames = sorted((out / "partio").glob("ParticleData_*.bgeo"), key=lambda p: int(p.stem.rsplit("_", 1)[1]))
    # Frame 1 is written after the first step (t = dt), frame k at the first step reaching (k - 1) / FPS.
    return [positions(f) for f in frames]


def run_meniscus(scene, out, stop_at):
    run = subprocess.run([str(MENISCUS), "run", str(scene), "--out", str(out), "-q", "--until", str(stop_at),
                          "--fps", str(FPS), "--format", "bgeo", "--threads", THREADS],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    # The run's folder holds the frames' folder and the volume-map cache (volume_maps/).
    frames = sorted(out.glob("*/particles_*.bgeo"))
    return [positions(f) for f in frames]


def lattice_order(x, origin, spacing):
    """`x` sorted by lattice index: rounding (x - origin) / spacing is safe for points within spacing/2 of
    the lattice that starts at `origin` (plain coordinate sorting is not: 1e-7 m of noise reorders rows)."""
    index = np.round((x - origin) / spacing).astype(np.int64)
    return x[np.lexsort((index[:, 2], index[:, 1], index[:, 0]))]


def metrics(frames):
    """Per frame: centre of mass (m; the particles have equal masses) and 99.9th-percentile height (m)."""
    return np.array([[*x.mean(axis=0), np.percentile(x[:, 1], 99.9)] for x in frames])


@pytest.mark.parametrize("name", sorted(SCENES))
def test_scene_matches_splishsplash(tmp_path, splash, name):
    stop_at, com_bound, height_bound = SCENES[name]
    WORK.mkdir(parents=True, exist_ok=True)
    scene = short_copy(splash, name, stop_at, WORK)
    theirs = run_splishsplash(splash, scene, tmp_path / "splishsplash")
    ours = run_meniscus(scene, tmp_path / "meniscus", stop_at)
    frames = int(round(stop_at * FPS)) + 1
    assert len(theirs) >= frames and len(ours) >= frames, (len(theirs), len(ours))
    theirs, ours = theirs[:frames], ours[:frames]
    counts = {len(x) for x in theirs + ours}
    assert counts == {len(theirs[0])}, f"particle counts differ: SPlisHSPlasH {len(theirs[0])}, all {counts}"
    spacing = 2 * json.loads(scene.read_text())["Configuration"]["particleRadius"]
    origin = ours[0].min(axis=0)
    first = np.abs(lattice_order(theirs[0], origin, spacing) - lattice_order(ours[0], origin, spacing)).max(axis=0)
    gap = np.abs(metrics(theirs) - metrics(ours))
    worst = gap.max(axis=0)
    print(f"\n{name}: {len(theirs[0])} particles in both; largest gaps over {frames} frames to t = {stop_at} s: "
          f"centre of mass x {worst[0]:.4f} m, y {worst[1]:.4f} m, z {worst[2]:.4f} m, "
          f"99.9 % height {worst[3]:.4f} m")
    for k in range(0, frames, max(1, frames // 8)):
        print(f"  t = {k / FPS:.2f} s: |d com| = {gap[k, :3].round(4)} m, |d h99.9| = {gap[k, 3]:.4f} m")
    print(f"  initial positions: largest difference {first.round(6)} m")
    # SPlisHSPlasH's first frame is one step in (measured: at most 0.85 mm, DoubleDamBreak's corner particles;
    # gravity alone moves 0.25 mm), Meniscus's is t = 0. A lattice shifted or resized by the import would move
    # particles by at least r, so a tenth of r separates the two.
    assert first.max() < 0.1 * spacing / 2, f"initial positions differ by {first} m"
    early = gap[: int(round(EARLY * FPS)) + 1].max(axis=0)
    assert early.max() <= EARLY_BOUND, f"until t = {EARLY} s: gaps {early} m (bound {EARLY_BOUND} m)"
    assert worst[:3].max() <= com_bound, f"centre of mass differs by {worst[:3]} m (bound {com_bound} m)"
    assert worst[3] <= height_bound, f"99.9 % height differs by {worst[3]:.4f} m (bound {height_bound} m)"
