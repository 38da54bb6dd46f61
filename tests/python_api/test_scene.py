"""Scenes: loading, editing, TOML round trips, and errors with the CLI's file/line/key messages."""

import subprocess

import numpy as np
import pytest

import meniscus
from conftest import small_dam_break

BAD_TOML = 'format = 1\n[simulation]\nparticle_radius = "big"\n'


def test_builtins_are_listed_and_load():
    names = meniscus.builtin_scenes()
    assert "dam_break" in names and "emitter" in names
    scene = meniscus.Scene.builtin("dam_break")
    assert scene.name == "dam_break"
    assert scene.solver == "dfsph"
    assert scene.particle_radius == pytest.approx(0.0075)
    assert scene.end_time == pytest.approx(2.0)
    assert scene.container == (pytest.approx((0.0, 0.0, 0.0)), pytest.approx((1.25, 0.7, 0.24)))
    assert len(scene.fluid_blocks) == 1


def test_editing_changes_the_world_built():
    scene = small_dam_break()
    n_one_block = meniscus.World(scene).particle_count
    scene.add_fluid_block((1.0, 0.0, 0.0), (1.2, 0.2, 0.24))
    assert len(scene.fluid_blocks) == 2
    n_two_blocks = meniscus.World(scene).particle_count
    # 0.2 × 0.2 × 0.24 m at spacing 0.04 m: 5 × 5 × 6 lattice points.
    assert n_two_blocks - n_one_block == 150
    scene.particle_radius = 0.01
    assert meniscus.World(scene).particle_count > 4 * n_two_blocks


def test_solids_are_added_and_displace_fluid():
    scene = small_dam_break()
    before = meniscus.World(scene).particle_count
    scene.add_box_solid((0.125, 0.25, 0.12), (0.05, 0.05, 0.05))
    scene.add_sphere_solid((0.6, 0.1, 0.12), 0.05)
    scene.add_cylinder_solid((0.9, 0.1, 0.12), 0.04, 0.2, density=500.0)
    assert [s["shape"] for s in scene.solids] == ["box", "sphere", "cylinder"]
    assert [s["motion"] for s in scene.solids] == ["static", "static", "dynamic"]
    world = meniscus.World(scene)
    assert world.particle_count < before  # particles inside the box solid are removed
    world.step()


def test_toml_round_trip_keeps_the_configuration():
    scene = small_dam_break()
    scene.add_box_solid((0.6, 0.1, 0.12), (0.05, 0.1, 0.05), axis=(0.0, 1.0, 0.0), angle_deg=30.0)
    scene.end_time = 0.75
    text = scene.to_toml()
    again = meniscus.Scene.from_toml(text, name="again")
    assert again.to_toml() == text
    assert again.particle_radius == scene.particle_radius
    assert again.end_time == 0.75
    assert meniscus.World(again).particle_count == meniscus.World(scene).particle_count


def test_save_and_load_a_file(tmp_path):
    scene = small_dam_break()
    path = tmp_path / "mine.toml"
    scene.save(path)
    loaded = meniscus.Scene.load(path)
    assert loaded.name == "mine"
    assert loaded.to_toml() == scene.to_toml()


def test_bad_values_are_refused_when_set():
    scene = small_dam_break()
    with pytest.raises(ValueError, match="particle_radius must be positive"):
        scene.particle_radius = -1.0
    with pytest.raises(ValueError, match="min .* must be below max"):
        scene.add_fluid_block((0.5, 0.0, 0.0), (0.1, 0.1, 0.1))


def test_scene_errors_carry_file_line_and_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_TOML)
    with pytest.raises(meniscus.SceneError) as e:
        meniscus.Scene.load(path)
    message = str(e.value)
    assert f"{path}:3:19" in message
    assert "key `simulation.particle_radius`" in message
    assert isinstance(e.value, ValueError)
    with pytest.raises(meniscus.SceneError, match=r"<string>:3:19: key `simulation.particle_radius`"):
        meniscus.Scene.from_toml(BAD_TOML)


