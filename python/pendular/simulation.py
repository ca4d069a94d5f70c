"""The DEM simulation: spheres in a deformable, stress-controlled periodic cell."""

from __future__ import annotations

import os
from collections.abc import Callable

import numpy as np

from . import _core
from .material import Material
from .packing import Packing, _float_array

ProgressCallback = Callable[[dict], "bool | None"]


def _progress_bar(total: float | None, desc: str):
    from .progress import Progress

    return Progress(total, desc, unit="%" if total else "checks")


class Simulation:
    """A DEM simulation (linear contact with Coulomb friction, Cundall damping,
    leapfrog time stepping; capillary bridges once ``set_suction`` is called) of a packing in a periodic cell whose axes are each stress- or
    strain-rate-controlled. SI units everywhere, compression positive.

    Engine options (keyword-only): ``damping`` (Cundall local damping, [0, 1), default
    0.2), ``dt_safety`` (dt = dt_safety * sqrt(m_min / kn_max), (0, 1], default 0.3),
    ``dt`` [s] (overrides), ``density_scaling`` (>= 1, 1 = off; reported in ``repr``),
    ``skin`` [m] (Verlet skin, default 0.1 mean diameter), ``search_gap`` [m] and
    ``search_fraction`` (extra neighbour range beyond contact, as a gap or a fraction of
    R1+R2), ``threads`` (default: ``RAYON_NUM_THREADS``; results do not depend on it;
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
        damping: float = 0.2,
        dt_safety: float = 0.3,
        dt: float | None = None,
        density_scaling: float = 1.0,
        skin: float | None = None,
        search_gap: float = 0.0,
        search_fraction: float = 0.0,
        threads: int | None = None,
    ):
        if not isinstance(packing, Packing):
            raise TypeError("packing: expected a pendular.Packing")
        if not isinstance(material, Material):
            raise TypeError("material: expected a pendular.Material")
        self._inner = _core.Simulation(
            packing._inner,
            material._inner,
            damping=float(damping),
            dt_safety=float(dt_safety),
            dt=None if dt is None else float(dt),
            density_scaling=float(density_scaling),
            skin=None if skin is None else float(skin),
            search_gap=float(search_gap),
            search_fraction=float(search_fraction),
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

    def compress_isotropic(
        self,
        stress: float,
        void_ratio: float | None = None,
        *,
        compaction_friction_deg: float | None = None,
        unbalanced_tol: float = 0.01,
        stress_tol: float = 0.005,
        friction_factor: float = 0.9,
        void_ratio_tol: float = 0.002,
        inertial_number: float = 0.01,
        check_every: int = 200,
        max_steps: int = 3_000_000,
        callback: ProgressCallback | None = None,
        progress: bool = False,
    ) -> dict:
        """Isotropic compression to ``stress`` [Pa] on every axis, ending in static
        equilibrium (unbalanced force ratio < ``unbalanced_tol``, each normal stress within
        ``stress_tol`` of the target). With ``void_ratio`` (and no
        ``compaction_friction_deg``), friction is multiplied (in tan) by
        ``friction_factor`` each time the packing settles while still looser than the
        target, then the working friction is restored. A decrease that settles denser
        than ``void_ratio - void_ratio_tol`` is undone (the state before it restored) and
        retried with a smaller one (up to 4 times); the void ratio then usually ends within
        ``void_ratio_tol`` below the target (a packing that keeps collapsing at unchanged
        friction can still end denser: the report gives the void ratio reached). Compaction strain rate
        bounded by the inertial number ``inertial_number``.

        ``callback(info: dict)`` is called every ``check_every`` steps (``False`` stops);
        ``progress=True`` shows a progress bar (a line every few per cent in a log).
        Never more than ``max_steps`` steps. Returns a dict: ``steps``, ``void_ratio``,
        ``coordination``, ``stress_Pa`` (3, 3), ``unbalanced_force``,
        ``compaction_friction_deg``, ``converged`` (equilibrium reached, at the target void
        ratio when one is given), ``interrupted``, ``stop_reason`` (why it stopped: the
        target, ``max_steps``, a target void ratio out of reach even frictionless, or the
        callback), ``density_scaling`` (1: off).
        """
        cb, close = _compose(callback, progress, None, "compress")
        try:
            return self._inner.compress_isotropic(
                float(stress),
                None if void_ratio is None else float(void_ratio),
                None if compaction_friction_deg is None else float(compaction_friction_deg),
                float(unbalanced_tol),
                float(stress_tol),
                float(friction_factor),
                float(void_ratio_tol),
                float(inertial_number),
                _count("check_every", check_every),
                _count("max_steps", max_steps),
                cb,
            )
        finally:
            close()

    def triaxial(
        self,
        axial_strain: float = 0.45,
        lateral_stress: float = 10e3,
        *,
        strain_rate: float | None = None,
        inertial_number: float = 1e-3,
        record_every: int | None = None,
        callback: ProgressCallback | None = None,
        progress: bool = False,
    ) -> dict:
        """Triaxial compression along y (strain rate imposed) with x and z held at
        ``lateral_stress`` [Pa], to the axial strain ``1 - Ly/Ly0`` = ``axial_strain``.
        Default rate: ``I / (d_mean sqrt(rho / lateral_stress))`` with inertial number
        ``I = 1e-3`` (quasi-static). Records every ``record_every`` steps (default: about
        200 records); ``callback(info)`` is called at each record.

        Returns a dict of numpy arrays: ``step``, ``time_s``, ``axial_strain``,
        ``volumetric_strain`` (``1 - V/V0``), ``stress_Pa`` (n, 3, 3; total),
        ``contact_stress_Pa`` (n, 3, 3), ``void_ratio``, ``coordination``, ``fabric``
        (n, 3, 3), ``unbalanced_force``, ``cell_m`` (n, 3); and ``strain_rate_per_s``,
        ``interrupted``, ``density_scaling`` (1: off).
        """
        cb, close = _compose(callback, progress, 100.0, "triaxial")
        try:
            return self._inner.triaxial(
                float(axial_strain),
                float(lateral_stress),
                None if strain_rate is None else float(strain_rate),
                float(inertial_number),
                None if record_every is None else _count("record_every", record_every),
                cb,
            )
        finally:
            close()

    def set_axis_control(
        self, axis: int, *, stress: float | None = None, strain_rate: float | None = None
    ) -> None:
        """Control axis 0, 1 or 2 (x, y, z) by a target stress [Pa] or a strain rate
        ``d ln L / dt`` [1/s] (negative compresses)."""
        self._inner.set_axis_control(int(axis), stress=stress, strain_rate=strain_rate)

    def axis_controls(self) -> list[tuple[str, float]]:
        """Per axis ``("stress", Pa)`` or ``("strain_rate", 1/s)``."""
        return self._inner.axis_controls()

    def set_max_strain_rate(self, rate: float) -> None:
        """Largest strain rate [1/s] of stress-controlled axes."""
        self._inner.set_max_strain_rate(float(rate))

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
    def stress(self, part: str = "total") -> np.ndarray:
        """Stress (3, 3) [Pa], compression positive: ``"total"`` (the net stress
        ``sigma_cont + sigma_cap``, Eq. 31: what the cell control targets), ``"contact"``
        (Eq. 19) or ``"capillary"`` (``(1/V) sum f_cap l`` over the bridges, Eq. 32, from
        the engine's table forces; ValueError naming ``part`` when no suction is set)."""
        return self._inner.stress(part)

    # ---- capillarity ----
    def set_suction(
        self,
        suction: float,
        surface_tension: float = 0.073,
        contact_angle: float = 0.0,
        rule: str = "equilibrium",
        *,
        overlap: str = "zero",
        cache_dir: str | os.PathLike | None = None,
    ) -> None:
        """Impose (or change) a uniform suction ``uc = un - uw`` [Pa] (> 0, drained):
        every bridge carries the attractive force of its Laplace-Young solution along the
        line of centres. surface_tension: gamma [N/m]; contact_angle: theta [rad] in
        [0, pi/2); rule: ``"equilibrium"`` (a bridge between every pair with a solution at
        this suction, recomputed on each change) or ``"contact"`` (bridges form at
        contacts, persist while the spheres separate, break beyond the rupture distance;
        on a change, existing bridges that still have a solution are kept and new ones
        form at contacts); overlap: ``"zero"`` (bridges of overlapping spheres computed at
        d = 0, as YADE; default) or ``"geometric"`` (the overlapped geometry, solved
        exactly at every step: about 40 us per contact, i.e. ~0.1 s a step for a
        1000-sphere packing; meant for analysis and short runs).

        The force pass uses an error-controlled bridge table (force within 5e-4 relative)
        built for this packing's radii and the suction, cached on disk (``cache_dir``,
        default ``$PENDULAR_CACHE_DIR`` or ``~/.cache/pendular``): seconds the first
        time. The neighbour range becomes the largest rupture distance; forces are
        re-evaluated at once. Stress control then acts on the total stress.
        """
        from .wet import _settings

        s = _settings(suction, surface_tension, contact_angle, rule, overlap)
        _core.sim_set_suction(self._inner, *s, None if cache_dir is None else os.fspath(cache_dir))

    def remove_suction(self) -> bool:
        """Remove the capillary law (dry again). Returns whether a suction was set."""
        return _core.sim_remove_suction(self._inner)

    @property
    def capillary_settings(self) -> dict | None:
        """``suction`` [Pa], ``surface_tension`` [N/m], ``contact_angle`` [rad], ``rule``,
        ``overlap``, ``max_rupture_distance`` [m] (the neighbour range), the table's
        measured ``table_force_error`` / ``table_volume_error``, and ``n_bridges`` of the
        last force pass; None when dry."""
        return _core.sim_capillary_settings(self._inner)

    def capillary_state(self, exact: bool = True):
        """Capillary analysis of the current state (a :class:`pendular.wet.CapillaryState`):
        the bridges the engine carries, re-solved exactly (``exact=False``: with the
        engine's table), microstructure tensors, ``sigma_cap`` (Eq. 25), ``sigma_cap_dem``
        (Eq. 32), liquid and void volumes, saturation, plus ``sigma_cont`` and ``sigma``
        (= sigma_cont + sigma_cap_dem) of the simulation. Raises ValueError when dry."""
        from .wet import CapillaryState

        return CapillaryState(_core.sim_capillary_state(self._inner, bool(exact)))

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

    def set_velocities(self, v) -> None:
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

    def interactions(self, part: str = "contact", active_only: bool = True) -> dict:
        """The pair list as numpy arrays: ``i``, ``j`` (particle indices), ``shift``
        (n, 3; periodic image of j), ``branch_m`` (n, 3; centre i to centre j),
        ``gap_m``, ``force_N`` (n, 3; on j), ``normal_force_N`` (repulsion positive),
        ``tangential_force_N`` (n, 3), ``active``."""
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
    def friction_deg(self) -> float:
        """Contact friction angle [deg] (settable)."""
        return self._inner.friction_deg

    @friction_deg.setter
    def friction_deg(self, value: float) -> None:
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

    def save(self, path: str | os.PathLike) -> None:
        """Save the whole state (versioned binary, atomic write); resuming it is
        bit-identical to an uninterrupted run."""
        self._inner.save(os.fspath(path))

    @classmethod
    def load(cls, path: str | os.PathLike, threads: int | None = None) -> Simulation:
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


def _threads(t):
    if t is None:
        return None
    if int(t) != t or t < 1:
        raise ValueError(f"threads: is {t}; valid range: integer >= 1 or None")
    return int(t)


def _count(name: str, v) -> int:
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
    compression (same options, same result to the bit), paused every ``max_checks``
    checks by ``advance``, with ``state`` (an ``IsotropicState``: step count at the start,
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
        stress: float,
        void_ratio: float | None = None,
        *,
        compaction_friction_deg: float | None = None,
        unbalanced_tol: float = 0.01,
        stress_tol: float = 0.005,
        friction_factor: float = 0.9,
        void_ratio_tol: float = 0.002,
        inertial_number: float = 0.01,
        check_every: int = 200,
        max_steps: int = 3_000_000,
        state: _core.IsotropicState | None = None,
        undo: Simulation | None = None,
    ):
        self.sim = sim
        self._c = _core.IsotropicCompression(
            sim._inner,
            float(stress),
            None if void_ratio is None else float(void_ratio),
            None if compaction_friction_deg is None else float(compaction_friction_deg),
            float(unbalanced_tol),
            float(stress_tol),
            float(friction_factor),
            float(void_ratio_tol),
            float(inertial_number),
            _count("check_every", check_every),
            _count("max_steps", max_steps),
            state=state,
            undo=None if undo is None else undo._inner,
        )

    def advance(
        self,
        max_checks: int | None = None,
        callback: ProgressCallback | None = None,
        progress: bool = False,
    ) -> dict | None:
        """Go on until the compression ends (its report: the dict of
        ``Simulation.compress_isotropic``) or ``max_checks`` more checks are done
        (None: paused; save ``sim``, ``state`` and ``undo`` to resume)."""
        cb, close = _compose(callback, progress, None, "compress")
        try:
            return self._c.advance(
                self.sim._inner,
                None if max_checks is None else _count("max_checks", max_checks),
                cb,
            )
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
    def state_to_dict(state: _core.IsotropicState) -> dict:
        """``state`` as a JSON-able dict (floats round-trip exactly through JSON)."""
        return {k: getattr(state, k) for k in ISOTROPIC_STATE_FIELDS}

    @staticmethod
    def state_from_dict(d: dict) -> _core.IsotropicState:
        """The ``IsotropicState`` of ``state_to_dict``."""
        return _core.IsotropicState(**{k: d[k] for k in ISOTROPIC_STATE_FIELDS})


def _compose(callback, progress: bool, total, desc):
    """Combine a user callback and an optional tqdm bar into one callback."""
    if not progress:
        return callback, lambda: None
    bar = _progress_bar(total, desc)

    def cb(info: dict):
        bar.set_postfix(
            e=f"{info['void_ratio']:.4f}",
            p=f"{info['mean_stress_Pa']:.4g} Pa",
            unbalanced=f"{info['unbalanced_force']:.2g}",
            friction=f"{info['friction_deg']:.2f} deg",
        )
        if "fraction" in info:
            bar.set(round(100.0 * info["fraction"], 1))
        else:
            bar.update(1)
        return None if callback is None else callback(info)

    return cb, bar.close
