"""Snakemake script of rule scaling: R_c(H), W(H) of one friction coefficient across fill heights, from the seed
ensembles (measured H, errors across seeds)."""
import json

import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        rw.set_numba_threads(smk.threads)
        from analysis.scaling import compute_scaling

        settings = json.loads(smk.params.settings)
        log(f"scaling {smk.wildcards.group} of {list(smk.input.ensembles)} with {settings} "
            f"(analysis {smk.params.code})")
        compute_scaling(list(smk.input.ensembles), smk.output.scaling, **settings,
                        config_hash=rw.digest(smk.params.settings, smk.params.code))


main(snakemake)  # noqa: F821 - injected by Snakemake
