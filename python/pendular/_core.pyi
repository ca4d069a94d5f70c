"""Type stub of the compiled extension ``pendular._core``.

Users should prefer the Python classes ``pendular.Material``, ``pendular.Packing`` and
``pendular.Simulation``, which wrap these. SI units everywhere, compression positive.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

F64 = npt.NDArray[np.float64]

# ---- DEM engine ----

class Material:
    def __init__(
        self,
        kn_over_d: float = 10e6,
        kt_over_kn: float = 0.21,
        friction_deg: float = 20.0,
        density: float = 2500.0,
    ) -> None: ...
    @property
    def kn_over_d(self) -> float: ...  # [Pa]
    @property
    def kt_over_kn(self) -> float: ...
    @property
    def friction_deg(self) -> float: ...  # [deg]
    @property
    def density(self) -> float: ...  # [kg/m3]

class Packing:
    @staticmethod
    def random(
        n: int, d_min: float, d_max: float, seed: int, solid_fraction: float = 0.3
    ) -> Packing: ...
    @staticmethod
    def from_arrays(
        centers: F64, radii: F64, cell: F64, overlap_tolerance: float = 0.02
    ) -> Packing: ...
    @staticmethod
    def load(path: str, overlap_tolerance: float = 0.02) -> Packing: ...
    def save(self, path: str) -> None: ...
    @property
    def centers(self) -> F64: ...  # (N, 3) [m]
    @property
    def radii(self) -> F64: ...  # (N,) [m]
    @property
    def cell(self) -> F64: ...  # (3,) [m]
    def solid_volume(self) -> float: ...  # [m3]
    def __len__(self) -> int: ...

def _panic_for_tests(message: str) -> None: ...  # raises SimulationError (test hook)
def _panic_on_entry(
    what: str | None = None,
) -> None: ...  # arms the binding `what` to panic once (test hook)

class StabilityLimits:
    """Limits of the instability checks of ``Simulation.run`` (frozen)."""

    def __init__(
        self,
        *,
        max_step_displacement: float | None = None,  # |v| dt / R [-], default 0.05
        max_overlap: float | None = None,  # (R1 + R2 - |l|) / (R1 + R2) [-], default 0.25
        max_kinetic_growth: float | None = None,  # factor between checks [-], default 1e6
        check_every: int | None = None,  # steps, default 10; 0: off
    ) -> None: ...
    max_step_displacement: float
    max_overlap: float
    max_kinetic_growth: float
    check_every: int

class Simulation:
    def __init__(
        self,
        packing: Packing,
        material: Material,
        *,
        damping: float = 0.2,
        dt_safety: float = 0.3,
        dt: float | None = None,
        density_scaling: float = 1.0,
        skin: float | None = None,
        search_gap: float = 0.0,
        search_fraction: float = 0.0,
        threads: int | None = None,
    ) -> None: ...
    def run(self, steps: int) -> None: ...
    def compress_isotropic(
        self,
        stress: float,
        void_ratio: float | None = None,
        compaction_friction_deg: float | None = None,
        unbalanced_tol: float = 0.01,
        stress_tol: float = 0.005,
        friction_factor: float = 0.9,
        void_ratio_tol: float = 0.002,
        inertial_number: float = 0.01,
        check_every: int = 200,
        max_steps: int = 3_000_000,
        callback: Callable[[dict], Any] | None = None,
    ) -> dict[str, Any]: ...
    def triaxial(
        self,
        axial_strain: float = 0.45,
        lateral_stress: float = 10e3,
        strain_rate: float | None = None,
        inertial_number: float = 1e-3,
        record_every: int | None = None,
        callback: Callable[[dict], Any] | None = None,
    ) -> dict[str, Any]: ...
    def set_axis_control(
        self, axis: int, *, stress: float | None = None, strain_rate: float | None = None
    ) -> None: ...
    def axis_controls(self) -> list[tuple[str, float]]: ...
    def set_max_strain_rate(self, rate: float) -> None: ...
    stability_limits: StabilityLimits
    @property
    def max_strain_rate(self) -> float: ...  # [1/s]
    @property
    def strain_rate(self) -> F64: ...  # (3,) [1/s]
    friction_deg: float  # [deg]
    damping: float
    threads: int | None
    @property
    def density_scaling(self) -> float: ...
    @property
    def material(self) -> Material: ...
    def stress(self, part: str = "total") -> F64: ...  # (3, 3) [Pa]
    def part_names(self) -> list[str]: ...
    def void_ratio(self) -> float: ...
    def coordination(self) -> float: ...
    def contact_count(self) -> int: ...
    def fabric(self) -> F64: ...  # (3, 3)
    def unbalanced_force(self) -> float: ...
    def kinetic_energy(self) -> float: ...  # [J]
    def packing(self) -> Packing: ...
    def positions(self) -> F64: ...  # (N, 3) [m]
    def velocities(self) -> F64: ...  # (N, 3) [m/s]
    def angular_velocities(self) -> F64: ...  # (N, 3) [rad/s]
    def forces(self) -> F64: ...  # (N, 3) [N]
    def radii(self) -> F64: ...  # (N,) [m]
    def set_velocities(self, v: F64) -> None: ...
    def interactions(
        self, part: str = "contact", active_only: bool = True
    ) -> dict[str, np.ndarray]: ...
    @property
    def step_count(self) -> int: ...
    @property
    def time(self) -> float: ...  # [s]
    @property
    def dt(self) -> float: ...  # [s]
    @property
    def cell(self) -> F64: ...  # (3,) [m]
    @property
    def n_particles(self) -> int: ...
    @property
    def neighbor_builds(self) -> int: ...
    @property
    def pair_count(self) -> int: ...
    def save(self, path: str) -> None: ...
    @staticmethod
    def load(path: str, threads: int | None = None) -> Simulation: ...
    def copy(self) -> Simulation: ...

# ---- capillary bridges (capillary work) ----

# ---- wet engine and capillary analysis (wet work; wrapped by pendular.wet and
# pendular.Simulation) ----
def capillary_state(
    packing: Packing,
    suction: float,
    surface_tension: float,
    contact_angle: float,
    rule: str,
    overlap: str,
    exact: bool,
    cache_dir: str | None = None,
) -> dict: ...
def sim_set_suction(
    sim: Simulation,
    suction: float,
    surface_tension: float,
    contact_angle: float,
    rule: str,
    overlap: str,
    cache_dir: str | None = None,
) -> None: ...
def sim_remove_suction(sim: Simulation) -> bool: ...
def sim_capillary_settings(sim: Simulation) -> dict | None: ...
def sim_capillary_state(sim: Simulation, exact: bool = True) -> dict: ...

class IsotropicState:
    """Where an isotropic compression stands between two checks (frozen)."""

    def __init__(
        self,
        *,
        start_step: int,
        working_friction_deg: float,
        friction_deg: float,
        factor: float,
        refinements: int,
        unreachable: bool,
        equilibrium: bool,
        undo_friction_deg: float | None,
        undo_count: int,
    ) -> None: ...
    start_step: int  # step count when the compression began
    working_friction_deg: float  # [deg], restored after compaction
    friction_deg: float  # [deg], current compaction friction
    factor: float  # [-], on tan(phi) per friction decrease
    refinements: int  # undos so far
    unreachable: bool  # target void ratio out of reach
    equilibrium: bool  # compaction over, finding equilibrium
    undo_friction_deg: float | None  # [deg], friction of the undo snapshot if one is held
    undo_count: int  # undo snapshots taken so far

class IsotropicCompression:
    """Simulation.compress_isotropic in checkpointable pieces."""

    def __init__(
        self,
        sim: Simulation,
        stress: float,
        void_ratio: float | None = None,
        compaction_friction_deg: float | None = None,
        unbalanced_tol: float = 0.01,
        stress_tol: float = 0.005,
        friction_factor: float = 0.9,
        void_ratio_tol: float = 0.002,
        inertial_number: float = 0.01,
        check_every: int = 200,
        max_steps: int = 3_000_000,
        *,
        state: IsotropicState | None = None,
        undo: Simulation | None = None,
    ) -> None: ...
    def advance(
        self,
        sim: Simulation,
        max_checks: int | None = None,
        callback: Callable[[dict], Any] | None = None,
    ) -> dict[str, Any] | None: ...  # the report, or None when paused
    @property
    def state(self) -> IsotropicState: ...
    @property
    def undo(self) -> Simulation | None: ...  # a copy of the undo snapshot
