# Study-wide stages: the paper's figures, then the reproduction report (both in reports/).


rule figures:
    input:
        fields=expand("results/{scene}/fields.nc", scene=rw.scene_names(config)),
        bands=expand("results/{scene}/bands.nc", scene=rw.scene_names(config)),
        scaling=expand("results/scaling/{group}.nc", group=list(rw.groups(config))),
        snapshots=expand("results/{scene}/shear.nc", scene=rw.scene_names(config)),
    output:
        figures=[
            report(f"reports/figures/{name}.png", caption=f"../../reports/figures/{name}.rst",
                   category="figures") for name in rw.FIGURES
        ],
        pdfs=[f"reports/figures/{name}.pdf" for name in rw.FIGURES],
        captions=[f"reports/figures/{name}.rst" for name in rw.FIGURES],
    log:
        "logs/figures/figures.log",
    benchmark:
        "results/benchmarks/figures/figures.tsv"
    params:
        scenes=rw.scene_names(config),
        groups=list(rw.groups(config)),
        code=rw.rule_code_hash(ROOT, "analysis.figures", "figures.py"),
    threads: 1
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/figures.py"


rule report:
    input:
        fields=expand("results/{scene}/fields.nc", scene=rw.scene_names(config)),
        bands=expand("results/{scene}/bands.nc", scene=rw.scene_names(config)),
        scaling=expand("results/scaling/{group}.nc", group=list(rw.groups(config))),
        figures=expand("reports/figures/{name}.png", name=rw.FIGURES),
    output:
        report="reports/report.md",
        html="reports/report.html",
    log:
        "logs/report/report.log",
    benchmark:
        "results/benchmarks/report/report.tsv"
    params:
        scenes=rw.scene_names(config),
        groups=list(rw.groups(config)),
        code=rw.rule_code_hash(ROOT, "analysis.report", "report.py"),
    threads: 1
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/report.py"
