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
        # the stage wall times of the report's header, read by path and not declared as input: a benchmark
        # file is a product of its job, so as an input a missing one (results made by --touch, copied without
        # results/benchmarks/, or older than the benchmark: directives) would rerun that job and everything
        # after it. Nothing is lost: a job that rewrites its benchmark rewrites its outputs too, and those
        # reach this rule's inputs (prepare -> shear -> fields -> ...; figures -> figures PNGs).
        benchmarks=[
            *expand(rules.prepare.benchmark, scene=rw.scene_names(config)),
            *expand(rules.shear.benchmark, scene=rw.scene_names(config)),
            *expand(rules.fields.benchmark, scene=rw.scene_names(config)),
            *expand(rules.bands.benchmark, scene=rw.scene_names(config)),
            *expand(rules.scaling.benchmark, group=list(rw.groups(config))),
            rules.figures.benchmark,
        ],
    threads: 1
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/report.py"
