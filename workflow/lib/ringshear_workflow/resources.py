"""Cluster resources of the simulation jobs, derived from the scene so that a job asks for what it needs.

Contract: ``scene_mem_mb(scene)``, ``scene_runtime_minutes(scene, stage, threads)``
and ``scene_attempts`` size one prepare or shear job of any validated Scene (a
grid scene or an accuracy-study point); ``job_mem_mb(config, name, stage)`` and
its siblings do the same for a grid scene by name. Used by ``resources:`` in
workflow/rules/simulate.smk; see docs/cluster.md. Measured with
workflow/cluster/measure_job_resources.py (one thread, numba cache warm).
"""
from __future__ import annotations

import json
import math
import os

from .errors import ConfigError
from .scenes import scene_json

#: peak resident memory of a prepare/shear job without particles: Python, numpy, xarray,
#: netCDF4, numba and the loaded kernels (measured 230 MB at 511 particles), MB
RESOURCE_BASE_MB = 300
#: peak resident memory per particle (mobile + glued) of a prepare/shear job, measured
#: slope between packings of 8317 and 24752 particles (396 -> 2083 MB; 22 kB per particle
#: between 511 and 8317: the growth is super-linear, so the steeper slope is used); bytes
RESOURCE_BYTES_PER_PARTICLE = 110_000
#: memory requested = (base + per particle * N) * this
RESOURCE_MEM_SAFETY = 1.5
#: conservative throughput of one thread, particle-steps/s (measured 3.9e6-7.9e6 on a
#: loaded 2-core machine; paper-size packings with longer neighbour lists are slower)
THROUGHPUT_PER_THREAD = 3.0e6
#: runtime requested = estimated compute time * this (+ start-up)
RUNTIME_SAFETY = 2.0
#: minutes added to every job for start-up (imports, numba cache load, file I/O)
RUNTIME_STARTUP_MINUTES = 2
#: default cap of one job's runtime, minutes (a day: the limit of many partitions);
#: overridden by the environment variable RINGSHEAR_MAX_RUNTIME (minutes). A scene that
#: needs longer is stopped at the limit and resumes from its checkpoint on resubmission
#: (profiles/slurm: retries).
MAX_RUNTIME_MINUTES = 24 * 60
MAX_RUNTIME_ENV = "RINGSHEAR_MAX_RUNTIME"
#: stages with derived resources (rule prepare -> "prepare", rule shear -> "shear")
RESOURCE_STAGES = ("prepare", "shear")


def _resource_scene(config: dict, name: str):
    from simcore.scene import load_scene

    return load_scene(json.loads(scene_json(config, name, "shear")))


def estimated_glued_count(scene) -> int:
    """Glued wall particles of a scene: the target counts of simcore.prepare.glued_particles (an upper bound)."""
    from simcore.geometry import wedge_volume
    from simcore.prepare import glued_wall_top, mean_particle_volume, mobile_count

    if not scene.effects.rough_walls:
        return 0
    g, m, f = scene.geometry, scene.material, scene.filling
    if f.n_mobile is None:
        height = f.fill_height
    else:
        height = mobile_count(scene) * mean_particle_volume(m.radius_min, m.radius_max) / (
            f.packing_fraction_guess * wedge_volume(g.R_i, g.R_o, 1.0, g.wedge_angle))
    z_top = glued_wall_top(scene, height)
    theta = g.wedge_angle
    area = theta * (g.R_i + g.R_o) * z_top + 0.5 * theta * (g.R_o**2 - g.R_i**2)
    mean_a2 = ((m.radius_max**3 - m.radius_min**3) / (3 * (m.radius_max - m.radius_min))
               if m.radius_max > m.radius_min else m.radius_min**2)
    return int(f.wall_coverage * area / (math.pi * mean_a2)) + 4


def estimated_particles(scene) -> int:
    """N = mobile (``simcore.prepare.mobile_count``: filling.n_mobile or the fill-height estimate) + glued."""
    from simcore.prepare import mobile_count

    return int(mobile_count(scene)) + estimated_glued_count(scene)


