"""The workflow's own logic: config validation, the scene grid, per-job scenes, code hashes.

Contract: the Snakefile and its rules hold declarations only; everything they
compute comes from here, so it can be tested without Snakemake.

- ``validate_config(config, schema)`` checks the workflow config against the
  closed ``workflow/schemas/config.schema.yaml``, fills its defaults, checks
  the partial scenes against simcore's scene schema and the cross-key rules,
  and raises :class:`ConfigError` naming the key, the value and the allowed
  range.
- ``format_number`` is the ONE canonical spelling of a number in a file name;
  ``scene_name(H, mu)`` (``H0.037_mu0.4``) and ``mu_group(mu)`` (``mu0.4``)
  are built from it and only from it.
- ``scene_json(config, name, stage)`` is the canonical JSON string of the
  validated scene of one job; passed as ONE ``params`` value, so a change of
  any value of that scene (and only of that scene) reruns its jobs.
- ``source_hash(root, *paths)`` hashes the contents of source files and
  ``rule_code_hash(root, module, script)`` those a rule depends on (the import closure of its
  library package and its script), so an edit reruns the dependent jobs and
  a touch or a fresh clone does not.

Nothing here imports Snakemake. simcore is imported lazily (scene checks only).
"""
from __future__ import annotations

import contextlib
import copy
import hashlib
import json
import os
import time
import traceback
from pathlib import Path
from typing import Any, Callable, Iterator

import jsonschema
import yaml

#: number spelling in names: digits, optionally a point and digits (no sign, no exponent)
NUMBER_RE = r"[0-9]+(?:\.[0-9]+)?"
#: regex of the ``{scene}`` wildcard
SCENE_RE = rf"H{NUMBER_RE}_mu{NUMBER_RE}"
#: regex of the ``{group}`` wildcard (one friction coefficient)
GROUP_RE = rf"mu{NUMBER_RE}"
#: decimals kept in names; grid values with more are refused
NAME_DECIMALS = 6

#: stages of one scene and of the whole study, in DAG order
STAGES = ("packing", "shear", "fields", "bands", "scaling", "report")
#: scene sections that the packing depends on (the shear section does not)
PREPARE_SECTIONS = ("name", "geometry", "material", "effects", "filling", "preparation", "numerics")
#: keys a scene override may not set: the grid owns them, ``threads:`` owns threads
RESERVED_SCENE_KEYS = (("name",), ("filling", "fill_height"), ("material", "mu"), ("numerics", "threads"))
#: figures that the ``figures`` rule writes (reports/figures/<name>.png), numbered after the paper
FIGURES = (
    "fig1_snapshots",  # top and front views coloured by r dphi per second (Fig. 1)
    "fig2_fabric",  # trF vs nu C and p vs trF (eq. 1, Fig. 2)
    "fig3_strain_rate",  # strain-rate maps with R_c(z) and R_c +- W (eq. 3, Fig. 3)
    "fig4_stress",  # |tau| vs p (eqs. 4-5, Fig. 4)
    "fig5_stress_ratio",  # |tau|/p vs p and I (eq. 6, Fig. 5)
    "fig6_viscosity",  # |tau|/gamma-dot vs I (Fig. 6)
    "fig7_scaling",  # surface R_c(H), W(H) against (H/R_s)^(5/2)
)


STRING_NUMBER_HINT = (" (a string: YAML reads 1e-3, and snakemake --config reads every value, as a string;"
                      " write 1.0e-3 in a config file)")


class ConfigError(ValueError):
    """Invalid workflow config; the message names the key, the value and the allowed range."""


# ----------------------------------------------------------------------------- names


def format_number(x: float) -> str:
    """Canonical spelling of a grid value: ``0`` and ``0.0`` -> ``"0"``, ``0.30000000000000004`` -> ``"0.3"``.

    Fixed-point with at most NAME_DECIMALS decimals, trailing zeros dropped.
    Raises ConfigError for negative values, non-numbers and values with more decimals.
    """
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ConfigError(f"grid value {x!r}: allowed: a number (write 1.0e-3, not 1e-3)")
    if x < 0:
        raise ConfigError(f"grid value {x!r}: allowed: >= 0")
    rounded = round(float(x), NAME_DECIMALS)
    if abs(rounded - float(x)) > 1e-12 * max(1.0, abs(float(x))):
        raise ConfigError(f"grid value {x!r}: allowed: at most {NAME_DECIMALS} decimals")
    text = f"{rounded:.{NAME_DECIMALS}f}".rstrip("0").rstrip(".")
    return text or "0"


