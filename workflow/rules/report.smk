# Study-wide stages: the paper's figures, then the reproduction report (both in reports/).


rule figures:
    input:
        ensembles=[rw.ensemble_path(e) for e in rw.ensemble_names(config)],
        scaling=[rw.scaling_path(g) for g in rw.groups(config)],
        # Fig. 1 draws one particle snapshot: that of each ensemble's lowest seed
        snapshots=[rw.scene_path(rw.first_scene(config, e), "shear") for e in rw.ensemble_names(config)],
    output:
        figures=[
            report(f"reports/figures/{name}.png", caption=f"../../reports/figures/{name}.rst",
                   category="figures") for name in rw.FIGURES
        ],
        pdfs=rw.figure_paths("pdf"),
        captions=rw.figure_paths("rst"),
    log:
        "logs/figures/figures.log",
    benchmark:
        "results/benchmarks/figures/figures.tsv"
    params:
        ensembles=rw.ensemble_names(config),
        groups=list(rw.groups(config)),
        code=rw.rule_code_hash(ROOT, "analysis.figures", "figures.py"),
    threads: 1
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/figures.py"


rule report:
    input:
        ensembles=[rw.ensemble_path(e) for e in rw.ensemble_names(config)],
        scaling=[rw.scaling_path(g) for g in rw.groups(config)],
        figures=rw.figure_paths(),
    output:
        report="reports/report.md",
        html="reports/report.html",
    log:
        "logs/report/report.log",
    benchmark:
        "results/benchmarks/report/report.tsv"
    params:
        ensembles=rw.ensemble_names(config),
        groups=list(rw.groups(config)),
        code=rw.rule_code_hash(ROOT, "analysis.report", "report.py"),
        # the accuracy study's committed models, with which the report measures the causes of unreproduced
        # claims: read by path (as an input it would pull the study, its producer, into this DAG); its
        # content hash reruns the report when the study is refitted
        accuracy_models=rw.STUDY.OUTPUTS["models"] if (ROOT / rw.STUDY.OUTPUTS["models"]).exists() else "",
        accuracy_models_hash=rw.source_hash(ROOT, rw.STUDY.OUTPUTS["models"], patterns=("*.json",)),
        # the stage wall times of the report's methods, read by path and not declared as input: a benchmark
        # file is a product of its job, so as an input a missing one (results made by --touch, copied without
        # results/benchmarks/, or older than the benchmark: directives) would rerun that job and everything
        # after it. Nothing is lost: a job that rewrites its benchmark rewrites its outputs too, and those
        # reach this rule's inputs (prepare -> shear -> fields -> ...; figures -> figures PNGs).
        benchmarks=[
            *expand(rules.prepare.benchmark, run=rw.scene_names(config)),
            *expand(rules.shear.benchmark, run=rw.scene_names(config)),
            *expand(rules.fields.benchmark, run=rw.scene_names(config)),
            *expand(rules.bands.benchmark, run=rw.scene_names(config)),
            *expand(rules.ensemble.benchmark, ensemble=rw.ensemble_names(config)),
            *expand(rules.scaling.benchmark, group=list(rw.groups(config))),
            rules.figures.benchmark,
        ],
    threads: 1
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/report.py"
