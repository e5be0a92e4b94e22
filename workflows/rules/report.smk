# The HTML report (the default target) and the reference curves for CI.


rule report:
    input:
        template=str(REPORTS / "report.html.j2"),
        code=STUDY_CODE,
        energy=rules.collect.output.energy,
        runs=rules.collect.output.runs,
        claims=rules.claims.output[0],
        readings=rules.readings.output.vc,
        sections=str(REPORTS / "sweep_sections.html.j2"),
        style=str(REPORTS / "report_style.html.j2"),
        sweep_tables=sweep_inputs("small")["tables"],
        sweep_figures=sweep_inputs("small")["figures"],
        **{f"fig_{name}": path for name, path in figure_outputs().items()},
        **{f"fig_{fig}": f"{RESULTS}/figures/{fig}.png" for fig in RENDERS},
        **{f"status_{fig}": f"{RESULTS}/figures/{fig}.json" for fig in RENDERS},
    output:
        f"{RESULTS}/report/index.html",
    params:
        config=config,  # the report shows the resolved config: rerun when it changes
    log:
        f"{LOGS}/report.log",
    script:
        "../scripts/report.py"


# `snakemake --cores 2 update_references`: rerun the `references` runs (ci scale; they rerun
# whenever the engine's sources change) and rewrite reports/reference/.
rule update_references:
    input:
        run_files(REFERENCE_RUNS),
    output:
        str(REF_DIR / "manifest.json"),
    log:
        f"{LOGS}/update_references.log",
    script:
        "../scripts/update_references.py"


# on a cluster every rule's job is submitted (each needs only its declared inputs and params)
# but the default target
localrules:
    all,
