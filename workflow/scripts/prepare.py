"""Snakemake script of rule prepare: settle one scene's packing with simcore."""
import ringshear_workflow as rw


def main(smk) -> None:
    with rw.job_log(smk.log[0]) as log:
        n = rw.set_numba_threads(smk.threads)
        from simcore.prepare import prepare_packing

        scene = rw.job_scene(smk.params.scene, n)
        log(f"prepare {scene.name} (scene hash {scene.hash}, simcore {smk.params.code}, {n} threads)")
        prepare_packing(scene, smk.output.packing, log=log)


main(snakemake)  # noqa: F821 - injected by Snakemake
