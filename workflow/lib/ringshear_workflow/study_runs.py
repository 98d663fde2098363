"""The accuracy-cost study as this workflow runs it: the package's layout bound to the workflow's terms.

Contract: the study's logic is the package analysis.study (its points, scenes and files:
analysis.study.layout; the planner: analysis.study.planner), which never imports the workflow.
:data:`TERMS` is what it takes from the workflow (the config error, the one spelling of a number in
a file name, the analysis settings of a config, config validation and the grid), and :data:`STUDY`
the study laid out in them: what the rules (workflow/rules/accuracy.smk), ``runs`` and
``python -m ringshear_workflow plan`` use.
"""
from __future__ import annotations

from analysis.study.layout import StudyLayout, WorkflowTerms

from .config import validate_config
from .errors import ConfigError
from .grid import scene_names
from .names import NUMBER_RE, ensemble_of, format_number, scene_name
from .scenes import field_settings, full_scene

TERMS = WorkflowTerms(error=ConfigError, format_number=format_number, number_re=NUMBER_RE,
                      field_settings=field_settings, validate_config=validate_config, scene_names=scene_names,
                      grid_scene=full_scene, scene_name=scene_name, ensemble_of=ensemble_of)
#: the study's points, runs, scenes and files from a workflow config (analysis.study.layout.StudyLayout)
STUDY = StudyLayout(TERMS)

__all__ = ["STUDY", "TERMS"]
