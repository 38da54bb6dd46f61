"""Type stubs of the meniscus package (SI units throughout: m, s, kg/m³, Pa)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Vec3 = Tuple[float, float, float]
Box = Tuple[Vec3, Vec3]
Path = Union[str, "PathLike[str]"]
Camera = Union[str, Tuple[Vec3, Vec3]]

class SceneError(ValueError):
    """A scene that cannot be used; the message names file, line, column and key as the CLI does."""

class SimulationError(RuntimeError):
    """A simulation that went unstable (the CLI's exit code 1)."""

def builtin_scenes() -> List[str]:
    """The names of the built-in scenes."""

class Scene:
    """A simulation setup: world configuration, end time and frame rate."""

    @staticmethod
    def load(path: Path) -> "Scene":
        """A scene file (.toml, or a SPlisHSPlasH .json) or a built-in scene name."""
    @staticmethod
    def builtin(name: str) -> "Scene":
        """A built-in scene (see builtin_scenes())."""
    @staticmethod
    def from_toml(text: str, name: str = "scene", base_dir: Optional[Path] = None) -> "Scene":
        """A scene from TOML text (format 1); mesh files are read from base_dir (default: built-in meshes only)."""
    def to_toml(self) -> str:
        """The scene as native TOML text, defaults included."""
    def save(self, path: Path) -> None:
        """Writes the scene (TOML) and its meshes (OBJ) beside it."""
    def validate(self) -> None:
        """Raises SceneError if World would refuse the configuration."""
    name: str
    @property
    def description(self) -> str: ...
    @property
    def warnings(self) -> List[str]: ...
    particle_radius: float
    """Particle radius r (m); the lattice spacing is 2r."""
    end_time: float
    """Simulated time to run (s)."""
    fps: float
    """Output frames per simulated second (1/s)."""
    gravity: Vec3
    """Gravitational acceleration (m/s²)."""
    container: Box
    """The container box (min, max) (m)."""
    rest_density: float
    """Rest density ρ₀ (kg/m³)."""
    viscosity: float
    """Kinematic viscosity ν (m²/s)."""
    max_particles: int
    device: str
    """Where the solver runs: 'cpu' or 'gpu' (DFSPH through wgpu compute; docs/gpu.md)."""
    pair_gradients: str
    """DFSPH only: 'cached', 'compact' or 'recomputed', what a step keeps of its fluid pairs (the same results to
    the bit; less memory, more time; solver.dfsph.pair_gradients)."""
    diffuse: bool
    """Whether a World simulates spray, foam and bubbles from its first step ([diffuse] enabled)."""
    @property
    def solver(self) -> str:
        """'dfsph' or 'muller2003'."""
    @property
    def fluid_blocks(self) -> List[Box]:
        """Boxes initially filled with fluid at rest (m)."""
    def add_fluid_block(self, min: Vec3, max: Vec3) -> None:
        """Adds a box (m) filled with fluid at rest."""
    def clear_fluid(self) -> None:
        """Removes every fluid block, fluid mesh and listed particle."""
    @property
    def solids(self) -> List[Dict[str, Any]]:
        """[{'shape', 'center', 'motion', 'no_slip'}, ...]"""
    def add_box_solid(
        self,
        center: Vec3,
        half_extents: Vec3,
        *,
        axis: Vec3 = (0.0, 1.0, 0.0),
        angle_deg: float = 0.0,
        density: Optional[float] = None,
        no_slip: bool = True,
    ) -> None:
        """A box solid (m); density (kg/m³) makes it a floating rigid body."""
    def add_sphere_solid(
        self, center: Vec3, radius: float, *, density: Optional[float] = None, no_slip: bool = True
    ) -> None: ...
    def add_cylinder_solid(
        self,
        center: Vec3,
        radius: float,
        height: float,
        *,
        axis: Vec3 = (0.0, 1.0, 0.0),
        angle_deg: float = 0.0,
        density: Optional[float] = None,
        no_slip: bool = True,
    ) -> None: ...
    def add_mesh_solid(
        self,
        path: Path,
        *,
        translation: Vec3 = (0.0, 0.0, 0.0),
        scale: Vec3 = (1.0, 1.0, 1.0),
        density: Optional[float] = None,
        no_slip: bool = True,
    ) -> None: ...
    def clear_solids(self) -> None: ...

class StepStats:
    """What one step did."""

    dt: float
    """Time step (s)."""
    time: float
    """Simulated time after the step (s)."""
    max_speed: float
    """Largest particle speed (m/s)."""
    avg_density_error: float
    """Mean compression max(ρ − ρ₀, 0)/ρ₀."""
    max_density_error: float
    """Largest compression."""
    pressure_iterations: int
    divergence_iterations: int
    @property
    def iterations(self) -> int:
        """Pressure plus divergence iterations."""
    particles_outside: int
    wall_guard_hits: int
    emitted: int
    removed: int

class State:
    """A world's complete dynamic state; compare with ==."""

    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def particle_count(self) -> int: ...
    @property
    def positions(self) -> npt.NDArray[np.float32]: ...
    @property
    def velocities(self) -> npt.NDArray[np.float32]: ...

class World:
    """A simulation built from a Scene; steps release the GIL."""

    def __init__(
        self, scene: Scene, threads: Optional[int] = None, map_cache: Optional[Path] = None
    ) -> None: ...
    def step(self) -> StepStats:
        """One time step; raises SimulationError if the simulation went unstable."""
    def run(
        self,
        until: Optional[float] = None,
        every: Optional[float] = None,
        callback: Optional[Callable[["World"], Any]] = None,
    ) -> int:
        """Steps to `until` (s), calling callback(world) after each step or each `every` s; returns steps taken."""
    @property
    def time(self) -> float:
        """Simulated time (s)."""
    @property
    def steps(self) -> int: ...
    @property
    def particle_count(self) -> int: ...
    @property
    def particle_radius(self) -> float: ...
    @property
    def particle_mass(self) -> float: ...
    @property
    def rest_density(self) -> float: ...
    @property
    def container(self) -> Box: ...
    @property
    def solver(self) -> str: ...
    @property
    def scene(self) -> Scene: ...
    @property
    def last_stats(self) -> StepStats: ...
    @property
    def positions(self) -> npt.NDArray[np.float32]:
        """Read-only (N, 3) positions (m), owned by the world, updated in place by each step."""
    @property
    def velocities(self) -> npt.NDArray[np.float32]:
        """Read-only (N, 3) velocities (m/s)."""
    @property
    def density(self) -> npt.NDArray[np.float32]:
        """Read-only (N,) densities (kg/m³)."""
    @property
    def pressure(self) -> npt.NDArray[np.float32]:
        """Read-only (N,) pressures (Pa)."""
    def set_velocities(self, velocities: npt.ArrayLike) -> None:
        """Replaces the velocities (m/s), shape (N, 3)."""
    @property
    def diffuse(self) -> Optional[Dict[str, npt.NDArray[Any]]]:
        """Spray, foam and bubbles, None while off: new arrays 'positions' (M, 3) m, 'velocities' (M, 3) m/s,
        'lifetime' (M,) s, 'type' (M,) uint8 (0 spray, 1 foam, 2 bubble)."""
    def set_diffuse(self, enabled: bool) -> None:
        """Switches spray, foam and bubbles on (the scene's [diffuse] parameters) or off."""
    def state(self) -> State: ...
    def restore_state(self, state: State) -> None: ...
    @staticmethod
    def restore(
        scene: Scene, state: State, threads: Optional[int] = None, map_cache: Optional[Path] = None
    ) -> "World": ...
    def save_checkpoint(self, path: Path) -> None: ...
    @staticmethod
    def load_checkpoint(
        path: Path, threads: Optional[int] = None, map_cache: Optional[Path] = None
    ) -> "World": ...

def reconstruct_surface(
    points: npt.ArrayLike,
    radius: float,
    *,
    kernel_radius: float = 4.0,
    cube_size: float = 0.5,
    iso_value: float = 0.5,
    smoothing_iterations: int = 0,
    laplacian_iterations: int = 50,
    particle_volume: str = "lattice",
    interior_culling: bool = True,
    anisotropic: bool = False,
    anisotropic_smoothing: float = 0.9,
) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32], npt.NDArray[np.float32]]:
    """(vertices (V, 3) m, triangles (T, 3), normals (V, 3)) of the liquid surface."""

