"""Snakemake script of rule bands: fit the shear band (R_c, W; paper eq. 2) at every height of one scene."""
import json

import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        rw.set_numba_threads(smk.threads)
        from analysis.bands import compute_bands

        settings = json.loads(smk.params.settings)
        log(f"bands of {smk.input.fields} with {settings} (analysis {smk.params.code})")
        compute_bands(smk.input.fields, smk.output.bands, **settings,
                      config_hash=rw.digest(smk.params.settings, smk.params.code))


main(snakemake)  # noqa: F821 - injected by Snakemake
