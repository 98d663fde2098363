# Simulation stages of one scene: packing (prepare) -> shear run (snapshots).
# params.scene is ONE canonical JSON string of the scene (see rw.scene_json),
# params.code the content hash of simcore/ and the rule's script.


rule prepare:
    output:
        packing="results/{scene}/packing.nc",
    log:
        "logs/prepare/{scene}.log",
    benchmark:
        "results/benchmarks/prepare/{scene}.tsv"
    params:
        scene=lambda wc: rw.scene_json(config, wc.scene, "prepare"),
        code=rw.rule_code_hash(ROOT, "simcore.prepare", "prepare.py"),
    threads: config["threads"]["simulation"]
    # derived from the scene (rw.job_mem_mb / rw.job_runtime_minutes; docs/cluster.md)
    resources:
        cpus_per_task=lambda wc, threads: threads,
        mem_mb=lambda wc: rw.job_mem_mb(config, wc.scene, "prepare"),
        runtime=lambda wc, threads: rw.job_runtime_minutes(config, wc.scene, "prepare", threads),
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/prepare.py"


rule shear:
    input:
        packing="results/{scene}/packing.nc",
    output:
        snapshots="results/{scene}/shear.nc",
    log:
        "logs/shear/{scene}.log",
    benchmark:
        "results/benchmarks/shear/{scene}.tsv"
    params:
        scene=lambda wc: rw.scene_json(config, wc.scene, "shear"),
        code=rw.rule_code_hash(ROOT, "simcore.shear", "shear.py"),
        checkpoints=lambda wc: f"results/checkpoints/{wc.scene}",
    threads: config["threads"]["simulation"]
    # derived from the scene (rw.job_mem_mb / rw.job_runtime_minutes; docs/cluster.md)
    resources:
        cpus_per_task=lambda wc, threads: threads,
        mem_mb=lambda wc: rw.job_mem_mb(config, wc.scene, "shear"),
        runtime=lambda wc, threads: rw.job_runtime_minutes(config, wc.scene, "shear", threads),
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/shear.py"