def scene_name(fill_height: float, mu: float) -> str:
    """Name of the scene at (H, mu), e.g. ``H0.037_mu0.4``."""
    return f"H{format_number(fill_height)}_mu{format_number(mu)}"


def mu_group(mu: float) -> str:
    """Name of the scaling group of one friction coefficient, e.g. ``mu0.4``."""
    return f"mu{format_number(mu)}"


# ----------------------------------------------------------------------------- grid


def grid(config: dict) -> dict[str, tuple[float, float]]:
    """Scene name -> (H, mu) for every grid point, mu-major, in config order."""
    out: dict[str, tuple[float, float]] = {}
    for mu in config["grid"]["mu"]:
        for h in config["grid"]["fill_height"]:
            name = scene_name(h, mu)
            if name in out:
                raise ConfigError(
                    f"grid: (fill_height={h!r}, mu={mu!r}) and {out[name]!r} both give scene name {name}; "
                    "allowed: values distinct after rounding to 6 decimals")
            out[name] = (float(h), float(mu))
    return out


def scene_names(config: dict) -> list[str]:
    return list(grid(config))


def groups(config: dict) -> dict[str, list[str]]:
    """Scaling group (``mu0.4``) -> its scene names, sorted by H."""
    out: dict[str, list[tuple[float, str]]] = {}
    for name, (h, mu) in grid(config).items():
        out.setdefault(mu_group(mu), []).append((h, name))
    return {g: [n for _, n in sorted(items)] for g, items in out.items()}


def group_fill_heights(config: dict, group: str) -> list[float]:
    """The fill heights of one group, in the order of ``groups(config)[group]``, m."""
    g = grid(config)
    return [g[n][0] for n in groups(config)[group]]


# ----------------------------------------------------------------------------- scenes


