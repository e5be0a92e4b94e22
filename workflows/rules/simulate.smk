# One job per run: results/<runs|checks/NAME>/<scene>/<method>/<params>/{energy.csv,timing.csv,run.json,frames/}.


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
        run=run_spec,
        # reference curves must come from the current engine: rerun them when it changes
        engine=lambda w: ENGINE_HASH if w.run.startswith("checks/reference/") else "",
    wildcard_constraints:
        run=r"(runs|checks/[a-z_]+)/[^/]+/[^/]+/[^/]+",
    threads: config["threads"]
    log:
        f"logs/simulate/{{run}}.log",
    script:
        "../scripts/run_job.py"
