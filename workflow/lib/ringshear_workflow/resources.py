"""Cluster resources of the simulation jobs, derived from the scene so that a job asks for what it needs.

Contract: ``scene_mem_mb(scene, stage)``, ``scene_runtime_minutes(scene, stage, threads)``
and ``scene_attempts`` size one prepare or shear job of any validated Scene (a
grid scene or an accuracy-study point); ``job_mem_mb(config, name, stage)`` and
its siblings do the same for a grid scene by name. Used by ``resources:`` in
workflow/rules/simulate.smk; see docs/cluster.md.

Memory (the table and the commands in benchmarks/README.md): peak RSS of the
job's Python process, measured with workflow/cluster/measure_job_resources.py on scenes of the
paper's geometry (config/paper.yaml, mu = 0.4, 2 threads), prepare and shear each in its own
process, at 5 300, 15 000, 29 800 and 66 200 particles. RSS = base + slope x N fits every point
within 0.3 %: the same base for both stages (227 and 230 MB), 1.00 kB (prepare) and 1.32 kB
(shear) per particle, the neighbour list included; 300 or 1 000 shear steps, the settling time
and the thread count change it by a few MB at most. What short runs miss is the snapshot
file's chunk cache: netCDF4 keeps the written chunks of each per-particle variable, up to 64 MiB
a variable (netCDF4.get_chunk_cache()), so a shear job grew by 244 bytes per particle and
snapshot until those caches were full (measured at 15 000 particles: 61 snapshots 455 MB, 2
snapshots 250 MB, +206 MB); the writer now holds each variable's cache to its last 2 snapshots
(simcore.ncio.SNAPSHOT_CACHE_RECORDS): 61 snapshots 254 MB. The slopes below are the fitted ones less the
chunk cache of the measured runs' snapshots (1 prepare, 2 shear), rounded up. Real jobs add
snakemake's script preamble to the process (~25 MB: the default profile's 36 prepare and shear
jobs peak at up to 1.12 x this model with a 230 MB base), a cold numba cache (the job compiles its
kernels) up to 222 MB (5 300 particles: prepare 429, shear 458 MB cold against 232 and 236 MB warm),
and a SLURM job holds two snakemake processes
besides (the jobstep executor and the one it starts with srun), 202 MB each measured.

mem_mb = (RESOURCE_BASE_MB + RESOURCE_BYTES_PER_PARTICLE[stage] x N + chunk cache) x
RESOURCE_MEM_SAFETY, the larger stage. The safety factor 1.25 is the largest ratio of a measured
peak to the model without the preamble's 25 MB (1.12, over 47 jobs: the runs of the paper's
geometry and the default profile's jobs, 15-degree wedge, 41 snapshots) times a margin of 1.1,
rounded up; config/paper.yaml's scenes (7 600-66 800 particles, 601 snapshots) ask 1.2-1.3 GB (1.7-1.9 GB
with netCDF4's default chunk cache, 1.7-11 GB with the first model, (300 MB + 110 kB x N) x 1.5).
"""
from __future__ import annotations

import json
import math
import os

from .errors import ConfigError
from .scenes import scene_json

#: peak resident memory of a prepare/shear job's Python process at N = 0 (Python, numpy, xarray,
#: netCDF4, numba, the loaded kernels, snakemake's script preamble): the fits' intercepts, 227 and
#: 230 MB, + 25 MB of preamble (the default profile's jobs), MB
RESOURCE_PROCESS_BASE_MB = 255
#: what compiling the kernels adds to that when the numba cache is cold (222 MB measured), MB
RESOURCE_COMPILE_MB = 230
#: peak resident memory of one of the two snakemake processes of a SLURM job (the jobstep executor and
#: the local snakemake it starts with srun; 202 MB measured), MB
RESOURCE_SNAKEMAKE_MB = 210
#: everything of a job but its particles, MB
RESOURCE_BASE_MB = RESOURCE_PROCESS_BASE_MB + RESOURCE_COMPILE_MB + 2 * RESOURCE_SNAKEMAKE_MB
#: peak resident memory per particle (mobile + glued) of the job's process, per stage, without the
#: snapshots' chunk cache: fitted slopes 1 003 and 1 321 bytes less 1 and 2 snapshots of 244 bytes
#: (759 and 833), rounded up; bytes
RESOURCE_BYTES_PER_PARTICLE = {"prepare": 800, "shear": 900}
#: bytes per particle of one snapshot of each per-particle variable of the shear file (simcore/ncio.py;
#: all of them, whatever the effects): what netCDF4's chunk cache keeps of each written snapshot
SNAPSHOT_BYTES_PER_PARTICLE = {"position": 24, "velocity": 24, "spin": 24, "fabric": 48,
                               "stress_moment_normal": 48, "stress_moment": 72, "contacts_particle": 2,
                               "contacts_wall": 2}
