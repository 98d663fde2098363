# The accuracy-cost study (issue 7): `snakemake accuracy_cost` with a config that has an
# accuracy_cost: section (config/accuracy.yaml, config/accuracy_smoke.yaml).
# Study points (acc_ref, acc_dt20, acc_fo0.05, ...) are the reference scene with ONE knob
# changed (workflow/lib/accuracy_study.py); they run through the SAME scripts as the grid
# scenes, under results/accuracy/{point}/. A point reuses the reference packing when its
# prepare sections are the reference's, and analysis-only points reuse the reference
# shear run, so only what a knob changes is recomputed.
import accuracy_study as acc  # noqa: E402

if acc.enabled(config):
    acc.validate(config)


rule acc_prepare:
    output:
        packing="results/accuracy/{point}/packing.nc",
    log:
        "logs/accuracy/prepare/{point}.log",
    benchmark:
        "results/benchmarks/acc_prepare/{point}.tsv"
    wildcard_constraints:
        point=acc.POINT_RE,
    params:
        scene=lambda wc: acc.scene_json(config, wc.point, "prepare"),
        code=rw.rule_code_hash(ROOT, "simcore.prepare", "prepare.py"),
    threads: config["threads"]["simulation"]
    resources:
        cpus_per_task=lambda wc, threads: threads,
        mem_mb=lambda wc: acc.job_mem_mb(config, wc.point),
        runtime=lambda wc, threads: acc.job_runtime_minutes(config, wc.point, "prepare", threads),
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/prepare.py"


rule acc_shear:
    input:
        packing=lambda wc: acc.path(acc.packing_point(config, wc.point), "prepare"),
    output:
        snapshots="results/accuracy/{point}/shear.nc",
    log:
        "logs/accuracy/shear/{point}.log",
    benchmark:
        "results/benchmarks/acc_shear/{point}.tsv"
    wildcard_constraints:
        point=acc.POINT_RE,
    params:
        scene=lambda wc: acc.scene_json(config, wc.point, "shear"),
        code=rw.rule_code_hash(ROOT, "simcore.shear", "shear.py"),
        checkpoints=lambda wc: f"results/checkpoints/accuracy/{wc.point}",
    threads: config["threads"]["simulation"]
    resources:
        cpus_per_task=lambda wc, threads: threads,
        mem_mb=lambda wc: acc.job_mem_mb(config, wc.point),
        runtime=lambda wc, threads: acc.job_runtime_minutes(config, wc.point, "shear", threads),
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/shear.py"


rule acc_fields:
    input:
        snapshots=lambda wc: acc.path(acc.shear_point(config, wc.point), "shear"),
    output:
        fields="results/accuracy/{point}/fields.nc",
    log:
        "logs/accuracy/fields/{point}.log",
    benchmark:
        "results/benchmarks/acc_fields/{point}.tsv"
    wildcard_constraints:
        point=acc.POINT_RE,
    params:
        settings=lambda wc: rw.canonical_json(acc.field_settings(config, wc.point)),
        code=rw.rule_code_hash(ROOT, "analysis.fields", "fields.py"),
    threads: config["threads"]["analysis"]
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/fields.py"


rule acc_bands:
    input:
        fields="results/accuracy/{point}/fields.nc",
    output:
        bands="results/accuracy/{point}/bands.nc",
    log:
        "logs/accuracy/bands/{point}.log",
    benchmark:
        "results/benchmarks/acc_bands/{point}.tsv"
    wildcard_constraints:
        point=acc.POINT_RE,
    params:
        settings=rw.canonical_json(rw.band_settings(config)),
        code=rw.rule_code_hash(ROOT, "analysis.bands", "bands.py"),
    threads: config["threads"]["analysis"]
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/bands.py"


rule accuracy_cost:
    input:
        bands=lambda wc: [acc.path(p, "bands") for p in acc.point_names(config)],
        fields=lambda wc: [acc.path(p, "fields") for p in acc.point_names(config)],
        snapshots=lambda wc: sorted({acc.path(acc.shear_point(config, p), "shear") for p in acc.point_names(config)}),
    output:
        dataset=acc.OUTPUTS["dataset"],
        table=acc.OUTPUTS["table"],
        figure=acc.OUTPUTS["figure"],
        paragraph=acc.OUTPUTS["paragraph"],
        combinations=acc.OUTPUTS["combinations"],
        combinations_figure=acc.OUTPUTS["combinations_figure"],
    log:
        "logs/accuracy/accuracy_cost.log",
    params:
        spec=rw.canonical_json(acc.study_spec(config)) if acc.enabled(config) else "",
        code=rw.rule_code_hash(ROOT, "analysis.accuracy", "accuracy_cost.py"),
    threads: 1
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/accuracy_cost.py"


localrules:
    acc_bands,
    accuracy_cost,
