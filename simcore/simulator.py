"""A simulator is a state and a step built for one set of effects.

Contract:
- ``KernelSpec`` (frozen, hashable) = the scene's :class:`Effects` + how the
  geometry is closed (periodic wedge or full ring) + whether the energy
  balance is tracked. ``make_kernels(spec)`` (cached) returns a package whose
  jitted functions are specialised for it (see :mod:`simcore.kernels`).
- ``State`` holds the arrays of one packing; arrays of effects that are off
  have length zero (a frictionless scene allocates no springs and no spins).
- ``Simulator(scene, state, kernel_spec)`` advances the state: ``run(n_steps)``
  handles neighbour-list rebuilds, wedge wrapping, the NaN/escape guard (typed
  :class:`Status` codes from the kernel become :class:`SimulationError`), and
  energy bookkeeping. Every ``numerics.reorder_every`` rebuilds (scenes of at least
  ``reorder_min_mobile`` mobile particles) it re-sorts the mobile particles by cell, so
  memory order follows the flow as the shear band mixes it; ``ids`` maps memory slots to
  particle ids, ``snapshot_record`` is in id order and a checkpoint carries ``ids``, so a
  resumed run restores the memory order and stays bitwise.
"""
from __future__ import annotations

import dataclasses
import enum
import functools
import hashlib
import importlib.util
import math
import os
import re
import sys
from pathlib import Path

import numpy as np

import simcore.kernels
from simcore import contact, geometry
from simcore.geometry import GRAVITY_ACCELERATION, rotated_about_z
from simcore.kernels import layout
from simcore.kernels.layout import Buffers, Contacts, Glued, Particles
from simcore.ncio import GLUED_BOTTOM_ROTATING, GLUED_OUTER
from simcore.scene import Effects, Scene
from simcore.spheres import sphere_mass

#: the template package; its copies per spec also depend on these modules, whose jitted laws they inline
TEMPLATE_DIR = Path(simcore.kernels.__file__).parent
TEMPLATE_DEPENDS = (Path(contact.__file__), Path(geometry.__file__))
#: the glued groups that turn with the outer cylinder and the rotating bottom
ROTATING_GROUPS = (GLUED_OUTER, GLUED_BOTTOM_ROTATING)


class Status(enum.IntEnum):
    OK = layout.OK
    NEED_REBUILD = layout.NEED_REBUILD
    NONFINITE = layout.NONFINITE
    ESCAPED = layout.ESCAPED


class SimulationError(RuntimeError):
    """The run became unphysical (NaN, a particle left the cell, ...); the message says where."""

    def __init__(self, message, step=None, particle=None):
        super().__init__(message)
        self.step = step
        self.particle = particle


@dataclasses.dataclass(frozen=True)
class KernelSpec:
    effects: Effects
    periodic: bool = True
    energy: bool = True

    @classmethod
    def for_scene(cls, scene: Scene, energy: bool = True) -> "KernelSpec":
        n_wedges = round(360.0 / scene.geometry.wedge_angle_deg)
        return cls(effects=scene.effects, periodic=n_wedges > 1, energy=energy)

    def constants(self) -> dict:
        e = self.effects
        return {"FRICTION": e.friction, "ROTATION": e.rotation, "NORMAL_DAMPING": e.normal_damping,
                "TANGENTIAL_DAMPING": e.tangential_damping, "GRAVITY": e.gravity, "ROUGH_WALLS": e.rough_walls,
                "ROTATING_WALLS": e.rotating_walls, "PERIODIC": self.periodic, "ENERGY": self.energy}

    @property
    def key(self) -> str:
        return "".join("1" if v else "0" for v in self.constants().values())


def kernel_dir() -> Path:
    """Where specialised kernel modules are written: $RINGSHEAR_KERNEL_DIR, else beside numba's cache."""
    base = os.environ.get("RINGSHEAR_KERNEL_DIR")
    if base:
        return Path(base)
    numba_cache = os.environ.get("NUMBA_CACHE_DIR")
    if numba_cache:
        return Path(numba_cache) / "ringshear_kernels"
    return Path.home() / ".cache" / "ringshear" / "kernels"


