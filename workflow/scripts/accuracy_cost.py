"""Snakemake script of rule accuracy_cost: collect the study points into a NetCDF, a table, a figure, a paragraph."""
import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        from analysis.accuracy import StudySpec, collect_study

        spec = StudySpec.from_json(smk.params.spec)
        log(f"accuracy-cost study of {len(spec.points)} points (analysis {smk.params.code})")
        text = collect_study(spec, dataset=smk.output.dataset, table=smk.output.table,
                             figure=smk.output.figure, paragraph=smk.output.paragraph,
                             combinations=smk.output.combinations,
                             combinations_figure=smk.output.combinations_figure,
                             config_hash=rw.digest(smk.params.spec, smk.params.code))
        log(text)
        print(text)


main(snakemake)  # noqa: F821 - injected by Snakemake
