"""The GPU solver from Python: `scene.device = "gpu"` steps on the GPU (lavapipe in CI), the arrays follow,
`set_velocities` reaches the device, and the run stays close to the CPU's. Fails without a GPU adapter unless
MENISCUS_SKIP_GPU_TESTS=1."""

import os

import numpy as np
import pytest

import meniscus
from conftest import small_dam_break

pytestmark = pytest.mark.skipif(
    os.environ.get("MENISCUS_SKIP_GPU_TESTS") == "1", reason="MENISCUS_SKIP_GPU_TESTS=1 (needs a GPU adapter)"
)


def test_a_gpu_world_steps_and_its_arrays_follow():
    cpu_scene, gpu_scene = small_dam_break(), small_dam_break()
    gpu_scene.device = "gpu"
    assert (cpu_scene.device, gpu_scene.device) == ("cpu", "gpu")
    assert 'device = "gpu"' in gpu_scene.to_toml()
    cpu, gpu = meniscus.World(cpu_scene, threads=2), meniscus.World(gpu_scene, threads=2)
    x0 = gpu.positions.copy()
    for _ in range(20):
        cpu.step()
        gpu.step()
    assert gpu.particle_count == cpu.particle_count
    assert not np.array_equal(gpu.positions, x0), "the arrays follow the device"
    assert abs(gpu.time - cpu.time) < 0.05 * cpu.time
    drift = np.abs(gpu.positions.mean(axis=0) - cpu.positions.mean(axis=0)).max()
    assert drift < 0.1 * gpu_scene.particle_radius, drift


def test_set_velocities_reaches_the_gpu():
    scene = small_dam_break()
    scene.device = "gpu"
    world = meniscus.World(scene, threads=2)
    v = np.zeros((world.particle_count, 3), dtype=np.float32)
    v[:, 0] = 0.5
    world.set_velocities(v)
    x0 = world.positions.mean(axis=0)
    world.step()
    assert world.positions.mean(axis=0)[0] - x0[0] > 0.4 * world.last_stats.dt


def test_a_bad_device_is_a_value_error_and_an_unsupported_scene_a_scene_error():
    scene = small_dam_break()
    with pytest.raises(ValueError, match="cpu"):
        scene.device = "tpu"
    text = scene.to_toml().replace('method = "dfsph"', 'method = "muller2003"', 1)
    assert 'method = "muller2003"' in text
    muller = meniscus.Scene.from_toml(text)
    muller.device = "gpu"
    with pytest.raises(meniscus.SceneError, match="solver.method.*--device cpu"):
        meniscus.World(muller, threads=2)
