# The accuracy-cost study: `snakemake accuracy_cost` with a config that has an
# accuracy_cost: section (config/accuracy.yaml, config/accuracy_smoke.yaml).
# Study points (acc_ref, acc_dt20, acc_rate0.05, ...) are the reference scene with ONE knob
# changed (the package analysis.study; rw.STUDY is its layout in the workflow's terms), each run
# once per packing seed (acc_dt20_s1, ...; the reference with the same seeds, the noise floor
# acc_noise with others); they run through the SAME rules as the grid scenes
# (prepare, shear, fields, bands over results/{run}/; ringshear_workflow.runs). A point
# reuses the reference packing when its prepare sections are the reference's, and
# analysis-only points reuse the reference shear run, so only what a knob changes is
# recomputed. This file holds the study's collecting rule only.
if rw.STUDY.enabled(config):
    rw.STUDY.validate(config)


rule accuracy_cost:
    input:
        bands=lambda wc: [rw.STUDY.path(r, "bands") for r in rw.STUDY.all_runs(config)],
        fields=lambda wc: [rw.STUDY.path(r, "fields") for r in rw.STUDY.all_runs(config)],
        snapshots=lambda wc: sorted(
            {rw.STUDY.path(rw.STUDY.shear_point(config, r), "shear") for r in rw.STUDY.all_runs(config)}
        ),
    output:
        **rw.STUDY.OUTPUTS,
    log:
        "logs/accuracy/accuracy_cost.log",
    params:
        spec=rw.canonical_json(rw.STUDY.study_spec(config)) if rw.STUDY.enabled(config) else "",
        code=rw.rule_code_hash(ROOT, "analysis.study.collect", "accuracy_cost.py"),
    threads: 1
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/accuracy_cost.py"


localrules:
    accuracy_cost,
