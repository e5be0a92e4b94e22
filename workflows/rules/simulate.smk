# One job per run: results/<study>/<runs|checks/NAME>/<scene>/<method>/<params>/
#   {energy.csv, timing.csv, run.json, frames/}.


rule simulate:
    input:
        scene=scene_file,
    output:
        energy=f"{RESULTS}/{{run}}/energy.csv",
        timing=f"{RESULTS}/{{run}}/timing.csv",
        meta=f"{RESULTS}/{{run}}/run.json",
        # frames/*.vtp and their index frames.json (an empty index where the scene writes none)
        frames=directory(f"{RESULTS}/{{run}}/frames"),
    params:
        # all the job reads: the run, its command line and its resolved scene (scale preset,
        # overrides, method keys, every default filled in), so a cluster job needs nothing
        # but this and its input; a change of the resolved scene reruns the run
        job=lambda w: run_job_document(w.run),
        # reference curves must come from the current engine: rerun them when it changes
        engine=lambda w: ENGINE_HASH if w.run.startswith("checks/reference/") else "",
        checkpoint_minutes=config["checkpoint_minutes"],
    wildcard_constraints:
        run=RUN_PATTERN,
    threads: config["threads"]
    resources:
        # a cluster's request (profiles/slurm): the scene's own estimate (sph.study.resources)
        mem_mb=lambda w: run_estimate(w.run)["mem_mb"],
        runtime=lambda w: run_estimate(w.run)["runtime_min"],
    log:
        f"{LOGS}/simulate/{{run}}.log",
    script:
        "../scripts/run_job.py"