#: memory requested = (base + per particle x N + chunk cache) x this (module docstring: how it was chosen)
RESOURCE_MEM_SAFETY = 1.25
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
    from simcore.prepare import glued_wall_top, mobile_count
    from simcore.spheres import mean_sphere_volume

    if not scene.effects.rough_walls:
        return 0
    g, m, f = scene.geometry, scene.material, scene.filling
    if f.n_mobile is None:
        height = f.fill_height
    else:
        height = mobile_count(scene) * mean_sphere_volume(m.radius_min, m.radius_max) / (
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


def snapshot_cache_bytes(scene, stage: str) -> float:
    """What the snapshot file's chunk caches hold at most during a ``stage`` job, bytes: each per-particle
    variable's last written snapshots, as many as the writer keeps (simcore.ncio.SNAPSHOT_CACHE_RECORDS, or
    SNAPSHOT_CACHE_MIN_BYTES where that is larger) and no more than the job writes (one for 'prepare', the
    initial one and one per snapshot_interval for 'shear')."""
    from simcore.ncio import SNAPSHOT_CACHE_MIN_BYTES, SNAPSHOT_CACHE_RECORDS

    _check_stage(stage)
    n = estimated_particles(scene)
    snapshots = 1 if stage == "prepare" else 1 + math.ceil(scene.shear.duration / scene.shear.snapshot_interval)
    return float(sum(min(snapshots * n * b, max(SNAPSHOT_CACHE_MIN_BYTES, SNAPSHOT_CACHE_RECORDS * n * b))
                     for b in SNAPSHOT_BYTES_PER_PARTICLE.values()))


def stage_mem_mb(scene, stage: str) -> float:
    """Estimated peak memory of a ``stage`` job of ``scene`` without the safety factor, MB."""
    _check_stage(stage)
    n = estimated_particles(scene)
    return RESOURCE_BASE_MB + (RESOURCE_BYTES_PER_PARTICLE[stage] * n + snapshot_cache_bytes(scene, stage)) / 2**20


def scene_mem_mb(scene, stage: str | None = None) -> int:
    """``mem_mb`` of a ``stage`` job of ``scene`` (None: the larger of prepare and shear): stage_mem_mb x
    RESOURCE_MEM_SAFETY, MB, rounded up to 100 MB."""
    stages = RESOURCE_STAGES if stage is None else (stage,)
    mb = max(stage_mem_mb(scene, s) for s in stages) * RESOURCE_MEM_SAFETY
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
    """``mem_mb`` of the prepare/shear job of grid scene ``name``: scene_mem_mb of that stage, as the rules ask
    (rw.run_mem_mb in workflow/rules/simulate.smk)."""
    _check_stage(stage)
    return scene_mem_mb(_resource_scene(config, name), stage)


def job_runtime_minutes(config: dict, name: str, stage: str, threads: int, cap: int | None = None) -> int:
    """``runtime`` (minutes) of the prepare/shear job of grid scene ``name`` (scene_runtime_minutes)."""
    return scene_runtime_minutes(_resource_scene(config, name), stage, threads, cap)


def job_attempts(config: dict, name: str, stage: str, threads: int, cap: int | None = None) -> int:
    """Submissions the prepare/shear job of grid scene ``name`` needs (scene_attempts)."""
    return scene_attempts(_resource_scene(config, name), stage, threads, cap)
