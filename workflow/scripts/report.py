"""Snakemake script of rule report: the reproduction report (Markdown + HTML) from the seed ensembles, the scaling
fits, the figures and the stages' benchmark files."""
import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        from analysis.files import open_output
        from analysis.report import config_summary_from, write_report

        ensembles = dict(zip(smk.params.ensembles, smk.input.ensembles, strict=True))
        scaling = {float(group.removeprefix("mu")): path
                   for group, path in zip(smk.params.groups, smk.input.scaling, strict=True)}
        summary = config_summary_from(open_output(smk.input.ensembles[0], "ensemble"))
        log(f"report of {len(ensembles)} ensembles (analysis {smk.params.code}); configuration {summary}")
        write_report(smk.output.report, ensembles, scaling, list(smk.input.figures), summary,
                     benchmarks=list(smk.params.benchmarks), accuracy_models=smk.params.accuracy_models or None)


main(snakemake)  # noqa: F821 - injected by Snakemake