def particle_steps(scene, stage: str) -> float:
    """Particle-steps of one job: N x steps of the shear run, or of the longest settling ('prepare')."""
    n = estimated_particles(scene)
    dt = scene.numerics.dt
    if stage == "shear":
        return n * scene.shear.duration / dt
    if stage == "prepare":
        return n * scene.preparation.max_time / (dt * scene.preparation.dt_factor)
    raise ValueError(f"stage {stage!r}: allowed: {', '.join(RESOURCE_STAGES)}")


def max_runtime_minutes() -> int:
    """The cap of one job's runtime: $RINGSHEAR_MAX_RUNTIME (minutes) or MAX_RUNTIME_MINUTES."""
    text = os.environ.get(MAX_RUNTIME_ENV, "").strip()
    if not text:
        return MAX_RUNTIME_MINUTES
    try:
        value = int(float(text))
    except ValueError:
        value = 0
    if value < 1:
        raise ConfigError(f"environment {MAX_RUNTIME_ENV} = {text!r}: allowed: a number of minutes >= 1")
    return value


def scene_mem_mb(scene) -> int:
    """``mem_mb`` of a prepare/shear job of ``scene``: (base + bytes per particle x N) x safety, MB (to 100 MB up)."""
    n = estimated_particles(scene)
    mb = (RESOURCE_BASE_MB + RESOURCE_BYTES_PER_PARTICLE * n / 2**20) * RESOURCE_MEM_SAFETY
    return int(-(-mb // 100) * 100)


def _compute_minutes(steps: float, threads: int) -> float:
    return steps / (THROUGHPUT_PER_THREAD * max(1, int(threads))) * RUNTIME_SAFETY / 60.0


def scene_runtime_minutes(scene, stage: str, threads: int, cap: int | None = None) -> int:
    """``runtime`` (minutes) of a prepare/shear job of ``scene``.

    particle-steps / (THROUGHPUT_PER_THREAD x threads) x RUNTIME_SAFETY + start-up, at
    least 1 minute (SLURM's unit), at most ``cap`` (default: max_runtime_minutes()).
    """
    minutes = int(-(-_compute_minutes(particle_steps(scene, stage), threads) // 1)) + RUNTIME_STARTUP_MINUTES
    return max(1, min(minutes, max_runtime_minutes() if cap is None else int(cap)))


def scene_attempts(scene, stage: str, threads: int, cap: int | None = None) -> int:
    """Submissions a job needs when each runs ``scene_runtime_minutes`` (resuming): --retries >= this - 1."""
    need = _compute_minutes(particle_steps(scene, stage), threads) + RUNTIME_STARTUP_MINUTES
    per_job = scene_runtime_minutes(scene, stage, threads, cap)
    return max(1, int(-(-need // per_job)))


def _check_stage(stage: str) -> None:
    if stage not in RESOURCE_STAGES:
        raise ValueError(f"stage {stage!r}: allowed: {', '.join(RESOURCE_STAGES)}")


def job_mem_mb(config: dict, name: str, stage: str) -> int:
    """``mem_mb`` of the prepare/shear job of grid scene ``name`` (scene_mem_mb)."""
    _check_stage(stage)
    return scene_mem_mb(_resource_scene(config, name))


def job_runtime_minutes(config: dict, name: str, stage: str, threads: int, cap: int | None = None) -> int:
    """``runtime`` (minutes) of the prepare/shear job of grid scene ``name`` (scene_runtime_minutes)."""
    return scene_runtime_minutes(_resource_scene(config, name), stage, threads, cap)


def job_attempts(config: dict, name: str, stage: str, threads: int, cap: int | None = None) -> int:
    """Submissions the prepare/shear job of grid scene ``name`` needs (scene_attempts)."""
    return scene_attempts(_resource_scene(config, name), stage, threads, cap)
