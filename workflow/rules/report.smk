# Study-wide stages: figures after the paper, then the report.


rule figures:
    input:
        fields=expand("results/{scene}/fields.nc", scene=rw.scene_names(config)),
        bands=expand("results/{scene}/bands.nc", scene=rw.scene_names(config)),
        scaling=expand("results/scaling/{group}.nc", group=list(rw.groups(config))),
    output:
        figures=[
            report(f"results/figures/{name}.png", category="figures") for name in rw.FIGURES
        ],
    log:
        "logs/figures/figures.log",
    benchmark:
        "results/benchmarks/figures/figures.tsv"
    params:
        scenes=rw.scene_names(config),
        groups=list(rw.groups(config)),
        code=rw.rule_code_hash(ROOT, "analysis", "figures.py"),
    threads: 1
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/figures.py"


rule report:
    input:
        bands=expand("results/{scene}/bands.nc", scene=rw.scene_names(config)),
        scaling=expand("results/scaling/{group}.nc", group=list(rw.groups(config))),
        figures=expand("results/figures/{name}.png", name=rw.FIGURES),
    output:
        report="results/report.md",
    log:
        "logs/report/report.log",
    benchmark:
        "results/benchmarks/report/report.tsv"
    params:
        code=rw.rule_code_hash(ROOT, "analysis", "report.py"),
    threads: 1
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/report.py"
