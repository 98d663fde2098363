"""The workflow's own logic, one concept per module; the Snakefile and its rules hold declarations only.

Contract: everything the rules compute comes from here, so it can be tested
without Snakemake (nothing here imports Snakemake; simcore and analysis are
imported lazily where a scene or a table is needed). The modules, in the
order they build on each other:

- ``errors``: :class:`ConfigError`, naming the key, the value and the allowed range;
- ``names``: the ONE spelling of a number, scene (``H0.037_mu0.4_s2``), ensemble
  (``H0.037_mu0.4``) and group (``mu0.4``) in a path, with their wildcard regexes;
- ``grid``: which scenes (H, mu, seed) exist, and their ensembles and groups;
- ``scenes``: the partial and validated scene of each job as ONE canonical JSON
  string (``params``), and the analysis stages' settings;
- ``config``: ``validate_config``, the closed schema plus the cross-key rules;
- ``code``: content hashes of the source a rule depends on (``params.code``);
- ``targets``: the product paths and the files of ``rule all``;
- ``jobs``: the job scripts' environment, log and threads;
- ``resources``: memory and runtime of the simulation jobs on a cluster;
- ``study_runs``: the accuracy-cost study (the package analysis.study: its points, scenes and
  files, its planner) bound to the workflow's terms, ``STUDY``;
- ``runs``: a run (a grid scene or a study point) as the per-run rules see it.

``import ringshear_workflow as rw`` gives the public names of all of them.
``python -m ringshear_workflow validate CONFIG...`` validates config files;
``python -m ringshear_workflow plan ...`` is the study's planner (analysis.study.planner).
"""
from analysis.products import FIGURE_NAMES as FIGURES  # noqa: F401
from analysis.products import STAGE_NAMES as STAGES  # noqa: F401

from .code import module_closure, rule_code_hash, source_hash  # noqa: F401
from .config import CONFIG_SCHEMA, describe_grid, load_schema, validate_config  # noqa: F401
from .errors import STRING_NUMBER_HINT, ConfigError  # noqa: F401
from .grid import (  # noqa: F401
    DEFAULT_SEEDS, ensemble_names, ensemble_point, ensembles, first_scene, grid, grid_blocks, group_fill_heights,
    groups, scene_names, seeds_of,
)
from .jobs import job_log, set_job_environment, set_numba_threads  # noqa: F401
from .names import (  # noqa: F401
    ENSEMBLE_RE, GROUP_RE, NAME_DECIMALS, NUMBER_RE, SCENE_RE, ensemble_name, ensemble_of, format_number, mu_group,
    scene_name,
)
from .resources import (  # noqa: F401
    MAX_RUNTIME_ENV, MAX_RUNTIME_MINUTES, RESOURCE_BASE_MB, RESOURCE_BYTES_PER_PARTICLE, RESOURCE_MEM_SAFETY,
    RESOURCE_STAGES, RUNTIME_SAFETY, RUNTIME_STARTUP_MINUTES, THROUGHPUT_PER_THREAD, estimated_glued_count,
    estimated_particles, job_attempts, job_mem_mb, job_runtime_minutes, max_runtime_minutes, particle_steps,
    scene_attempts, scene_mem_mb, scene_runtime_minutes,
)
from .scenes import (  # noqa: F401
    PREPARE_SECTIONS, RESERVED_SCENE_KEYS, band_settings, canonical_json, deep_merge, digest,
    drop_none, field_settings, full_scene, job_scene, scaling_settings, scene_dict, scene_json, stage_scene_json,
)
from .study_runs import STUDY  # noqa: F401
from .targets import ensemble_path, figure_paths, scaling_path, scene_path, targets  # noqa: F401
from .runs import (  # noqa: F401
    RUN_RE, is_study_point, packing_of, run_field_settings, run_mem_mb, run_runtime_minutes, run_scene_json,
    shear_run_of,
)

from .resources import _resource_scene  # noqa: F401  (the cluster tests size jobs of a grid scene with it)
