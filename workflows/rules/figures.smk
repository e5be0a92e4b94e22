# Tables from the runs, the claims, matplotlib figures and the pyvista renders.


rule collect:
    input:
        runs=run_files(STUDY_RUNS),
        frames=run_files(STUDY_RUNS, "frames"),  # the surface roughness reads them
        code=STUDY_CODE,
    output:
        energy=f"{RESULTS}/tables/energy.csv",
        runs=f"{RESULTS}/tables/runs.csv",
        surface=f"{RESULTS}/tables/surface.csv",
    log:
        f"{LOGS}/collect.log",
    script:
        "../scripts/collect.py"


# VC's two readings of eq. 8 on a periodic shear mode, and MP's step-limit constant on the same
# lattice (seconds; no simulation runs needed)
rule readings:
    input:
        code=STUDY_CODE,
    output:
        vc=f"{RESULTS}/tables/vc_readings.json",
        mp=f"{RESULTS}/tables/mp_step_limit.json",
    params:
        engine=ENGINE_HASH,  # rerun when the engine's sources change
    log:
        f"{LOGS}/readings.log",
    script:
        "../scripts/readings.py"


rule claims:
    input:
        energy=rules.collect.output.energy,
        runs=rules.collect.output.runs,
        surface=rules.collect.output.surface,
        code=STUDY_CODE,
    output:
        f"{RESULTS}/tables/claims.json",
    params:
        # rerun when the thresholds or the compared runs change
        claims=config["claims"],
        figures=config["figures"],
        checks=config["checks"],
    log:
        f"{LOGS}/claims.log",
    script:
        "../scripts/claims.py"


rule plots:
    input:
        energy=rules.collect.output.energy,
        runs=rules.collect.output.runs,
        surface=rules.collect.output.surface,  # claims 2-3's roughness
        style=str(REPORTS / "sph.mplstyle"),
        code=STUDY_CODE,
    output:
        **{
            name: report(path, caption="../../reports/captions/figure.rst", category="Figures")
            for name, path in figure_outputs().items()
        },
    params:
        figures=config["figures"],
    log:
        f"{LOGS}/plots.log",
    script:
        "../scripts/plots.py"


rule render:
    input:
        runs=render_inputs,
        frames=lambda w: render_inputs(w, "frames"),
        theme=str(REPORTS / "pyvista_theme.yaml"),
        code=STUDY_CODE,
    output:
        png=report(
            f"{RESULTS}/figures/{{fig}}.png",
            caption="../../reports/captions/render.rst",
            category="Renders",
        ),
        status=f"{RESULTS}/figures/{{fig}}.json",
    params:
        renders=config["renders"],
        figures=config["figures"],
    wildcard_constraints:
        fig="|".join(RENDERS),
    log:
        f"{LOGS}/render_{{fig}}.log",
    script:
        "../scripts/render.py"