def test_scene_error_is_the_cli_message(tmp_path, meniscus_bin):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_TOML)
    with pytest.raises(meniscus.SceneError) as e:
        meniscus.Scene.load(path)
    cli = subprocess.run([meniscus_bin, "check", str(path)], capture_output=True, text=True)
    assert cli.returncode == 2
    first_line = str(e.value).splitlines()[0]
    assert f"error: {first_line}" in cli.stderr, (first_line, cli.stderr)


def test_unknown_scene_lists_the_builtins():
    with pytest.raises(meniscus.SceneError, match="dam_break"):
        meniscus.Scene.load("no_such_scene")
    with pytest.raises(meniscus.SceneError, match="dam_break"):
        meniscus.Scene.builtin("no_such_scene")


def test_a_refused_configuration_raises_scene_error():
    scene = small_dam_break()
    scene.add_fluid_block((2.0, 0.0, 0.0), (2.5, 0.2, 0.2))  # outside the container
    with pytest.raises(meniscus.SceneError, match="builtin:dam_break"):
        meniscus.World(scene)


def test_mesh_solids_are_saved_beside_the_scene_and_found_again(tmp_path):
    cube = tmp_path / "cube.obj"
    v = [(x, y, z) for x in (-0.05, 0.05) for y in (-0.05, 0.05) for z in (-0.05, 0.05)]
    faces = [f[::-1] for f in [(1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3), (2, 4, 8, 6)]]  # outward
    cube.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in v) + "".join(f"f {a} {b} {c} {d}\n" for a, b, c, d in faces))
    scene = small_dam_break()
    scene.add_mesh_solid(cube, translation=(0.6, 0.05, 0.12))
    assert scene.solids[-1]["shape"] == "mesh"
    scene.save(tmp_path / "withmesh.toml")
    assert (tmp_path / "withmesh_solid0.obj").is_file()
    loaded = meniscus.Scene.load(tmp_path / "withmesh.toml")
    again = meniscus.Scene.from_toml((tmp_path / "withmesh.toml").read_text(), name="x", base_dir=tmp_path)
    assert loaded.solids[-1]["shape"] == again.solids[-1]["shape"] == "mesh"
    with pytest.raises(meniscus.SceneError, match="withmesh_solid0.obj"):
        meniscus.Scene.from_toml((tmp_path / "withmesh.toml").read_text())
    meniscus.World(loaded).step()


def test_checkpoints_of_mesh_solids_write_their_meshes_and_continue_after_a_move(tmp_path):
    cube = tmp_path / "cube.obj"
    v = [(x, y, z) for x in (-0.05, 0.05) for y in (-0.05, 0.05) for z in (-0.05, 0.05)]
    faces = [f[::-1] for f in [(1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3), (2, 4, 8, 6)]]
    cube.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in v) + "".join(f"f {a} {b} {c} {d}\n" for a, b, c, d in faces))
    scene = small_dam_break()
    scene.add_mesh_solid(cube, translation=(0.6, 0.05, 0.12))
    a = meniscus.World(scene, threads=2)
    for _ in range(3):
        a.step()
    run = tmp_path / "run"
    run.mkdir()
    a.save_checkpoint(run / "ckpt.mckpt")
    assert (run / "ckpt_solid0.obj").is_file()
    moved = tmp_path / "moved"
    run.rename(moved)
    cube.unlink()
    b = meniscus.World.load_checkpoint(moved / "ckpt.mckpt", threads=2)
    for _ in range(3):
        a.step()
        b.step()
    assert a.state() == b.state()


def test_pair_gradients_trade_memory_for_time_with_the_same_results():
    scenes = {mode: small_dam_break() for mode in ("cached", "compact", "recomputed")}
    assert scenes["cached"].pair_gradients == "cached", "cached is the default"
    for mode, scene in scenes.items():
        scene.pair_gradients = mode
        assert scene.pair_gradients == mode
    assert 'pair_gradients = "compact"' in scenes["compact"].to_toml()
    positions = {}
    for mode, scene in scenes.items():
        world = meniscus.World(scene, threads=2)
        for _ in range(15):
            world.step()
        positions[mode] = world.positions.copy()
    assert np.array_equal(positions["cached"], positions["compact"])
    assert np.array_equal(positions["cached"], positions["recomputed"])
    with pytest.raises(ValueError, match="recomputed"):
        scenes["cached"].pair_gradients = "none"
