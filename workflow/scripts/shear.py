"""Snakemake script of rule shear: shear one scene's packing with simcore, writing snapshots.

Checkpoints go to results/checkpoints/<scene>/<scene hash>/: they are not
declared outputs (a failed job must keep them to resume), and the hash keeps a
changed scene from resuming another scene's checkpoint.
"""
from pathlib import Path

import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        n = rw.set_numba_threads(smk.threads)
        from simcore.shear import run_shear

        scene = rw.job_scene(smk.params.scene, n)
        checkpoint_dir = Path(smk.params.checkpoints) / scene.hash
        checkpoint_dir.mkdir(parents=True, exist_ok=True)
        log(f"shear {scene.name} (scene hash {scene.hash}, simcore {smk.params.code}, {n} threads)")
        run_shear(scene, smk.input.packing, smk.output.snapshots, checkpoint_dir, log=log,
                  config_hash=rw.digest(smk.params.scene, smk.params.code))


main(snakemake)  # noqa: F821 - injected by Snakemake
