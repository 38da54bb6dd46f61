"""Meniscus from Python: load and edit scenes, step a fluid simulation with its particles as numpy arrays,
reconstruct liquid surfaces and render frames headless. All quantities are SI (m, s, kg/m³, Pa).

    import meniscus
    world = meniscus.World(meniscus.Scene.builtin("dam_break"))
    world.run(until=0.5)
    x = world.positions          # read-only (N, 3) float32, updated in place by every step

See docs/python.md in the repository for a walk-through.
"""

from ._meniscus import (
    Renderer,
    Scene,
    SceneError,
    SimulationError,
    State,
    StepStats,
    World,
    __version__,
    builtin_scenes,
    read_particles,
    reconstruct_surface,
    render,
    write_vtu,
)

__all__ = [
    "Renderer",
    "Scene",
    "SceneError",
    "SimulationError",
    "State",
    "StepStats",
    "World",
    "__version__",
    "builtin_scenes",
    "read_particles",
    "reconstruct_surface",
    "render",
    "write_vtu",
]