def deep_merge(base: dict, update: dict) -> dict:
    """A copy of ``base`` with ``update`` merged in, nested mappings merged, everything else replaced."""
    out = copy.deepcopy(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def scene_dict(config: dict, name: str) -> dict:
    """The partial scene of one grid point: scene_defaults, then (name, H, mu), then its override."""
    g = grid(config)
    if name not in g:
        raise ConfigError(f"scene {name!r}: not on the grid; allowed: {', '.join(g)}")
    h, mu = g[name]
    scene = deep_merge(config.get("scene_defaults", {}),
                       {"name": name, "filling": {"fill_height": h}, "material": {"mu": mu}})
    return deep_merge(scene, config.get("scene_overrides", {}).get(name, {}))


def full_scene(config: dict, name: str):
    """The validated simcore Scene of one grid point (``simcore.scene.load_scene``)."""
    from simcore.scene import load_scene

    return load_scene(scene_dict(config, name))


def scene_json(config: dict, name: str, stage: str) -> str:
    """Canonical JSON of the scene that a job of ``stage`` ('prepare' or 'shear') depends on.

    'shear' is the whole validated scene with its defaults filled in (Scene.to_json());
    'prepare' leaves out the shear section, so a change of shearing time or rate
    reruns the shear run but not the packing.
    """
    # null leaves (filling.n_mobile = None: "not given") are dropped: load_scene refuses them
    full = _drop_none(json.loads(full_scene(config, name).to_json()))
    if stage == "prepare":
        full = {k: v for k, v in full.items() if k in PREPARE_SECTIONS}
    elif stage != "shear":
        raise ValueError(f"stage {stage!r}: allowed: 'prepare', 'shear'")
    return canonical_json(full)


def _drop_none(tree):
    if isinstance(tree, dict):
        return {k: _drop_none(v) for k, v in tree.items() if v is not None}
    return tree


def job_scene(scene_json_text: str, threads: int):
    """The Scene a job runs: the scene from params, with numerics.threads set to the job's threads.

    Threads are how to run, not what to compute, so they are not in the params string
    (a change of ``threads:`` reruns nothing).
    """
    from simcore.scene import load_scene

    data = json.loads(scene_json_text)
    data.setdefault("numerics", {})["threads"] = int(threads)
    return load_scene(data)


# ----------------------------------------------------------------------------- analysis


#: config analysis key -> keyword of analysis.fields.FieldSettings
FIELD_SETTING_NAMES = {"t_start": "t_start", "t_end": "t_end", "dr": "dr", "dz": "dz", "method": "method",
                       "kernel_width": "width", "stress_integration": "stress_integration",
                       "line_points": "line_points", "weighting": "weighting"}


def canonical_json(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"))


def field_settings(config: dict) -> dict:
    """Keyword arguments of ``analysis.fields.FieldSettings`` from config ``analysis`` (m, s)."""
    a = config["analysis"]
    return {kw: a[key] for key, kw in sorted(FIELD_SETTING_NAMES.items())}


def band_settings(config: dict) -> dict:
    """Keyword arguments of ``analysis.bands.compute_bands`` (config ``analysis.bands``)."""
    return dict(sorted(config["analysis"]["bands"].items()))


def scaling_settings(config: dict) -> dict:
    """Keyword arguments of ``analysis.scaling.compute_scaling`` (config ``analysis.scaling``)."""
    return dict(sorted(config["analysis"]["scaling"].items()))


def digest(*values: str) -> str:
    """sha256 (16 hex digits) of a job's params: written into its output as ``config_hash``."""
    h = hashlib.sha256()
    for v in values:
        h.update(str(v).encode() + b"\0")
    return h.hexdigest()[:16]


# ----------------------------------------------------------------------------- code hashes


def source_hash(root: str | Path, *paths: str, patterns: tuple[str, ...] = ("*.py", "*.yaml")) -> str:
    """sha256 (16 hex digits) of the names and contents of source files under ``root``.

    Each of ``paths`` is a file or a folder (searched recursively for ``patterns``);
    __pycache__ is skipped and a missing path counts as empty. Depends on contents
    only: a touch or a fresh clone gives the same hash, an edit a new one.
    """
    root = Path(root)
    files: set[Path] = set()
    for rel in paths:
        base = root / rel
        if base.is_file():
            files.add(base)
        elif base.is_dir():
            files |= {p for pat in patterns for p in base.rglob(pat) if "__pycache__" not in p.parts}
    digest = hashlib.sha256()
    for path in sorted(files):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()[:16]


def module_closure(root: str | Path, module: str) -> list[str]:
    """Source files (relative to ``root``) of ``module`` and of every project module it imports, recursively.

    Project modules are those of the packages ``simcore`` and ``analysis``; imports are read with
    ``ast`` (absolute ``simcore.x`` / ``analysis.x`` and relative ``.x``), so nothing is executed. The
    YAML files of each package reached (schemas read at run time) are included too.
    """
    import ast

    root = Path(root)
    seen: set[str] = set()
    todo = [module]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        rel = Path(*name.split("."))
        path = root / rel.with_suffix(".py")
        if not path.is_file():
            path = root / rel / "__init__.py"
        if not path.is_file():
            continue
        seen.add(name)
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = ".".join(name.split(".")[: -node.level] if path.name != "__init__.py" else
                                    name.split(".")[: len(name.split(".")) - node.level + 1])
                    target = f"{base}.{node.module}" if node.module else base
                else:
                    target = node.module or ""
                if target.split(".")[0] in ("simcore", "analysis"):
                    todo.append(target)
                    todo += [f"{target}.{a.name}" for a in node.names]  # "from pkg import module"
            elif isinstance(node, ast.Import):
                todo += [a.name for a in node.names if a.name.split(".")[0] in ("simcore", "analysis")]
    files = set()
    for name in seen:
        rel = Path(*name.split("."))
        py = rel.with_suffix(".py")
        files.add(str(py if (root / py).is_file() else rel / "__init__.py"))
        pkg_dir = root / name.split(".")[0]
        files |= {str(p.relative_to(root)) for p in pkg_dir.glob("*.yaml")}
    return sorted(files)


def rule_code_hash(root: str | Path, module: str, script: str) -> str:
    """Code a rule's outputs depend on, by content: the library module the rule's script calls, every
    project module that one imports (``module_closure``), and the script itself.

    ``module`` is a dotted name (``"analysis.fields"``); a bare package name (``"simcore"``) means the
    whole package. Used as ``params.code`` together with ``rerun-triggers`` without ``code`` (the
    profiles): Snakemake's own code trigger reruns on a mere touch of a script. An edit of a module a
    rule does not import (say ``analysis/accuracy.py`` for the fields rule) reruns nothing of it.
    """
    paths = [module] if "." not in module else module_closure(root, module)
    return source_hash(root, *paths, f"workflow/scripts/{script}")


# ----------------------------------------------------------------------------- targets


def targets(config: dict) -> list[str]:
    """The files ``rule all`` asks for: every stage up to ``run_until``."""
    until = STAGES.index(config["run_until"])
    names = scene_names(config)
    per_scene = {"packing": "packing.nc", "shear": "shear.nc", "fields": "fields.nc", "bands": "bands.nc"}
    out: list[str] = []
    for stage in STAGES[: until + 1]:
        if stage in per_scene:
            out += [f"results/{n}/{per_scene[stage]}" for n in names]
        elif stage == "scaling":
            out += [f"results/scaling/{g}.nc" for g in groups(config)]
        elif stage == "report":
            out += [f"reports/figures/{f}.png" for f in FIGURES] + ["reports/report.md", "reports/report.html"]
    return out


# ----------------------------------------------------------------------------- validation


def _path_text(path) -> str:
    return ".".join(str(p) for p in path) or "(top level)"


def _schema_errors(schema: dict, data: Any, what: str) -> list[str]:
    from simcore.scene import range_text

    validator = jsonschema.Draft202012Validator(schema)
    try:
        found = sorted(validator.iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path])
    except TypeError as exc:  # a bound of the schema itself is not a number
        raise ConfigError(
            f"{what}: the schema has a non-numeric bound ({exc}); PyYAML reads 1.0e5 as a string, "
            "write 1.0e+5 in the schema") from exc
    lines = []
    for err in found:
        value = err.instance
        hint = STRING_NUMBER_HINT if isinstance(value, str) and _looks_numeric(value) else ""
        lines.append(f"{what}: {_path_text(err.absolute_path)} = {value!r}: {err.message}; "
                     f"allowed: {range_text(err.schema)}{hint}")
    return lines


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def load_schema(path: str | Path) -> dict:
    return yaml.safe_load(Path(path).read_text())


def validate_config(config: dict, schema: dict | str | Path, check_scenes: bool = True) -> dict:
    """Validate the workflow config and return a copy with defaults filled in.

    Checks, in order: the closed config schema; scene_defaults and each
    scene_override against simcore's scene schema (partial scenes); reserved
    keys in them; override names on the grid; every assembled scene with
    ``simcore.scene.load_scene`` (cross-field rules, time step); the averaging
    window inside every scene's shearing time. All problems of a step are
    reported together, each naming its key.
    """
    if isinstance(schema, (str, Path)):
        schema = load_schema(schema)
    if not isinstance(config, dict):
        raise ConfigError(f"config: top level must be a mapping, got {type(config).__name__}")
    errors = _schema_errors(schema, config, "config")
    if errors:
        raise ConfigError("\n".join(errors))
    from simcore.scene import fill_defaults

    cfg = fill_defaults(schema, config)
    names = scene_names(cfg)
    if not check_scenes:
        return cfg

    from simcore.scene import SceneError, scene_schema

    sschema = scene_schema()
    partials = [("scene_defaults", cfg["scene_defaults"])]
    partials += [(f"scene_overrides.{n}", p) for n, p in cfg["scene_overrides"].items()]
    for where, partial in partials:
        errors += _schema_errors(sschema, partial, f"config {where}")
        for key in RESERVED_SCENE_KEYS:
            node = partial
            for part in key:
                node = node.get(part, None) if isinstance(node, dict) else None
            if node is not None:
                owner = {"numerics": "threads:", "name": "the scene-name formatter"}.get(key[0], "grid:")
                errors.append(f"config {where}: {'.'.join(key)} = {node!r}: allowed: not set here, "
                              f"it is set by {owner}")
    for n in cfg["scene_overrides"]:
        if n not in names:
            errors.append(f"config scene_overrides: {n!r}: not a scene of the grid; allowed: {', '.join(names)}")
    if errors:
        raise ConfigError("\n".join(errors))

    a = cfg["analysis"]
    if not a["t_start"] < a["t_end"]:
        errors.append(f"config analysis: t_start = {a['t_start']} s, t_end = {a['t_end']} s: "
                      "allowed: t_start < t_end")
    for n in names:
        try:
            scene = full_scene(cfg, n)
        except SceneError as exc:
            errors.append(f"config scene {n} (scene_defaults + grid + scene_overrides): {exc}")
            continue
        if a["t_end"] > scene.shear.duration + 1e-12:
            errors.append(f"config analysis.t_end = {a['t_end']} s: allowed: <= shear.duration = "
                          f"{scene.shear.duration} s of scene {n}")
        # the shear run's own rule (intervals a whole number of steps), checked before any packing is made
        from simcore.cli import run_interval_errors

        errors += [f"config scene {n}: {e}" for e in run_interval_errors(scene)]
    if errors:
        raise ConfigError("\n".join(errors))
    return cfg


# ----------------------------------------------------------------------------- job helpers (scripts)


def set_job_environment(root: str | Path) -> None:
    """Environment of the job processes (called by the Snakefile, inherited by every script).

    PYTHONPATH gets the project root (simcore, analysis) and workflow/lib (this
    module) in front; NUMBA_CACHE_DIR defaults to <root>/.numba_cache, so jitted
    kernels compiled by one job are loaded from disk by the next.
    """
    root = Path(root).resolve()
    paths = [str(root), str(root / "workflow" / "lib")]
    old = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p and p not in paths]
    os.environ["PYTHONPATH"] = os.pathsep.join(paths + old)
    os.environ.setdefault("NUMBA_CACHE_DIR", str(root / ".numba_cache"))