def kernel_sources(spec: KernelSpec) -> dict[str, str]:
    """The files of the kernel package for ``spec``: the template's modules, effects.py rewritten."""
    sources = {path.name: path.read_text() for path in sorted(TEMPLATE_DIR.glob("*.py"))}
    effects = sources["effects.py"]
    for name, value in spec.constants().items():
        effects, count = re.subn(rf"^{name} = (True|False)$", f"{name} = {value}", effects, flags=re.M)
        if count != 1:
            raise RuntimeError(f"kernel template {TEMPLATE_DIR / 'effects.py'} has no unique constant {name}")
    sources["effects.py"] = effects
    return sources


@functools.lru_cache(maxsize=None)
def make_kernels(spec: KernelSpec):
    """Package of kernels specialised for ``spec`` (compile-time effect constants).

    A copy of :mod:`simcore.kernels` in ``kernel_dir()``, named after the spec and a digest of its
    files and of the modules whose laws they inline: an edit of any of them is a new package, so
    numba's cache (which checks only each function's own file) never serves stale machine code.
    Also for the all-on spec, for the same reason: the template itself is never run.
    """
    sources = kernel_sources(spec)
    digest = hashlib.sha256()
    for name, text in sorted(sources.items()):
        digest.update(name.encode() + b"\0" + text.encode() + b"\0")
    for path in TEMPLATE_DEPENDS:
        digest.update(path.read_bytes())
    name = f"ringshear_kernels_{spec.key}_{digest.hexdigest()[:12]}"
    folder = kernel_dir() / name
    folder.mkdir(parents=True, exist_ok=True)
    for file_name, text in sources.items():
        path = folder / file_name
        if not path.exists() or path.read_text() != text:
            tmp = path.with_name(path.name + f".{os.getpid()}.tmp")
            tmp.write_text(text)
            os.replace(tmp, path)
    module_spec = importlib.util.spec_from_file_location(name, folder / "__init__.py",
                                                         submodule_search_locations=[str(folder)])
    module = importlib.util.module_from_spec(module_spec)
    sys.modules[name] = module
    module_spec.loader.exec_module(module)
    return module


