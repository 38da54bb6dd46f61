"""Surfaces, rendering and particle files."""

import collections

import numpy as np
import pytest

import meniscus
from conftest import small_dam_break


def ball(radius=0.1, r=0.01):
    """Lattice points of spacing 2r inside a sphere of `radius` (m) at the origin."""
    k = np.arange(-radius, radius + 1e-9, 2 * r)
    g = np.stack(np.meshgrid(k, k, k, indexing="ij"), axis=-1).reshape(-1, 3)
    return g[np.linalg.norm(g, axis=1) <= radius].astype(np.float32)


def test_reconstruct_surface_of_a_ball_is_closed_and_round():
    points = ball()
    vertices, triangles, normals = meniscus.reconstruct_surface(points, 0.01)
    assert vertices.dtype == np.float32 and vertices.shape[1] == 3
    assert triangles.dtype == np.uint32 and triangles.shape[1] == 3
    assert normals.shape == vertices.shape
    assert triangles.max() < len(vertices)
    # Watertight and manifold: every edge in exactly two triangles, Euler characteristic of a sphere.
    edges = collections.Counter()
    for a, b, c in triangles.tolist():
        for e in ((a, b), (b, c), (c, a)):
            edges[tuple(sorted(e))] += 1
    assert set(edges.values()) == {2}
    assert len(vertices) - len(edges) + len(triangles) == 2
    # Round, about the ball's radius (the surface stands within a particle radius of the outer lattice).
    distance = np.linalg.norm(vertices, axis=1)
    assert abs(distance.mean() - 0.1) < 0.015 and distance.std() < 0.006
    # Unit normals pointing outward.
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-3)
    assert (np.einsum("ij,ij->i", normals, vertices) > 0).mean() > 0.99


def test_reconstruct_surface_checks_its_arguments():
    with pytest.raises(ValueError, match="particle_volume"):
        meniscus.reconstruct_surface(ball(), 0.01, particle_volume="cubes")
    with pytest.raises(ValueError, match="cube_size"):
        meniscus.reconstruct_surface(ball(), 0.01, cube_size=-1.0)
    with pytest.raises(ValueError, match="shape"):
        meniscus.reconstruct_surface(np.zeros((4, 2)), 0.01)


def changed_pixels(a, b, threshold=30):
    return (np.abs(a.astype(int) - b.astype(int)).max(axis=2) > threshold).mean()


def test_render_draws_the_fluid():
    scene = small_dam_break()
    world = meniscus.World(scene)
    renderer = meniscus.Renderer(160, 120)
    image = renderer.render(world, mode="particles", camera="front")
    assert image.shape == (120, 160, 4) and image.dtype == np.uint8
    # The same camera with the water column moved to the other end of the tank: many pixels change.
    moved = small_dam_break()
    moved.clear_fluid()
    moved.add_fluid_block((1.0, 0.0, 0.0), (1.25, 0.5, 0.24))
    other = renderer.render(meniscus.World(moved), mode="particles", camera="front")
    assert changed_pixels(image, other) > 0.05
    surface = meniscus.render(world, 160, 120, mode="surface", camera=((2.0, 1.0, 2.0), (0.6, 0.2, 0.1)))
    assert surface.shape == (120, 160, 4)
    assert changed_pixels(surface, image) > 0.02


def test_render_points_needs_a_radius():
    with pytest.raises(ValueError, match="radius"):
        meniscus.render(ball(), 64, 48)
    image = meniscus.render(ball(), 64, 48, mode="both", radius=0.01)
    assert image.shape == (48, 64, 4)
    assert image.reshape(-1, 4).std(axis=0).max() > 5  # not a blank frame


def test_bad_render_arguments_are_value_errors(world):
    with pytest.raises(ValueError, match="render mode"):
        meniscus.render(world, 32, 32, mode="wireframe")
    with pytest.raises(ValueError, match="camera 'diagonal'"):
        meniscus.render(world, 32, 32, camera="diagonal")
    with pytest.raises(ValueError, match="color_by"):
        meniscus.render(world, 32, 32, color_by="vorticity")


def test_write_vtu_is_read_back_by_meshio_and_read_particles(world, tmp_path):
    meshio = pytest.importorskip("meshio")
    for _ in range(3):
        world.step()
    path = tmp_path / "frame.vtu"
    meniscus.write_vtu(path, world)
    mesh = meshio.read(path)
    assert np.array_equal(mesh.points.astype(np.float32), world.positions)
    assert np.array_equal(mesh.point_data["velocity"].astype(np.float32), world.velocities)
    assert np.array_equal(mesh.point_data["density"].astype(np.float32).ravel(), world.density)
    back = meniscus.read_particles(path)
    assert np.array_equal(back["positions"], world.positions)
    assert np.array_equal(back["pressure"], world.pressure)
    assert back["time"] == pytest.approx(world.time, rel=1e-6)


def test_write_vtu_from_arrays(tmp_path):
    meshio = pytest.importorskip("meshio")
    points = ball()
    path = tmp_path / "ball.vtu"
    meniscus.write_vtu(path, points, density=np.full(len(points), 998.0))
    mesh = meshio.read(path)
    assert np.array_equal(mesh.points.astype(np.float32), points)
    assert np.all(mesh.point_data["density"] == 998.0)
    assert np.all(mesh.point_data["velocity"] == 0.0)
    with pytest.raises(ValueError, match="one row per particle"):
        meniscus.write_vtu(path, points, pressure=np.zeros(3))
    with pytest.raises(OSError):
        meniscus.read_particles(tmp_path / "missing.vtu")
