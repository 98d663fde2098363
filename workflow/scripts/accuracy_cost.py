"""Snakemake script of rule accuracy_cost: collect the study's runs into a NetCDF, models, tables, figures."""
import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        from analysis.study.collect import collect_study
        from analysis.study.knobs import StudySpec

        spec = StudySpec.from_json(smk.params.spec)
        log(f"accuracy-cost study of {len(spec.points)} points, {sum(len(p.runs) for p in spec.points)} runs "
            f"(analysis {smk.params.code})")
        text = collect_study(spec, dict(smk.output.items()), config_hash=rw.digest(smk.params.spec, smk.params.code))
        log(text)
        print(text)


main(snakemake)  # noqa: F821 - injected by Snakemake
