"""The DEM simulation: spheres in a deformable, stress-controlled periodic cell."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from . import _core
from ._args import (
    Quantity,
    friction_degrees,
    keyword_only,
    optional,
    quantity,
    renamed,
    warn_renamed,
)
from .material import Material
from .packing import Packing, _float_array

if TYPE_CHECKING:
    from .wet import CapillaryState

#: A progress callback: called with a ``pendular._core.Progress``; returning ``False``
#: stops the experiment (reported as interrupted).
ProgressCallback = Callable[[_core.Progress], "bool | None"]

F64 = npt.NDArray[np.float64]


def _progress_bar(total: float | None, desc: str) -> Any:
    from .progress import Progress

    return Progress(total, desc, unit="%" if total else "checks")


class Simulation:
    """A DEM simulation (linear contact with Coulomb friction, Cundall damping,
        leapfrog time stepping; capillary bridges once ``set_suction`` is called) of a
        packing in a periodic cell whose axes are each stress- or
    strain-rate-controlled. SI units everywhere, compression positive.

        Engine options (keyword-only; ``None`` takes the engine's default, in
        ``pendular._core.DEFAULTS``; physical ones accept strings with units):
        ``damping`` (Cundall local damping, [0, 1), default 0.2), ``dt_safety``
        (dt = dt_safety * sqrt(m_min / kn_max), (0, 1], default 0.3), ``dt`` [s]
        (overrides), ``density_scaling`` (>= 1, default 1 = off; reported in ``repr``),
        ``skin`` [m] (Verlet skin, default 0.1 mean diameter), ``search_gap`` [m] and
        ``search_fraction`` (extra neighbour range beyond contact, as a gap or a fraction of
        R1+R2; default 0), ``threads`` (default: ``RAYON_NUM_THREADS``; results do not depend on it;
        runs of fewer than 4000 spheres use one thread, where a second one was measured to
        cost more than it gives).

        >>> pk = Packing.random(n=100, d_min=0.25e-3, d_max=0.30e-3, seed=1)
        >>> sim = Simulation(pk, Material())
        >>> sim.run(10); sim.step_count
        10
    """

    __slots__ = ("_inner",)

    def __init__(
        self,
        packing: Packing,
        material: Material,
        *,
        damping: float | None = None,
        dt_safety: float | None = None,
        dt: Quantity | None = None,
        density_scaling: float | None = None,
        skin: Quantity | None = None,
        search_gap: Quantity | None = None,
        search_fraction: float | None = None,
        threads: int | None = None,
    ) -> None:
        if not isinstance(packing, Packing):
            raise TypeError("packing: expected a pendular.Packing")
        if not isinstance(material, Material):
            raise TypeError("material: expected a pendular.Material")
        self._inner = _core.Simulation(
            packing._inner,
            material._inner,
            damping=optional("damping", damping, "dimensionless"),
            dt_safety=optional("dt_safety", dt_safety, "dimensionless"),
            dt=optional("dt", dt, "time"),
            density_scaling=optional("density_scaling", density_scaling, "dimensionless"),
            skin=optional("skin", skin, "length"),
            search_gap=optional("search_gap", search_gap, "length"),
            search_fraction=optional("search_fraction", search_fraction, "dimensionless"),
            threads=_threads(threads),
        )

    @classmethod
    def _wrap(cls, inner: _core.Simulation) -> Simulation:
        obj = cls.__new__(cls)
        obj._inner = inner
        return obj

    # ---- running ----
    def run(self, steps: int) -> None:
        """Advance ``steps`` time steps under the current cell control. Raises
        ``pendular.SimulationError`` at the first sign of instability (see
        ``stability_limits``); the state is then that of the failing step."""
        if int(steps) != steps or steps < 0:
            raise ValueError(f"steps: is {steps}; valid range: integer >= 0")
        self._inner.run(int(steps))

    @renamed("compaction_friction_deg", "compaction_friction_angle", degrees=True)
    def compress_isotropic(
        self,
        stress: Quantity,
        void_ratio: float | None = None,
        *,
        compaction_friction_angle: Quantity | None = None,
        unbalanced_tol: float | None = None,
        stress_tol: float | None = None,
        friction_factor: float | None = None,
        void_ratio_tol: float | None = None,
        inertial_number: float | None = None,
        check_every: int | None = None,
        max_steps: int | None = None,
        callback: ProgressCallback | None = None,
        progress: bool = False,
    ) -> _core.IsotropicReport:
        """Isotropic compression to ``stress`` [Pa] on every axis, ending in static
        equilibrium (unbalanced force ratio < ``unbalanced_tol``, default 0.01, each normal
        stress within ``stress_tol``, default 0.005, of the target). With ``void_ratio``
        (and no ``compaction_friction_angle`` [rad], or a string ``"2 deg"``), friction
        is multiplied (in tan) by ``friction_factor`` (default 0.9) each time the packing
        settles while still looser than the target, then the working friction is
        restored. A decrease that settles denser than ``void_ratio - void_ratio_tol``
        (default 0.002) is undone (the state before it restored) and retried with a
        smaller one (up to 4 times); the void ratio then usually ends within
        ``void_ratio_tol`` below the target (a packing that keeps collapsing at unchanged
        friction can still end denser: the report gives the void ratio reached).
        Compaction strain rate
        bounded by the inertial number ``inertial_number`` (default 0.01); at most
        ``max_steps`` (default 3e6). ``None`` takes the engine's default
        (``pendular._core.DEFAULTS``).

        ``callback(info: pendular._core.Progress)`` is called every ``check_every``
        (default 200) steps (``False`` stops); ``progress=True`` shows a progress bar (a
        line every few per cent in a log). Never more than ``max_steps`` steps. Returns a
        ``pendular._core.IsotropicReport``: ``steps``, ``void_ratio``, ``coordination``,
        ``stress`` (3, 3) [Pa], ``unbalanced_force``, ``compaction_friction_angle`` [rad],
        ``converged`` (equilibrium reached, at the target void ratio when one is given),
        ``interrupted``, ``stop_reason`` (why it stopped: the target, ``max_steps``, a
        target void ratio out of reach even frictionless, or the callback),
        ``density_scaling`` (1: off).
        """
        cb, close = _compose(callback, progress, None, "compress")
        try:
            return self._inner.compress_isotropic(
                quantity("stress", stress, "pressure"),
                optional("void_ratio", void_ratio, "dimensionless"),
                compaction_friction_deg=friction_degrees(
                    "compaction_friction_angle", compaction_friction_angle
                ),
                unbalanced_tol=optional("unbalanced_tol", unbalanced_tol, "dimensionless"),
                stress_tol=optional("stress_tol", stress_tol, "dimensionless"),
                friction_factor=optional("friction_factor", friction_factor, "dimensionless"),
                void_ratio_tol=optional("void_ratio_tol", void_ratio_tol, "dimensionless"),
                inertial_number=optional("inertial_number", inertial_number, "dimensionless"),
                check_every=_count("check_every", check_every),
                max_steps=_count("max_steps", max_steps),
                callback=cb,
            )
        finally:
            close()

    def triaxial(
        self,
        axial_strain: Quantity | None = None,
        lateral_stress: Quantity | None = None,
        *,
        strain_rate: Quantity | None = None,
        inertial_number: float | None = None,
        record_every: int | None = None,
        callback: ProgressCallback | None = None,
        progress: bool = False,
    ) -> _core.TriaxialSeries:
        """Triaxial compression along y (strain rate imposed) with x and z held at
        ``lateral_stress`` [Pa] (default 10 kPa), to the axial strain ``1 - Ly/Ly0`` =
        ``axial_strain`` (default 0.45, or ``"45 %"``). Default rate [1/s]:
        ``I / (d_mean sqrt(rho / lateral_stress))`` with inertial number ``I =
        inertial_number`` (default 1e-3: quasi-static). Records every ``record_every``
        steps (default: about 200 records); ``callback(info)`` is called at each record.
        ``None`` takes the engine's default (``pendular._core.DEFAULTS``).

        Returns a ``pendular._core.TriaxialSeries`` of numpy arrays: ``step``, ``time``
        [s], ``axial_strain``, ``volumetric_strain`` (``1 - V/V0``), ``stress`` (n, 3, 3;
        total) [Pa], ``contact_stress`` (n, 3, 3) [Pa], ``void_ratio``, ``coordination``,
        ``fabric`` (n, 3, 3), ``unbalanced_force``, ``cell`` (n, 3) [m]; and
        ``strain_rate`` [1/s], ``interrupted``, ``density_scaling`` (1: off).
        """
        cb, close = _compose(callback, progress, 100.0, "triaxial")
        try:
            return self._inner.triaxial(
                optional("axial_strain", axial_strain, "dimensionless"),
                optional("lateral_stress", lateral_stress, "pressure"),
                strain_rate=optional("strain_rate", strain_rate, "rate"),
                inertial_number=optional("inertial_number", inertial_number, "dimensionless"),
                record_every=_count("record_every", record_every),
                callback=cb,
            )
        finally:
            close()

    def set_axis_control(
        self, axis: int, *, stress: Quantity | None = None, strain_rate: Quantity | None = None
    ) -> None:
        """Control axis 0, 1 or 2 (x, y, z) by a target stress [Pa] or a strain rate
        ``d ln L / dt`` [1/s] (negative compresses)."""
        self._inner.set_axis_control(
            int(axis),
            stress=optional("stress", stress, "pressure"),
            strain_rate=optional("strain_rate", strain_rate, "rate"),
        )

    def axis_controls(self) -> list[tuple[str, float]]:
        """Per axis ``("stress", Pa)`` or ``("strain_rate", 1/s)``."""
        return self._inner.axis_controls()

    def set_max_strain_rate(self, rate: Quantity) -> None:
        """Largest strain rate [1/s] of stress-controlled axes."""
        self._inner.set_max_strain_rate(quantity("rate", rate, "rate"))

    @property
    def stability_limits(self) -> _core.StabilityLimits:
        """The limits ``run`` checks (every ``check_every`` steps) to stop an unstable run
        with a ``pendular.SimulationError`` naming the step, the particle or pair, the
        quantity and its limit: ``max_step_displacement`` (largest ``|v| dt / R`` in one
        step, default 0.05), ``max_overlap`` (largest ``(R1 + R2 - |l|) / (R1 + R2)``,
        default 0.25), ``max_kinetic_growth`` (kinetic energy growth factor between two
        checks while no axis is driven, default 1e6), ``check_every`` (default 10; 0
        turns the checks off). Set with ``sim.stability_limits =
        pendular.StabilityLimits(max_overlap=0.1)``; the checks only read the state."""
        return self._inner.stability_limits

    @stability_limits.setter
    def stability_limits(self, limits: _core.StabilityLimits) -> None:
        if not isinstance(limits, _core.StabilityLimits):
            raise TypeError("stability_limits: expected a pendular.StabilityLimits")
        self._inner.stability_limits = limits

    # ---- state ----
    def stress(self, part: str = "total") -> F64:
        """Stress (3, 3) [Pa], compression positive: ``"total"`` (the net stress
        ``sigma_cont + sigma_cap``, Eq. 31: what the cell control targets), ``"contact"``
        (Eq. 19) or ``"capillary"`` (``(1/V) sum f_cap l`` over the bridges, Eq. 32, from
        the engine's table forces; ValueError naming ``part`` when no suction is set)."""
        return self._inner.stress(part)

    # ---- capillarity ----
    @keyword_only(2, ("surface_tension", "contact_angle", "rule"))
    def set_suction(
        self,
        suction: Quantity,
        *,
        surface_tension: Quantity | None = None,
        contact_angle: Quantity | None = None,
        rule: str | None = None,
        overlap: str | None = None,
        cache_dir: str | os.PathLike[str] | None = None,
    ) -> None:
        """Impose (or change) a uniform suction ``uc = un - uw`` [Pa] (> 0, drained):
        every bridge carries the attractive force of its Laplace-Young solution along the
        line of centres. Physical arguments take numbers in SI units or strings with a
        unit (``"4 kPa"``, ``"10 deg"``); ``None`` takes the engine's default
        (``pendular._core.DEFAULTS``). surface_tension: gamma [N/m] (default 0.073);
        contact_angle: theta [rad] in [0, pi/2) (default 10 deg, Table 1); rule:
        ``"equilibrium"`` (default: a bridge between every pair with a solution at this
        suction, recomputed on each change) or ``"contact"`` (bridges form at contacts,
        persist while the spheres separate, break beyond the rupture distance; on a
        change, existing bridges that still have a solution are kept and new ones form at
        contacts); overlap: ``"zero"`` (default: bridges of overlapping spheres computed
        at d = 0, as YADE) or ``"geometric"`` (the overlapped geometry, solved exactly at
        every step: about 40 us per contact, i.e. ~0.1 s a step for a 1000-sphere
        packing; meant for analysis and short runs).

        The force pass uses an error-controlled bridge table (force within 5e-4 relative)
        built for this packing's radii and the suction, cached on disk (``cache_dir``,
        default ``$PENDULAR_CACHE_DIR`` or ``~/.cache/pendular``): seconds the first
        time. The neighbour range becomes the largest rupture distance; forces are
        re-evaluated at once. Stress control then acts on the total stress.
        """
        self._inner.set_suction(
            quantity("suction", suction, "pressure"),
            surface_tension=optional("surface_tension", surface_tension, "surface_tension"),
            contact_angle=optional("contact_angle", contact_angle, "angle"),
            rule=rule,
            overlap=overlap,
            cache_dir=None if cache_dir is None else os.fspath(cache_dir),
        )

    def remove_suction(self) -> bool:
        """Remove the capillary law (dry again). Returns whether a suction was set."""
        return self._inner.remove_suction()

    @property
    def capillary_settings(self) -> _core.CapillarySettings | None:
        """The capillary law (a ``pendular._core.CapillarySettings``: ``suction`` [Pa],
        ``surface_tension`` [N/m], ``contact_angle`` [rad], ``rule``, ``overlap``,
        ``max_rupture_distance`` [m] (the neighbour range), the table's measured
        ``table_force_error`` / ``table_volume_error``, and ``n_bridges`` of the last
        force pass); None when dry."""
        return self._inner.capillary_settings

    def capillary_state(self, exact: bool = True) -> CapillaryState:
        """Capillary analysis of the current state (a :class:`pendular.wet.CapillaryState`):
        the bridges the engine carries, re-solved exactly (``exact=False``: with the
        engine's table), microstructure tensors, ``sigma_cap`` (Eq. 25), ``sigma_cap_dem``
        (Eq. 32), liquid and void volumes, saturation, plus ``sigma_cont`` and ``sigma``
        (= sigma_cont + sigma_cap_dem) of the simulation. Raises ValueError when dry."""
        from .wet import CapillaryState

        return CapillaryState.from_core(self._inner.capillary_state(bool(exact)))

    def part_names(self) -> list[str]:
        """Names of the stress parts present."""
        return self._inner.part_names()

    def void_ratio(self) -> float:
        """Void ratio ``V / V_s - 1``."""
        return self._inner.void_ratio()

    def coordination(self) -> float:
        """Coordination number ``2 nc / N`` (all particles)."""
        return self._inner.coordination()

    def fabric(self) -> np.ndarray:
        """Fabric tensor ``(1/nc) sum n n`` over contacts (3, 3)."""
        return self._inner.fabric()

    def unbalanced_force(self) -> float:
        """Mean resultant force on particles over mean interaction force."""
        return self._inner.unbalanced_force()

    def kinetic_energy(self) -> float:
        """Kinetic energy of the fluctuating motion (translation + rotation) [J]."""
        return self._inner.kinetic_energy()

    def packing(self) -> Packing:
        """The current packing (positions wrapped into the cell)."""
        return Packing(self._inner.packing())

    def positions(self) -> np.ndarray:
        """Centres (N, 3) [m], wrapped into the cell."""
        return self._inner.positions()

    def velocities(self) -> np.ndarray:
        """Velocities relative to the cell's affine deformation (N, 3) [m/s]."""
        return self._inner.velocities()

    def set_velocities(self, v: npt.ArrayLike) -> None:
        """Set velocities relative to the affine field (N, 3) [m/s]."""
        self._inner.set_velocities(_float_array("velocities", v, (3,), 2))

    def angular_velocities(self) -> np.ndarray:
        """Angular velocities (N, 3) [rad/s]."""
        return self._inner.angular_velocities()

    def forces(self) -> np.ndarray:
        """Resultant force on each particle (N, 3) [N]."""
        return self._inner.forces()

    def radii(self) -> np.ndarray:
        """Radii (N,) [m]."""
        return self._inner.radii()

    def interactions(self, part: str = "contact", active_only: bool = True) -> _core.Interactions:
        """The pair list of a pair law (a ``pendular._core.Interactions`` of numpy
        arrays): ``i``, ``j`` (particle indices), ``shift`` (n, 3; periodic image of j),
        ``branch`` (n, 3; centre i to centre j) [m], ``gap`` [m], ``force`` (n, 3; on j)
        [N], ``normal_force`` (repulsion positive) [N], ``tangential_force`` (n, 3) [N],
        ``active``."""
        return self._inner.interactions(part, bool(active_only))

    @property
    def step_count(self) -> int:
        """Steps done."""
        return self._inner.step_count

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self._inner.time

    @property
    def dt(self) -> float:
        """Time step [s]."""
        return self._inner.dt

    @property
    def cell(self) -> np.ndarray:
        """Cell edges (3,) [m]."""
        return self._inner.cell

    @property
    def strain_rate(self) -> np.ndarray:
        """Current cell strain rates ``d ln L / dt`` (3,) [1/s]."""
        return self._inner.strain_rate

    @property
    def friction_angle(self) -> float:
        """Contact friction angle [rad]; settable (a number in rad or ``"20 deg"``)."""
        return math.radians(self._inner.friction_deg)

    @friction_angle.setter
    def friction_angle(self, value: Quantity) -> None:
        deg = friction_degrees("friction_angle", value)
        if deg is None:
            raise TypeError("friction_angle: expected an angle, got None")
        self._inner.friction_deg = deg

    @property
    def friction_deg(self) -> float:
        """Contact friction angle [deg] (the ``_deg`` view of ``friction_angle``)."""
        return self._inner.friction_deg

    @friction_deg.setter
    def friction_deg(self, value: float) -> None:
        warn_renamed("setting friction_deg", "friction_angle")
        self._inner.friction_deg = float(value)

    @property
    def damping(self) -> float:
        """Cundall damping coefficient (settable)."""
        return self._inner.damping

    @damping.setter
    def damping(self, value: float) -> None:
        self._inner.damping = float(value)

    @property
    def density_scaling(self) -> float:
        """Density scaling factor (1: off)."""
        return self._inner.density_scaling

    @property
    def threads(self) -> int | None:
        """Worker threads (None: RAYON_NUM_THREADS); settable."""
        return self._inner.threads

    @threads.setter
    def threads(self, value: int | None) -> None:
        self._inner.threads = _threads(value)

    @property
    def material(self) -> Material:
        """The material."""
        return Material._wrap(self._inner.material)

    def __len__(self) -> int:
        return self._inner.n_particles

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save the whole state (versioned binary, atomic write); resuming it is
        bit-identical to an uninterrupted run."""
        self._inner.save(os.fspath(path))

    @classmethod
    def load(cls, path: str | os.PathLike[str], threads: int | None = None) -> Simulation:
        """Load a state saved by ``save``."""
        return cls._wrap(_core.Simulation.load(os.fspath(path), _threads(threads)))

    def copy(self) -> Simulation:
        """An independent copy of the whole state."""
        return self._wrap(self._inner.copy())

    def __repr__(self) -> str:
        ds = f", density_scaling={self.density_scaling}" if self.density_scaling != 1.0 else ""
        return (
            f"Simulation(n={len(self)}, step={self.step_count}, e={self.void_ratio():.4f}, "
            f"p={np.trace(self.stress()) / 3:.4g} Pa{ds})"
        )


def _threads(t: int | None) -> int | None:
    if t is None:
        return None
    if int(t) != t or t < 1:
        raise ValueError(f"threads: is {t}; valid range: integer >= 1 or None")
    return int(t)


def _count(name: str, v: int | None) -> int | None:
    if v is None:
        return None
    if int(v) != v or v < 1:
        raise ValueError(f"{name}: is {v}; valid range: integer >= 1")
    return int(v)


#: The fields of ``IsotropicState`` (what a checkpoint stores of a compression).
ISOTROPIC_STATE_FIELDS = (
    "start_step",
    "working_friction_deg",
    "friction_deg",
    "factor",
    "refinements",
    "unreachable",
    "equilibrium",
    "undo_friction_deg",
    "undo_count",
)


class IsotropicCompression:
    """``Simulation.compress_isotropic`` in pieces that can be checkpointed: the same
    compression (same options and defaults: ``stress`` [Pa], ``compaction_friction_angle``
    [rad] or a string ``"2 deg"``, ``None`` the engine's default; same result to the
    bit), paused every ``max_checks`` checks by ``advance``, with ``state`` (an ``IsotropicState``: step count at the start,
    working and current friction [deg], decrease factor, undo count...) and ``undo``
    (the state before the last friction decrease, a Simulation, or None) to save with
    the simulation. ``IsotropicCompression(sim, ..., state=s, undo=u)`` on the
    simulation saved at that moment continues exactly where it paused.

    >>> pk = Packing.random(n=100, d_min=0.25e-3, d_max=0.30e-3, seed=1)
    >>> sim = Simulation(pk, Material())
    >>> c = IsotropicCompression(sim, 10e3, max_steps=1000)
    >>> c.advance(max_checks=2) is None, sim.step_count
    (True, 400)
    """

    def __init__(
        self,
        sim: Simulation,
        stress: Quantity,
        void_ratio: float | None = None,
        *,
        compaction_friction_angle: Quantity | None = None,
        unbalanced_tol: float | None = None,
        stress_tol: float | None = None,
        friction_factor: float | None = None,
        void_ratio_tol: float | None = None,
        inertial_number: float | None = None,
        check_every: int | None = None,
        max_steps: int | None = None,
        state: _core.IsotropicState | None = None,
        undo: Simulation | None = None,
    ):
        self.sim = sim
        self._c = _core.IsotropicCompression(
            sim._inner,
            quantity("stress", stress, "pressure"),
            optional("void_ratio", void_ratio, "dimensionless"),
            compaction_friction_deg=friction_degrees(
                "compaction_friction_angle", compaction_friction_angle
            ),
            unbalanced_tol=optional("unbalanced_tol", unbalanced_tol, "dimensionless"),
            stress_tol=optional("stress_tol", stress_tol, "dimensionless"),
            friction_factor=optional("friction_factor", friction_factor, "dimensionless"),
            void_ratio_tol=optional("void_ratio_tol", void_ratio_tol, "dimensionless"),
            inertial_number=optional("inertial_number", inertial_number, "dimensionless"),
            check_every=_count("check_every", check_every),
            max_steps=_count("max_steps", max_steps),
            state=state,
            undo=None if undo is None else undo._inner,
        )

    def advance(
        self,
        max_checks: int | None = None,
        callback: ProgressCallback | None = None,
        progress: bool = False,
    ) -> _core.IsotropicReport | None:
        """Go on until the compression ends (its ``pendular._core.IsotropicReport``, as
        ``Simulation.compress_isotropic`` returns it) or ``max_checks`` more checks are
        done (None: paused; save ``sim``, ``state`` and ``undo`` to resume).
        ``callback(info: pendular._core.Progress)`` as in ``compress_isotropic``."""
        cb, close = _compose(callback, progress, None, "compress")
        try:
            return self._c.advance(self.sim._inner, _count("max_checks", max_checks), cb)
        finally:
            close()

    @property
    def state(self) -> _core.IsotropicState:
        """Where the compression stands (see the class docstring)."""
        return self._c.state

    @property
    def undo(self) -> Simulation | None:
        """A copy of the undo snapshot, or None."""
        u = self._c.undo
        return None if u is None else Simulation._wrap(u)

    @staticmethod
    def state_to_dict(state: _core.IsotropicState) -> dict[str, Any]:
        """``state`` as a JSON-able dict (floats round-trip exactly through JSON)."""
        return {k: getattr(state, k) for k in ISOTROPIC_STATE_FIELDS}

    @staticmethod
    def state_from_dict(d: dict[str, Any]) -> _core.IsotropicState:
        """The ``IsotropicState`` of ``state_to_dict``."""
        return _core.IsotropicState(**{k: d[k] for k in ISOTROPIC_STATE_FIELDS})


def _compose(
    callback: ProgressCallback | None, progress: bool, total: float | None, desc: str
) -> tuple[ProgressCallback | None, Callable[[], None]]:
    """Combine a user callback and an optional tqdm bar into one callback."""
    if not progress:
        return callback, lambda: None
    bar = _progress_bar(total, desc)

    def cb(info: _core.Progress) -> bool | None:
        bar.set_postfix(
            e=f"{info.void_ratio:.4f}",
            p=f"{info.mean_stress:.4g} Pa",
            unbalanced=f"{info.unbalanced_force:.2g}",
            friction=f"{math.degrees(info.friction_angle):.2f} deg",
        )
        if info.fraction is not None:
            bar.set(round(100.0 * info.fraction, 1))
        else:
            bar.update(1)
        return None if callback is None else callback(info)

    return cb, bar.close