class Renderer:
    """An offscreen renderer of a fixed size, for many frames."""

    def __init__(self, width: int = 1280, height: int = 720) -> None: ...
    @property
    def adapter(self) -> str: ...
    def render(
        self,
        source: Union[World, npt.ArrayLike],
        *,
        mode: str = "surface",
        camera: Optional[Camera] = None,
        color_by: str = "speed",
        colormap: str = "viridis",
        radius: Optional[float] = None,
    ) -> npt.NDArray[np.uint8]: ...

def render(
    source: Union[World, npt.ArrayLike],
    width: int = 1280,
    height: int = 720,
    *,
    mode: str = "surface",
    camera: Optional[Camera] = None,
    color_by: str = "speed",
    colormap: str = "viridis",
    radius: Optional[float] = None,
) -> npt.NDArray[np.uint8]:
    """An (height, width, 4) uint8 RGBA image of a World or of points (radius= the particle radius, m)."""

def write_vtu(
    path: Path,
    source: Union[World, npt.ArrayLike],
    *,
    velocities: Optional[npt.ArrayLike] = None,
    density: Optional[npt.ArrayLike] = None,
    pressure: Optional[npt.ArrayLike] = None,
    time: float = 0.0,
) -> None: ...
def read_particles(path: Path) -> Dict[str, Any]:
    """{'positions': (N, 3), and for .vtu 'velocities', 'density', 'pressure', 'time'}."""
