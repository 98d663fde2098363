"""Snakemake script of rule report: the study's report (Markdown) from fits and figures."""
import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        from analysis.report import write_report

        log(f"report (analysis {smk.params.code})")
        write_report(bands=list(smk.input.bands), scaling=list(smk.input.scaling),
                     figures=list(smk.input.figures), out_path=smk.output.report)


main(snakemake)  # noqa: F821 - injected by Snakemake
