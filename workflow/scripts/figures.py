"""Snakemake script of rule figures: the paper's figures from all fields, bands and scaling fits."""
from pathlib import Path

import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        from analysis.figures import make_figures

        out = {Path(p).stem: p for p in smk.output.figures}
        log(f"figures {sorted(out)} (analysis {smk.params.code})")
        make_figures(
            fields=dict(zip(smk.params.scenes, smk.input.fields, strict=True)),
            bands=dict(zip(smk.params.scenes, smk.input.bands, strict=True)),
            scaling=dict(zip(smk.params.groups, smk.input.scaling, strict=True)),
            out=out,
        )


main(snakemake)  # noqa: F821 - injected by Snakemake
