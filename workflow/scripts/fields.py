"""Snakemake script of rule fields: coarse-grain one scene's snapshots into (r, z) fields."""
import json

import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        n = rw.set_numba_threads(smk.threads)
        from analysis.fields import FieldSettings, compute_fields

        settings = FieldSettings(**json.loads(smk.params.settings))
        log(f"fields of {smk.input.snapshots} with {settings} (analysis {smk.params.code}, {n} threads)")
        compute_fields(smk.input.snapshots, smk.output.fields, settings,
                       config_hash=rw.digest(smk.params.settings, smk.params.code))


main(snakemake)  # noqa: F821 - injected by Snakemake
