"""Snakemake script of rule ensemble: aggregate the seeds of one (H, mu) (per-seed values, mean, SE across seeds)."""
import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        from analysis.ensemble import compute_ensemble

        bands, fields = list(smk.input.bands), list(smk.input.fields)
        log(f"ensemble {smk.wildcards.ensemble} of {len(bands)} seeds: {bands}, {fields} "
            f"(analysis {smk.params.code})")
        compute_ensemble(bands, fields, smk.output.ensemble, config_hash=rw.digest(smk.params.code))


main(snakemake)  # noqa: F821 - injected by Snakemake
