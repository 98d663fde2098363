"""Snakemake script of rule report: the reproduction report (Markdown + HTML) from fields, fits, figures and the
stages' benchmark files."""
import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        from analysis.report import config_summary_from, open_output, write_report

        fields = dict(zip(smk.params.scenes, smk.input.fields, strict=True))
        scaling = {}
        for group, path in zip(smk.params.groups, smk.input.scaling, strict=True):
            scaling[float(group.removeprefix("mu"))] = path
        first = open_output(smk.input.fields[0], "fields")
        summary = config_summary_from(first)
        log(f"report (analysis {smk.params.code}); configuration {summary}")
        write_report(smk.output.report, fields, dict(zip(smk.params.scenes, smk.input.bands, strict=True)),
                     scaling, list(smk.input.figures), summary, benchmarks=list(smk.params.benchmarks))


main(snakemake)  # noqa: F821 - injected by Snakemake