@contextlib.contextmanager
def job_log(path: str | Path) -> Iterator[Callable[[str], None]]:
    """Open a job's log file; yield ``log(msg)`` (timestamped, flushed); log a traceback on failure."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", buffering=1) as fh:
        def log(msg: str) -> None:
            fh.write(f"{time.strftime('%Y-%m-%dT%H:%M:%S')} {msg}\n")

        try:
            yield log
        except BaseException as exc:
            fh.write(traceback.format_exc())
            bad = getattr(exc, "path", None) if getattr(exc, "corrupt", False) else None
            if bad is not None and Path(bad).is_file():
                # a truncated or corrupt input can only be regenerated: remove it, so that the next
                # snakemake run rebuilds it (its producer's output is missing) instead of using it
                Path(bad).unlink()
                msg = (f"{exc}\nremoved the corrupt input {bad}; run snakemake again: it rebuilds that file "
                       "and then this job")
                fh.write(msg + "\n")
                raise RuntimeError(msg) from exc
            raise


def set_numba_threads(threads: int) -> int:
    """``numba.set_num_threads(threads)``, capped at numba's maximum; returns the number set."""
    import numba

    n = max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    return n



# ----------------------------------------------------------------------------- cluster resources
#
# Per-job resources of the simulation rules (resources: in workflow/rules/simulate.smk),
# derived from the scene so that a job asks for what it needs; see docs/cluster.md.
# Measured with workflow/cluster/measure_job_resources.py (one thread, numba cache warm).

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
    import math

    from simcore.geometry import wedge_volume
    from simcore.prepare import mean_particle_volume, mobile_count

    if not scene.effects.rough_walls:
        return 0
    g, m, f = scene.geometry, scene.material, scene.filling
    if f.n_mobile is None:
        height = f.fill_height
    else:
        height = mobile_count(scene) * mean_particle_volume(m.radius_min, m.radius_max) / (
            f.packing_fraction_guess * wedge_volume(g.R_i, g.R_o, 1.0, g.wedge_angle))
    z_top = 1.3 * height + 2 * m.radius_max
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


