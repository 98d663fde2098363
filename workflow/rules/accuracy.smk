# The accuracy-cost study: `snakemake accuracy_cost` with a config that has an
# accuracy_cost: section (config/accuracy.yaml, config/accuracy_smoke.yaml).
# Study points (acc_ref, acc_dt20, acc_rate0.05, ...) are the reference scene with ONE knob
# changed (ringshear_workflow.study), each run once per packing seed (acc_dt20_s1, ...; the
# reference with the same seeds, the noise floor acc_noise with others); they run through the SAME rules as the grid scenes
# (prepare, shear, fields, bands over results/{run}/; ringshear_workflow.runs). A point
# reuses the reference packing when its prepare sections are the reference's, and
# analysis-only points reuse the reference shear run, so only what a knob changes is
# recomputed. This file holds the study's collecting rule only.
from ringshear_workflow import study as acc  # noqa: E402

if acc.enabled(config):
    acc.validate(config)


rule accuracy_cost:
    input:
        bands=lambda wc: [acc.path(r, "bands") for r in acc.all_runs(config)],
        fields=lambda wc: [acc.path(r, "fields") for r in acc.all_runs(config)],
        snapshots=lambda wc: sorted({acc.path(acc.shear_point(config, r), "shear") for r in acc.all_runs(config)}),
    output:
        **acc.OUTPUTS,
    log:
        "logs/accuracy/accuracy_cost.log",
    params:
        spec=rw.canonical_json(acc.study_spec(config)) if acc.enabled(config) else "",
        code=rw.rule_code_hash(ROOT, "analysis.accuracy.study", "accuracy_cost.py"),
    threads: 1
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/accuracy_cost.py"


localrules:
    accuracy_cost,
