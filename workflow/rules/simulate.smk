# Simulation stages of one run (a grid scene or an accuracy-study point; rw.runs):
# packing (prepare) -> shear run (snapshots), under results/{run}/.
# params.scene is ONE canonical JSON string of the scene (rw.run_scene_json),
# params.code the content hash of simcore/ and the rule's script.
# A study point may start from another point's packing (rw.packing_of).


rule prepare:
    output:
        packing="results/{run}/packing.nc",
    log:
        "logs/prepare/{run}.log",
    benchmark:
        "results/benchmarks/prepare/{run}.tsv"
    params:
        scene=lambda wc: rw.run_scene_json(config, wc.run, "prepare"),
        code=rw.rule_code_hash(ROOT, "simcore.prepare", "prepare.py"),
    threads: config["threads"]["simulation"]
    # derived from the scene (rw.run_mem_mb / rw.run_runtime_minutes; docs/cluster.md)
    resources:
        cpus_per_task=lambda wc, threads: threads,
        mem_mb=lambda wc: rw.run_mem_mb(config, wc.run, "prepare"),
        runtime=lambda wc, threads: rw.run_runtime_minutes(config, wc.run, "prepare", threads),
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/prepare.py"


rule shear:
    input:
        packing=lambda wc: rw.packing_of(config, wc.run),
    output:
        snapshots="results/{run}/shear.nc",
    log:
        "logs/shear/{run}.log",
    benchmark:
        "results/benchmarks/shear/{run}.tsv"
    params:
        scene=lambda wc: rw.run_scene_json(config, wc.run, "shear"),
        code=rw.rule_code_hash(ROOT, "simcore.shear", "shear.py"),
        checkpoints=lambda wc: f"results/checkpoints/{wc.run}",
    threads: config["threads"]["simulation"]
    # derived from the scene (rw.run_mem_mb / rw.run_runtime_minutes; docs/cluster.md)
    resources:
        cpus_per_task=lambda wc, threads: threads,
        mem_mb=lambda wc: rw.run_mem_mb(config, wc.run, "shear"),
        runtime=lambda wc, threads: rw.run_runtime_minutes(config, wc.run, "shear", threads),
    conda:
        "../envs/ringshear.yaml"
    script:
        "../scripts/shear.py"
