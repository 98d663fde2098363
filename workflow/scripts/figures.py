"""Snakemake script of rule figures: the paper's figures from the seed ensembles (Figs. 2-6: fields averaged over
the seeds), the scaling fits and the first seed's snapshots (Fig. 1)."""
from pathlib import Path

import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        from analysis.figures import make_figures

        out_dir = Path(smk.output.figures[0]).parent
        log(f"figures into {out_dir} (analysis {smk.params.code})")
        done = make_figures(
            ensembles=dict(zip(smk.params.ensembles, smk.input.ensembles, strict=True)),
            scaling=dict(zip(smk.params.groups, smk.input.scaling, strict=True)),
            snapshots=dict(zip(smk.params.ensembles, smk.input.snapshots, strict=True)),
            out_dir=out_dir,
        )
        log(f"wrote {sorted(done)}")


main(snakemake)  # noqa: F821 - injected by Snakemake