def aligned_zeros(shape: tuple[int, ...], align: int = 64) -> np.ndarray:
    """Zero float64 array of ``shape`` whose data start on an ``align``-byte boundary (a cache line)."""
    n = int(np.prod(shape))
    raw = np.zeros(n + align // 8, np.float64)
    skip = (-raw.ctypes.data % align) // 8
    return raw[skip: skip + n].reshape(shape)


@dataclasses.dataclass
class State:
    """Arrays of one packing (SI). Mobile particles come first, glued ones after them."""

    pos: np.ndarray
    vel: np.ndarray
    spin: np.ndarray          # (N, 3), or (0, 3) without rotation
    radius: np.ndarray
    mass: np.ndarray
    glued: np.ndarray         # int8 group (simcore.ncio.GLUED_*)
    n_mobile: int
    glued_ref: np.ndarray     # (N_glued, 3) positions of glued particles at t = 0 (plus turns)
    glued_turns: np.ndarray   # (N_glued,) wedge turns applied to the rotating glued particles
    time: float = 0.0

    @classmethod
    def from_particles(cls, pos, radius, density, vel=None, spin=None, glued=None) -> "State":
        """A state from arrays (mobile particles first; ``glued`` groups > 0 must come last)."""
        pos = np.array(pos, dtype=float).reshape(-1, 3)
        n = pos.shape[0]
        radius = np.broadcast_to(np.asarray(radius, dtype=float), (n,)).copy()
        glued = np.zeros(n, np.int8) if glued is None else np.asarray(glued, np.int8)
        n_mobile = int(np.sum(glued == 0))
        if np.any(glued[:n_mobile] != 0):
            raise ValueError("State.from_particles: glued particles must come after all mobile ones")
        mass = sphere_mass(radius, density)
        vel = np.zeros((n, 3)) if vel is None else np.array(vel, dtype=float).reshape(n, 3)
        spin = np.zeros((n, 3)) if spin is None else np.array(spin, dtype=float).reshape(n, 3)
        return cls(pos=pos, vel=vel, spin=spin, radius=radius, mass=mass, glued=glued, n_mobile=n_mobile,
                   glued_ref=pos[n_mobile:].copy(), glued_turns=np.zeros(n - n_mobile, np.int64))

    @property
    def n(self) -> int:
        return self.pos.shape[0]

    @property
    def n_glued(self) -> int:
        return self.n - self.n_mobile


def param_vector(scene: Scene, damp_scale: float = 1.0, dt: float | None = None,
                skin: float | None = None) -> np.ndarray:
    """The kernels' parameter vector (slots of :mod:`simcore.kernels.layout`, SI units) for ``scene``."""
    lay = layout
    mat, geo, shear = scene.material, scene.geometry, scene.shear
    P = np.zeros(lay.N_PARAMS)
    P[lay.K_N], P[lay.GAMMA_N], P[lay.K_T], P[lay.GAMMA_T], P[lay.MU] = (mat.k_n, mat.gamma_n, mat.k_t, mat.gamma_t,
                                                                          mat.mu)
    P[lay.G] = GRAVITY_ACCELERATION
    P[lay.R_I], P[lay.R_S], P[lay.R_O] = geo.R_i, geo.R_s, geo.R_o
    P[lay.OMEGA] = shear.omega_o
    P[lay.THETA] = geo.wedge_angle
    P[lay.DT] = scene.numerics.dt if dt is None else dt
    P[lay.REBUILD_DISP] = 0.4 * (scene.numerics.skin if skin is None else skin) * mat.radius_max
    P[lay.DAMP_SCALE] = damp_scale
    return P


class Simulator:
    """Advances a :class:`State` with the kernels of one :class:`KernelSpec`."""

    def __init__(self, scene: Scene, state: State, spec: KernelSpec | None = None, threads: int | None = None,
                 damp_scale: float = 1.0, dt: float | None = None, omega: float | None = None,
                 skin: float | None = None):
        import numba

        self.scene = scene
        self.state = state
        self.spec = spec or KernelSpec.for_scene(scene)
        self.kernels = make_kernels(self.spec)
        self.threads = threads or scene.numerics.threads
        # the threads that take the kernels' blocks (numba's own count is set to it here)
        self.n_threads = min(self.threads, numba.config.NUMBA_NUM_THREADS)
        numba.set_num_threads(self.n_threads)
        self.P = param_vector(scene, damp_scale, dt, skin)
        if omega is not None:
            self.P[layout.OMEGA] = omega
        self.skin = (scene.numerics.skin if skin is None else skin) * scene.material.radius_max
        n = state.n
        eff = self.spec.effects
        if not eff.rotation:
            state.spin = np.zeros((0, 3))
        elif state.spin.shape[0] != n:
            state.spin = np.zeros((n, 3))
        self.inv_mass = np.zeros(n)
        self.inv_mass[: state.n_mobile] = 1.0 / state.mass[: state.n_mobile]
        self.inv_inertia = np.zeros(n if eff.rotation else 0)
        if eff.rotation:
            self.inv_inertia[: state.n_mobile] = 1.0 / (0.4 * state.mass[: state.n_mobile]
                                                        * state.radius[: state.n_mobile] ** 2)
        rot_groups = ROTATING_GROUPS if eff.rotating_walls else ()
        self.glued_rot = np.isin(state.glued[state.n_mobile:], rot_groups)
        # who is brought back into [0, theta) at a rebuild: the mobile particles and the rotating glued ones
        self.wraps = np.concatenate([np.ones(state.n_mobile, bool), self.glued_rot])
        self.force = np.zeros((n, 3))
        self.torque = np.zeros((n if eff.rotation else 0, 3))
        # per-block force and torque buffers interleaved, one 64-byte row per particle: a contact's
        # updates of its partner's force and torque touch one cache line, not two (layout.N_BLOCKS: the
        # blocks, not the threads, own the buffers, so the numbers do not depend on the thread count)
        rows = aligned_zeros((layout.N_BLOCKS, n, 8 if eff.rotation else 4))
        self.fbuf = rows[:, :, 0:3]
        self.tbuf = rows[:, :, 3:6] if eff.rotation else np.zeros((layout.N_BLOCKS, 0, 3))
        self.acc = np.zeros((layout.N_BLOCKS, layout.N_ACC))
        self.counter = np.zeros(layout.N_COUNTER, np.int64)
        self.part = np.zeros((layout.N_BLOCKS, layout.N_PART))
        self.energy = np.zeros(2)  # dissipated, wall work (J) since the start of this simulator
        self.start = np.zeros(n + 1, np.int64)
        self.nbr = np.zeros(0, np.int64)
        self.shift = np.zeros(0, np.int8)
        self.spring = np.zeros((0, 3))
        self.wall_spring = np.zeros((state.n_mobile if eff.friction else 0, 3, 3))
        self.pos_built = state.pos.copy()
        # memory slot -> particle id: rebuild() re-sorts the mobile particles by cell every
        # numerics.reorder_every rebuilds (scenes of >= reorder_min_mobile), the outputs are written in id order
        self.ids = np.arange(n, dtype=np.int64)
        self.step_count = 0
        # time = time_origin + step_count * dt, one multiplication: not a sum of steps, whose rounding
        # would depend on how the run was split into calls
        self.time_origin = float(state.time)
        self.rebuilds = 0
        self.rebuild()
        self._initial_forces()

    # --- neighbour list ---------------------------------------------------------
    def _wrap(self) -> np.ndarray:
        """Bring every particle's azimuth into [0, theta); returns the turns applied per particle."""
        state = self.state
        turns = np.zeros(state.n, np.int64)
        if not self.spec.periodic or state.n == 0:
            return turns
        theta = self.scene.geometry.wedge_angle
        x, y = state.pos[:, 0], state.pos[:, 1]
        # only particles not clearly inside the wedge (1e-12 m from its faces) need their azimuth
        outside = np.nonzero((y <= 1e-12) | (x * math.sin(theta) - y * math.cos(theta) <= 1e-12))[0] \
            if theta < np.pi else np.arange(state.n)
        phi = np.mod(np.arctan2(y[outside], x[outside]), 2 * np.pi)
        n_wedges = round(2 * np.pi / theta)
        k = np.floor(phi / theta).astype(np.int64)
        k = np.where(k > n_wedges // 2, k - n_wedges, k)
        k[~self.wraps[outside]] = 0
        moved = outside[k != 0]
        if moved.size == 0:
            return turns
        turns[moved] = k[k != 0]
        ang = -turns[moved] * theta
        vectors = [state.pos, state.vel, self.force]
        if self.spec.effects.rotation:
            vectors += [state.spin, self.torque]
        for a in vectors:
            a[moved] = rotated_about_z(a[moved], ang)
        if self.spec.effects.friction:
            mob = moved < state.n_mobile
            if mob.any():
                for w in range(3):
                    self.wall_spring[moved[mob], w] = rotated_about_z(self.wall_spring[moved[mob], w], ang[mob])
        glued_moved = moved[moved >= state.n_mobile] - state.n_mobile
        state.glued_turns[glued_moved] += turns[moved[moved >= state.n_mobile]]
        return turns

    def reorder_due(self) -> bool:
        """Whether this rebuild re-sorts the mobile particles by cell (numerics.reorder_every,
        reorder_min_mobile; never the first build: the packing is written sorted)."""
        num = self.scene.numerics
        return (num.reorder_every > 0 and self.state.n_mobile >= max(num.reorder_min_mobile, 2)
                and self.rebuilds > 0 and self.rebuilds % num.reorder_every == 0)

    def _reorder(self, turns: np.ndarray) -> np.ndarray:
        """Sort the mobile particles by cell (simcore.neighbours.spatial_order, cells of one largest
        diameter): every per-particle array, the old neighbour list (renamed, simcore.neighbours.remap_half_list)
        and ``turns`` follow; the glued particles keep their slots. Returns the permuted turns."""
        from simcore.neighbours import remap_half_list, spatial_order

        state, nm = self.state, self.state.n_mobile
        order = spatial_order(state.pos[:nm], 2.0 * self.scene.material.radius_max)
        perm = np.concatenate([order, np.arange(nm, state.n)])   # new slot k holds old slot perm[k]
        inv = np.empty_like(perm)
        inv[perm] = np.arange(state.n)
        self._permute_fixed(perm)
        state.pos, state.vel, self.force = state.pos[perm], state.vel[perm], self.force[perm]
        if state.spin.shape[0] == state.n:
            state.spin = state.spin[perm]
        if self.torque.shape[0] == state.n:
            self.torque = self.torque[perm]
        if self.wall_spring.shape[0] == nm:
            self.wall_spring = self.wall_spring[order]
        if self.spec.effects.friction:   # the old list only carries springs into the new one
            self.start, self.nbr, self.shift, self.spring = remap_half_list(
                self.start, self.nbr, self.shift, self.spring, inv, self.scene.geometry.wedge_angle)
        return turns[perm]

    def _permute_fixed(self, perm: np.ndarray) -> None:
        """Slot k takes what slot perm[k] held, for the arrays that do not change in a step (radius, mass,
        group, inverse mass and inertia) and the slot -> id map; the reordering and a restore share it."""
        state = self.state
        state.radius, state.mass, state.glued = state.radius[perm], state.mass[perm], state.glued[perm]
        self.inv_mass = self.inv_mass[perm]
        if self.inv_inertia.shape[0] == state.n:
            self.inv_inertia = self.inv_inertia[perm]
        self.ids = self.ids[perm]

    def rebuild(self) -> None:
        from simcore.neighbours import build_verlet, transfer_history

        turns = self._wrap()
        if self.reorder_due():
            turns = self._reorder(turns)
        state = self.state
        start, nbr, shift = build_verlet(state.pos, state.radius, state.n_mobile, self.skin,
                                         self.scene.geometry.wedge_angle, self.spec.periodic)
        if self.spec.effects.friction:
            self.spring = transfer_history(self.start, self.nbr, self.shift, self.spring, start, nbr, shift, turns,
                                           self.scene.geometry.wedge_angle)
        self.start, self.nbr, self.shift = start, nbr, shift
        self.pos_built = state.pos.copy()
        self.blocks = self._blocks()
        self.rebuilds += 1

    def _blocks(self) -> np.ndarray:
        """The N_BLOCKS work blocks of particles, of equal work (list entries + wall checks); sets the blocks that
        add into each group of force-buffer rows (``group_blocks``, ``group_count``: the groups of a block's
        owners and of their partners)."""
        n = self.state.n
        work = np.diff(self.start) + 2
        work[self.state.n_mobile:] = 0
        cum = np.concatenate(([0], np.cumsum(work)))
        targets = np.linspace(0, cum[-1], layout.N_BLOCKS + 1)
        blocks = np.searchsorted(cum, targets).astype(np.int64)
        blocks[0], blocks[-1] = 0, n
        blocks = np.maximum.accumulate(blocks)
        shift = layout.ROW_GROUP_SHIFT
        touched = np.zeros(((n >> shift) + 1, layout.N_BLOCKS), bool)
        for b in range(layout.N_BLOCKS):
            lo, hi = blocks[b], blocks[b + 1]
            if hi > lo:
                touched[lo >> shift:((hi - 1) >> shift) + 1, b] = True
            touched[self.nbr[self.start[lo]:self.start[hi]] >> shift, b] = True
        # each group's blocks in ascending order first (a stable sort of "not touched"), then their count
        self.group_blocks = np.argsort(~touched, axis=1, kind="stable").astype(np.int8)
        self.group_count = touched.sum(axis=1).astype(np.int8)
        return blocks

    # --- stepping -------------------------------------------------------------------
    # the kernels' records (simcore.kernels.layout), made afresh per call: rebuilds, wrapping and restores
    # replace the arrays they hold
    def particles(self) -> Particles:
        state = self.state
        return Particles(state.pos, state.vel, state.spin, self.force, self.torque, state.radius, self.inv_mass,
                         self.inv_inertia, state.n_mobile)

    def glued(self) -> Glued:
        return Glued(self.state.glued_ref, self.glued_rot, self.state.glued_turns)

    def contacts(self) -> Contacts:
        return Contacts(self.start, self.nbr, self.shift, self.spring, self.wall_spring, self.pos_built, self.blocks)

    def buffers(self) -> Buffers:
        return Buffers(self.fbuf, self.tbuf, self.group_blocks, self.group_count, self.acc, self.counter,
                       self.part,
                       self.n_threads)

    def compute_forces(self, P: np.ndarray) -> None:
        """The forces at the current positions into the thread buffers (see simcore.kernels.forces)."""
        state = self.state
        self.kernels.compute_forces(state.pos, state.vel, state.spin, state.radius, state.n_mobile, self.contacts(),
                                    self.buffers(), P)

    def _initial_forces(self) -> None:
        P0 = self.P.copy()
        P0[layout.DT] = 0.0  # springs do not grow, nothing is dissipated
        if self.state.n_glued and self.spec.effects.rough_walls:
            self.kernels.place_glued(self.particles(), self.glued(), self.pos_built, self.P, self.state.time)
        self.compute_forces(P0)
        self.kernels.reduce_and_kick(self.particles(), self.buffers(), P0, 0.0)

    def run(self, n_steps: int) -> None:
        """Advance exactly ``n_steps`` time steps (rebuilding the neighbour list when needed)."""
        done = 0
        dt = self.P[layout.DT]
        while done < n_steps:
            status, steps, particle = self.kernels.advance(
                self.particles(), self.glued(), self.contacts(), self.buffers(), self.energy, self.P,
                self.time_origin, self.step_count, n_steps - done, 50)
            done += steps
            self.step_count += steps
            self.state.time = self.time_origin + self.step_count * dt
            if status == Status.NEED_REBUILD:
                self.rebuild()
            elif status != Status.OK:
                self._fail(Status(status), particle)

    def _fail(self, status: Status, particle: int) -> None:
        """Raise SimulationError for the kernel's ``status`` at memory slot ``particle``, naming the particle
        by its id (the slot changes when the memory is reordered)."""
        state = self.state
        if particle < 0:
            bad = np.nonzero(~np.isfinite(state.pos).all(axis=1) | ~np.isfinite(state.vel).all(axis=1))[0]
            particle = int(bad[0]) if bad.size else -1
        where = ""
        if particle >= 0:
            x = state.pos[particle]
            where = (f" particle id {int(self.ids[particle])} (memory slot {particle}, radius "
                     f"{state.radius[particle]:.4g} m) at x = {x.tolist()} m, "
                     f"v = {state.vel[particle].tolist()} m s-1")
        what = {Status.NONFINITE: "a non-finite position or velocity (NaN/inf)",
                Status.ESCAPED: "a particle outside the cell"}.get(status, status.name)
        raise SimulationError(f"simulation stopped at step {self.step_count} (t = {state.time:.6g} s): {what};{where}. "
                              "Usually the time step is too large for the stiffness, or overlaps were huge.",
                              step=self.step_count, particle=int(self.ids[particle]) if particle >= 0 else particle)

    # --- measurements -----------------------------------------------------------------
    def contact_state(self) -> tuple[float, float, int]:
        """(elastic energy J, largest overlap m, number of contacts) now: one pass over the contacts."""
        state = self.state
        e_el, ov_max, n_c = self.kernels.contact_state(state.pos, state.radius, state.n_mobile, self.contacts(), self.P)
        return float(e_el), float(ov_max), int(n_c)

    def elastic_energy(self) -> float:
        """Elastic energy of the contacts now, J (one pass over the contacts: ``contact_state``)."""
        return self.contact_state()[0]

    def overlap_max(self) -> float:
        """Largest overlap now, m (one pass over the contacts: ``contact_state``)."""
        return self.contact_state()[1]

    def n_contacts(self) -> int:
        """Number of contacts now (one pass over the contacts: ``contact_state``)."""
        return self.contact_state()[2]

    def kinetic_potential(self) -> tuple[float, float]:
        """(kinetic, potential energy) of the mobile particles, J: a fixed-order sum (same state, same bits)."""
        state = self.state
        ke, pe = self.kernels.kinetic_potential(state.vel, state.spin, state.pos, state.mass, state.radius,
                                                state.n_mobile, self.P)
        return float(ke), float(pe)

    def energy_record(self) -> dict:
        ke, pe = self.kinetic_potential()
        e_el, _, n_c = self.contact_state()
        return {"energy_time": self.state.time, "kinetic_energy": ke, "potential_energy": pe,
                "elastic_energy": e_el, "wall_work": float(self.energy[1]),
                "dissipated_energy": float(self.energy[0]), "n_contacts": n_c}

    def snapshot_record(self) -> dict:
        """Per-particle state and contact reductions for one snapshot (see simcore.ncio)."""
        state = self.state
        n = state.n
        cp = np.zeros(n, np.int16)
        cw = np.zeros(n, np.int16)
        fabric = np.zeros((n, 6))
        mom_n = np.zeros((n, 6))
        mom_f = np.zeros((n if self.spec.effects.friction else 0, 9))
        self.kernels.measure(state.pos, state.radius, state.n_mobile, self.contacts(), self.P, cp, cw, fabric, mom_n,
                             mom_f)
        rec = {"time": state.time, "position": self.in_id_order(state.pos), "velocity": self.in_id_order(state.vel),
               "contacts_particle": self.in_id_order(cp), "contacts_wall": self.in_id_order(cw),
               "fabric": self.in_id_order(fabric), "stress_moment_normal": self.in_id_order(mom_n),
               "overlap_max": self.overlap_max()}
        if self.spec.effects.rotation:
            rec["spin"] = self.in_id_order(state.spin)
        if self.spec.effects.friction:
            rec["stress_moment"] = self.in_id_order(mom_f)
        return rec

    def in_id_order(self, a: np.ndarray) -> np.ndarray:
        """A copy of per-particle array ``a`` (memory order) with row k the particle of id k."""
        out = np.empty_like(a)
        out[self.ids] = a
        return out

    # --- checkpoints ----------------------------------------------------------------------
    def checkpoint_arrays(self) -> dict:
        state = self.state
        return {"pos": state.pos, "vel": state.vel, "spin": state.spin, "radius": state.radius, "mass": state.mass,
                "glued": state.glued, "n_mobile": np.array(state.n_mobile), "glued_ref": state.glued_ref,
                "glued_turns": state.glued_turns, "time": np.array(state.time), "force": self.force,
                "torque": self.torque, "energy": self.energy, "start": self.start, "nbr": self.nbr,
                "shift": self.shift, "spring": self.spring, "wall_spring": self.wall_spring,
                "pos_built": self.pos_built, "step_count": np.array(self.step_count),
                "time_origin": np.array(self.time_origin),
                "rebuilds": np.array(self.rebuilds), "ids": self.ids}

    def restore(self, arrays: dict) -> None:
        """Continue from ``checkpoint_arrays`` on a Simulator made from the same packing (id order): the
        memory order of the checkpoint is restored with its ``ids``, so a resumed run is bitwise the same."""
        state = self.state
        if "ids" in arrays:
            ids = np.array(arrays["ids"], dtype=np.int64)
            back = np.empty_like(ids)
            back[self.ids] = np.arange(state.n)        # particle id -> its slot now
            self._permute_fixed(back[ids])             # the checkpoint's slot k holds the particle of id ids[k]
        for name in ("pos", "vel", "spin", "glued_ref", "glued_turns"):
            setattr(state, name, np.array(arrays[name]))
        state.time = float(arrays["time"])
        self.force, self.torque, self.energy = (np.array(arrays[k]) for k in ("force", "torque", "energy"))
        self.start, self.nbr, self.shift = (np.array(arrays[k]) for k in ("start", "nbr", "shift"))
        self.spring, self.wall_spring = np.array(arrays["spring"]), np.array(arrays["wall_spring"])
        self.pos_built = np.array(arrays["pos_built"])
        self.step_count = int(arrays["step_count"])
        self.time_origin = float(arrays["time_origin"])
        self.rebuilds = int(arrays["rebuilds"])
        self.blocks = self._blocks()

