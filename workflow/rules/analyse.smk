# Analysis stages: fields (coarse-graining) and bands (fits) per run (a grid scene of one seed, or a
# study point; rw.runs), the ensemble
# statistics across the seeds of each (H, mu), scaling per mu from the ensembles.
# Only each rule's own analysis settings (one canonical JSON string) and the content
# hash of analysis/ + its script flow in here.
# rule all asks for these only when config run_until is fields, bands, scaling or report.


rule fields:
    input:
        snapshots=lambda wc: rw.shear_run_of(config, wc.run),
    output:
        fields="results/{run}/fields.nc",
    log:
        "logs/fields/{run}.log",
    benchmark:
        "results/benchmarks/fields/{run}.tsv"
    params:
        settings=lambda wc: rw.canonical_json(rw.run_field_settings(config, wc.run)),
        code=rw.rule_code_hash(ROOT, "analysis.fields", "fields.py"),
    threads: config["threads"]["analysis"]
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/fields.py"


rule bands:
    input:
        fields="results/{run}/fields.nc",
    output:
        bands="results/{run}/bands.nc",
    log:
        "logs/bands/{run}.log",
    benchmark:
        "results/benchmarks/bands/{run}.tsv"
    params:
        settings=rw.canonical_json(rw.band_settings(config)),
        code=rw.rule_code_hash(ROOT, "analysis.bands", "bands.py"),
    threads: config["threads"]["analysis"]
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/bands.py"


rule ensemble:
    input:
        bands=lambda wc: [rw.scene_path(n, "bands") for n in rw.ensembles(config)[wc.ensemble]],
        fields=lambda wc: [rw.scene_path(n, "fields") for n in rw.ensembles(config)[wc.ensemble]],
    output:
        ensemble="results/ensemble/{ensemble}.nc",
    log:
        "logs/ensemble/{ensemble}.log",
    benchmark:
        "results/benchmarks/ensemble/{ensemble}.tsv"
    params:
        code=rw.rule_code_hash(ROOT, "analysis.ensemble", "ensemble.py"),
    threads: config["threads"]["analysis"]
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/ensemble.py"


rule scaling:
    input:
        ensembles=lambda wc: [rw.ensemble_path(e) for e in rw.groups(config)[wc.group]],
    output:
        scaling="results/scaling/{group}.nc",
    log:
        "logs/scaling/{group}.log",
    benchmark:
        "results/benchmarks/scaling/{group}.tsv"
    params:
        settings=rw.canonical_json(rw.scaling_settings(config)),
        code=rw.rule_code_hash(ROOT, "analysis.scaling", "scaling.py"),
    threads: config["threads"]["analysis"]
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/scaling.py"
