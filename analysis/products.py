"""What the pipeline produces: its stages in DAG order and the paper's figures, ONE table each.

Contract: ``STAGES`` lists every stage once, with the name a config's
``run_until`` uses (the product: ``packing``), the rule that makes it (and the
folder of its benchmark files: ``prepare``) and what one job covers (a scene,
an ensemble of seeds, a scaling group, the whole study). ``FIGURES`` names the
figures of the ``figures`` rule (``reports/figures/<name>.png``), numbered
after the paper. The workflow (targets, rules) and the analysis (figures,
timings) read these tables; nothing else spells the lists. No imports: the
Snakefile reads this at parse time.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Stage:
    name: str  # product, and the value of config run_until
    rule: str  # Snakemake rule; its benchmark files are results/benchmarks/<rule>/<job>.tsv
    per: str  # what one job covers: "scene", "ensemble", "group" or "study"


STAGES: tuple[Stage, ...] = (
    Stage("packing", "prepare", "scene"),
    Stage("shear", "shear", "scene"),
    Stage("fields", "fields", "scene"),
    Stage("bands", "bands", "scene"),
    Stage("ensemble", "ensemble", "ensemble"),
    Stage("scaling", "scaling", "group"),
    Stage("figures", "figures", "study"),
    Stage("report", "report", "study"),
)
#: the stages' names (config run_until), in DAG order
STAGE_NAMES = tuple(s.name for s in STAGES)
#: the stages' rules (benchmark folders), in DAG order
STAGE_RULES = tuple(s.rule for s in STAGES)

#: figure name -> what it shows (reports/figures/<name>.png, .pdf, .rst)
FIGURES: dict[str, str] = {
    "fig1_snapshots": "top and front views coloured by r dphi per second (Fig. 1)",
    "fig2_fabric": "trF vs nu C and p vs trF (eq. 1, Fig. 2)",
    "fig3_strain_rate": "strain-rate maps with R_c(z) and R_c +- W (eq. 3, Fig. 3)",
    "fig3b_shear_planes": "shear-plane normals and mean spin directions on the band cells (after eq. 3)",
    "fig4_stress": "|tau| vs p (eqs. 4-5, Fig. 4)",
    "fig5_stress_ratio": "|tau|/p vs p and I (eq. 6, Fig. 5)",
    "fig6_viscosity": "|tau|/gamma-dot vs I (Fig. 6)",
    "fig7_scaling": "surface R_c(H), W(H) against (H/R_s)^(5/2)",
    "fig8_convergence": "surface R_c(t), W(t) per seed over sub-windows of the runs",
}
FIGURE_NAMES = tuple(FIGURES)