def job_mem_mb(config: dict, name: str, stage: str) -> int:
    """``mem_mb`` of a prepare/shear job: (base + bytes per particle x N) x safety, MB (rounded up to 100)."""
    if stage not in RESOURCE_STAGES:
        raise ValueError(f"stage {stage!r}: allowed: {', '.join(RESOURCE_STAGES)}")
    n = estimated_particles(_resource_scene(config, name))
    mb = (RESOURCE_BASE_MB + RESOURCE_BYTES_PER_PARTICLE * n / 2**20) * RESOURCE_MEM_SAFETY
    return int(-(-mb // 100) * 100)


def job_runtime_minutes(config: dict, name: str, stage: str, threads: int, cap: int | None = None) -> int:
    """``runtime`` (minutes) of a prepare/shear job.

    particle-steps / (THROUGHPUT_PER_THREAD x threads) x RUNTIME_SAFETY + start-up, at
    least 1 minute (SLURM's unit), at most ``cap`` (default: max_runtime_minutes()).
    """
    steps = particle_steps(_resource_scene(config, name), stage)
    minutes = steps / (THROUGHPUT_PER_THREAD * max(1, int(threads))) * RUNTIME_SAFETY / 60.0
    minutes = int(-(-minutes // 1)) + RUNTIME_STARTUP_MINUTES
    return max(1, min(minutes, max_runtime_minutes() if cap is None else int(cap)))


def job_attempts(config: dict, name: str, stage: str, threads: int, cap: int | None = None) -> int:
    """Submissions a job needs when each runs ``job_runtime_minutes`` (resuming): --retries >= this - 1."""
    steps = particle_steps(_resource_scene(config, name), stage)
    need = steps / (THROUGHPUT_PER_THREAD * max(1, int(threads))) * RUNTIME_SAFETY / 60.0 + RUNTIME_STARTUP_MINUTES
    per_job = job_runtime_minutes(config, name, stage, threads, cap)
    return max(1, int(-(-need // per_job)))
