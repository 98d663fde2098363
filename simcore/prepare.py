"""Packing preparation: glued wall particles, insertion without overlaps, settling under gravity.

Contract: ``prepare_packing(scene, out_path)`` writes a ``ringshear.packing``
NetCDF file (one record at t = 0; see ``simcore.ncio``) and returns its path.
Same scene (same seed) -> same packing.

1. Rough walls (effect ``rough_walls``): random sequential placement of glued
   particles with centres on each wall surface (inner cylinder, outer cylinder,
   bottom r < R_s, bottom r > R_s), no two overlapping, until the areal
   coverage ``filling.wall_coverage`` (sum of pi a^2 over wall area) is
   reached; the cylinders are covered up to 1.3 H + 2 a_max. Groups on the
   rotating parts move rigidly with them during shearing.
2. Mobile particles: N from ``filling.n_mobile``, or from the target H as
   N = packing_fraction_guess * V_wedge(H) / <V_particle>. They are put on a
   loose cubic lattice (spacing insertion_layers_gap * 2 a_max) inside the
   wedge, in random order with random radii and small random velocities.
3. Settling with the walls at rest, damping x damping_factor, time step
   dt_factor * dt and a wider Verlet skin (particles fall fast), until the
   kinetic energy is below ke_ratio * elastic energy (checked every 0.01 s
   after 0.05 s) or max_time is reached.
4. H is measured as the height where the volume-fraction profile nu(z)
   (exact sphere-slab volumes, slabs of a_min, over the whole annulus)
   first drops below half of its bulk value (median of nu over 0.25 H..0.75 H).
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from simcore import ncio
from simcore.geometry import wedge_volume
from simcore.neighbours import spatial_order
from simcore.scene import Scene, steps_for
from simcore.simulator import Simulator, State
from simcore.spheres import mean_sphere_volume, sphere_mass


def mobile_count(scene: Scene) -> int:
    f, g, m = scene.filling, scene.geometry, scene.material
    if f.n_mobile is not None:
        return int(f.n_mobile)
    vol = wedge_volume(g.R_i, g.R_o, f.fill_height, g.wedge_angle)
    return int(round(f.packing_fraction_guess * vol / mean_sphere_volume(m.radius_min, m.radius_max)))


def _radii(rng, n, scene):
    m = scene.material
    return rng.uniform(m.radius_min, m.radius_max, n) if m.radius_max > m.radius_min else np.full(n, m.radius_min)


def _rsa_surface(rng, sample, area, coverage, scene, max_tries_factor=30):
    """Random sequential placement on a surface: sample(n) -> candidate points (n, 3)."""
    m = scene.material
    mean_a2 = (m.radius_max**3 - m.radius_min**3) / (3 * (m.radius_max - m.radius_min)) \
        if m.radius_max > m.radius_min else m.radius_min**2
    target = int(coverage * area / (math.pi * mean_a2))
    if target == 0:
        return np.zeros((0, 3)), np.zeros(0)
    cell = 2.0 * m.radius_max
    grid: dict = {}
    pts, rad = [], []
    theta = scene.geometry.wedge_angle
    periodic = round(2 * math.pi / theta) > 1
    c, s = math.cos(theta), math.sin(theta)
    tries = 0
    while len(pts) < target and tries < max_tries_factor * target:
        batch = sample(256)
        radii = _radii(rng, 256, scene)
        for p, a in zip(batch, radii, strict=True):
            tries += 1
            images = [p]
            if periodic:
                images += [np.array([c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]),
                           np.array([c * p[0] + s * p[1], -s * p[0] + c * p[1], p[2]])]
            ok = True
            for q in images:
                key = tuple((q // cell).astype(int))
                for dx in (-1, 0, 1):
                    for dy in (-1, 0, 1):
                        for dz in (-1, 0, 1):
                            for k in grid.get((key[0] + dx, key[1] + dy, key[2] + dz), ()):
                                if np.sum((pts[k] - q) ** 2) < (rad[k] + a) ** 2:
                                    ok = False
                                    break
                            if not ok:
                                break
                        if not ok:
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                grid.setdefault(tuple((p // cell).astype(int)), []).append(len(pts))
                pts.append(p)
                rad.append(a)
                if len(pts) >= target:
                    break
    return np.array(pts).reshape(-1, 3), np.array(rad)


def glued_wall_top(scene: Scene, height: float) -> float:
    """Height up to which the cylinder walls are covered with glued particles, m: 1.3 H + 2 a_max."""
    return 1.3 * height + 2 * scene.material.radius_max


def glued_particles(scene: Scene, rng, height: float):
    """Glued wall particles: positions (n, 3), radii (n,), groups (n,) (see module docstring)."""
    g = scene.geometry
    theta = g.wedge_angle
    cov = scene.filling.wall_coverage
    out_p, out_a, out_g = [], [], []
    z_top = glued_wall_top(scene, height)

    def cylinder(R):
        def sample(n):
            phi = rng.uniform(0, theta, n)
            z = rng.uniform(0, z_top, n)
            return np.stack([R * np.cos(phi), R * np.sin(phi), z], axis=1)
        return sample

    def annulus(r0, r1):
        def sample(n):
            phi = rng.uniform(0, theta, n)
            r = np.sqrt(rng.uniform(r0**2, r1**2, n))
            return np.stack([r * np.cos(phi), r * np.sin(phi), np.zeros(n)], axis=1)
        return sample

    parts = [(cylinder(g.R_i), theta * g.R_i * z_top, ncio.GLUED_INNER),
             (cylinder(g.R_o), theta * g.R_o * z_top, ncio.GLUED_OUTER),
             (annulus(g.R_i, g.R_s), 0.5 * theta * (g.R_s**2 - g.R_i**2), ncio.GLUED_BOTTOM_STATIC),
             (annulus(g.R_s, g.R_o), 0.5 * theta * (g.R_o**2 - g.R_s**2), ncio.GLUED_BOTTOM_ROTATING)]
    for sample, area, group in parts:
        p, a = _rsa_surface(rng, sample, area, cov, scene)
        out_p.append(p)
        out_a.append(a)
        out_g.append(np.full(len(a), group, np.int8))
    return np.concatenate(out_p), np.concatenate(out_a), np.concatenate(out_g)


def insertion_sites(scene: Scene, n: int, z0: float) -> np.ndarray:
    """At least n sites of an FCC lattice inside the wedge, clear of the walls and of the seam.

    Nearest-neighbour distance insertion_layers_gap * 2 a_max, so no two inserted
    particles overlap; FCC is the densest such lattice (shortest fall).
    """
    g, m = scene.geometry, scene.material
    d = scene.preparation.insertion_layers_gap * 2.0 * m.radius_max
    a = d * math.sqrt(2.0)  # cubic cell edge of FCC
    theta = g.wedge_angle
    periodic = round(2 * math.pi / theta) > 1
    r0, r1 = g.R_i + 2.0 * m.radius_max, g.R_o - 2.0 * m.radius_max
    xs = np.arange(-r1 - a, r1 + a, a)
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    basis_even = [(0.0, 0.0), (0.5, 0.5)]  # layers at z = 0, a, 2a ...
    basis_odd = [(0.5, 0.0), (0.0, 0.5)]   # layers at z = a/2, 3a/2 ...
    layers = []
    for basis in (basis_even, basis_odd):
        pts = np.concatenate([np.stack([X.ravel() + bx * a, Y.ravel() + by * a], axis=1) for bx, by in basis])
        R = np.hypot(pts[:, 0], pts[:, 1])
        phi = np.mod(np.arctan2(pts[:, 1], pts[:, 0]), 2 * np.pi)
        keep = (R >= r0) & (R <= r1)
        if periodic:
            margin = 0.5 * d / np.maximum(R, 1e-12)
            keep &= (phi >= margin) & (phi <= theta - margin)
        layers.append(pts[keep])
    per_two = len(layers[0]) + len(layers[1])
    if per_two == 0:
        raise ValueError("insertion: the wedge is too small for one particle layer")
    out = []
    count = 0
    k = 0
    while count < n:
        pts = layers[k % 2]
        z = z0 + 0.5 * a * k
        out.append(np.column_stack([pts, np.full(len(pts), z)]))
        count += len(pts)
        k += 1
    return np.concatenate(out) if out else np.zeros((0, 3))


def volume_fraction_profile(pos, radius, scene: Scene, dz: float):
    """nu(z) over the whole annulus from exact sphere-slab intersection volumes: (z_centres, nu)."""
    g = scene.geometry
    top = float((pos[:, 2] + radius).max()) if len(radius) else dz
    edges = np.arange(0.0, top + dz, dz)
    z0, z1 = edges[:-1], edges[1:]
    vol = np.zeros(len(z0))
    for c in range(0, len(radius), 2048):  # chunks keep the (particles x slabs) temporaries small
        zc, a = pos[c:c + 2048, 2][:, None], radius[c:c + 2048][:, None]
        lo = np.clip(z0[None, :], zc - a, zc + a) - zc
        hi = np.clip(z1[None, :], zc - a, zc + a) - zc
        vol += (np.pi * ((a**2 * hi - hi**3 / 3) - (a**2 * lo - lo**3 / 3))).sum(axis=0)
    slab = 0.5 * g.wedge_angle * (g.R_o**2 - g.R_i**2) * dz
    return 0.5 * (z0 + z1), vol / slab


def measure_fill_height(pos, radius, scene: Scene) -> tuple[float, float]:
    """(H, bulk volume fraction): the height where nu(z) first drops below half its bulk value, m."""
    if len(radius) == 0:
        return 0.0, 0.0
    dz = scene.material.radius_min
    z, nu = volume_fraction_profile(pos, radius, scene, dz)
    top = z[nu > 0.05 * nu.max()].max()
    bulk_sel = (z > 0.25 * top) & (z < 0.75 * top)
    bulk = float(np.median(nu[bulk_sel])) if bulk_sel.any() else float(nu.max())
    below = np.nonzero((nu < 0.5 * bulk) & (z > 0.25 * top))[0]
    if below.size == 0:
        return float(top), bulk
    k = below[0]
    if k == 0:
        return float(z[0]), bulk
    # linear interpolation between the slab centres around the crossing
    z_a, z_b, n_a, n_b = z[k - 1], z[k], nu[k - 1], nu[k]
    H = z_a + (0.5 * bulk - n_a) * (z_b - z_a) / (n_b - n_a) if n_b != n_a else z_b
    return float(H), bulk


def initial_state(scene: Scene) -> tuple[State, float]:
    """Unsettled state: glued particles + mobile particles on the insertion lattice; and the target H."""
    rng = np.random.default_rng(scene.filling.seed)
    m = scene.material
    n = mobile_count(scene)
    height = scene.filling.fill_height if scene.filling.n_mobile is None else \
        n * mean_sphere_volume(m.radius_min, m.radius_max) / (scene.filling.packing_fraction_guess * wedge_volume(
            scene.geometry.R_i, scene.geometry.R_o, 1.0, scene.geometry.wedge_angle))
    if scene.effects.rough_walls:
        gp, ga, gg = glued_particles(scene, rng, height)
    else:
        gp, ga, gg = np.zeros((0, 3)), np.zeros(0), np.zeros(0, np.int8)
    sites = insertion_sites(scene, n, z0=2.2 * m.radius_max)
    choice = np.sort(rng.choice(len(sites), size=n, replace=False)) if n else np.zeros(0, np.int64)
    mp = sites[choice]
    ma = _radii(rng, n, scene)
    mv = rng.normal(0.0, 0.01, (n, 3))
    pos = np.concatenate([mp, gp])
    radius = np.concatenate([ma, ga])
    mass = sphere_mass(radius, m.density)
    glued = np.concatenate([np.zeros(n, np.int8), gg])
    vel = np.concatenate([mv, np.zeros((len(ga), 3))])
    state = State(pos=pos, vel=vel, spin=np.zeros((len(radius), 3)), radius=radius, mass=mass, glued=glued,
                  n_mobile=n, glued_ref=gp.copy(), glued_turns=np.zeros(len(ga), np.int64))
    return state, height


def settle(scene: Scene, state: State, log=print) -> dict:
    """Let the mobile particles settle with strong damping and still walls; returns a summary."""
    prep = scene.preparation
    dt = scene.numerics.dt * prep.dt_factor
    sim = Simulator(scene, state, damp_scale=prep.damping_factor, omega=0.0, dt=dt, skin=prep.skin)
    check = steps_for(0.01, dt)
    max_steps = steps_for(prep.max_time, dt)
    ratio = math.inf
    wall0 = time.perf_counter()
    last_log = wall0
    settled = False
    while sim.step_count < max_steps:
        sim.run(min(check, max_steps - sim.step_count))
        ke, _ = sim.kinetic_potential()
        el = sim.elastic_energy()
        ratio = ke / el if el > 0 else math.inf
        if state.n_mobile == 0:
            settled = True
            break
        if state.time > 0.05 and ratio < prep.ke_ratio:
            settled = True
            break
        now = time.perf_counter()
        if now - last_log > 10.0:
            last_log = now
            rate = sim.step_count * state.n / (now - wall0)
            log(f"settling: t = {state.time:.3f} s of at most {prep.max_time} s, E_kin/E_el = {ratio:.3g} "
                f"(stop below {prep.ke_ratio}), contacts {sim.n_contacts()}, {rate:.3g} particle-steps/s")
    state.vel[state.n_mobile:] = 0.0
    settle_time = state.time
    state.time = 0.0
    return {"settle_time": settle_time, "settled": int(settled), "ke_to_elastic": ratio,
            "wall_seconds": time.perf_counter() - wall0}


def prepare_packing(scene: Scene, out_path, log=print) -> Path:
    """Build, settle and write the packing of ``scene`` (see module docstring)."""
    t0 = time.perf_counter()
    state, target_h = initial_state(scene)
    log(f"preparing {scene.name}: {state.n_mobile} mobile + {state.n_glued} glued particles "
        f"(target H = {target_h:.4g} m)")
    summary = settle(scene, state, log)
    mob = slice(0, state.n_mobile)
    H, bulk_nu = measure_fill_height(state.pos[mob], state.radius[mob], scene)
    if not summary["settled"]:
        log(f"warning: settling reached preparation.max_time = {scene.preparation.max_time} s with "
            f"E_kin/E_el = {summary['ke_to_elastic']:.3g} > ke_ratio = {scene.preparation.ke_ratio}")
    # memory order: mobile particles sorted by cell, glued after them (unchanged order)
    order = spatial_order(state.pos[mob], 2.0 * scene.material.radius_max)
    perm = np.concatenate([order, np.arange(state.n_mobile, state.n)])
    n = state.n
    static = {"id": np.arange(n, dtype=np.int32), "radius": state.radius[perm], "mass": state.mass[perm],
              "glued": state.glued[perm]}
    attrs = ncio.provenance_attrs("packing", scene.to_json())
    attrs.update({"fill_height": H, "fill_height_method":
                  "height where the annulus-averaged volume fraction nu(z) (exact sphere-slab volumes, slabs of "
                  "radius_min) first drops below half its bulk value (median over 0.25..0.75 of the top)",
                  "bulk_volume_fraction": bulk_nu, "target_fill_height": target_h,
                  "n_mobile": state.n_mobile, "n_glued": state.n_glued,
                  "settle_time": summary["settle_time"], "settled": summary["settled"],
                  "ke_to_elastic": summary["ke_to_elastic"],
                  "glued_reference": "glued particles: position at t = 0 equals their reference position"})
    writer = ncio.SnapshotWriter(out_path, "packing", static, attrs, effects_on=set(scene.effects.names_on()))
    try:
        rec = {"time": 0.0, "position": state.pos[perm], "velocity": state.vel[perm],
               "spin": state.spin[perm] if state.spin.shape[0] == n else np.zeros((n, 3)),
               "contacts_particle": np.zeros(n, np.int16), "contacts_wall": np.zeros(n, np.int16),
               "fabric": np.zeros((n, 6)), "stress_moment_normal": np.zeros((n, 6)),
               "stress_moment": np.zeros((n, 9)), "overlap_max": 0.0}
        writer.append_snapshot(rec)
        path = writer.close({"wall_seconds": time.perf_counter() - t0})
    except BaseException:
        writer.abort()
        raise
    log(f"packing written: {path} (H = {H:.4g} m, bulk nu = {bulk_nu:.3f}, settled in "
        f"{summary['settle_time']:.3g} s simulated, {time.perf_counter() - t0:.1f} s wall)")
    return path


def load_packing(path, scene: Scene | None = None) -> tuple[State, dict]:
    """State at t = 0 and the attributes of a packing file."""
    import netCDF4

    attrs = ncio.check_file(path, "packing")
    with netCDF4.Dataset(path) as ds:
        pos = np.array(ds["position"][0])
        vel = np.array(ds["velocity"][0])
        spin = np.array(ds["spin"][0]) if "spin" in ds.variables else np.zeros_like(pos)
        radius = np.array(ds["radius"][:])
        mass = np.array(ds["mass"][:])
        glued = np.array(ds["glued"][:]).astype(np.int8)
    n_mobile = int(np.sum(glued == 0))
    state = State(pos=pos, vel=vel, spin=spin, radius=radius, mass=mass, glued=glued, n_mobile=n_mobile,
                  glued_ref=pos[n_mobile:].copy(), glued_turns=np.zeros(len(radius) - n_mobile, np.int64))
    return state, attrs
