# The two sweeps: accuracy against cost (tradeoff) and where each method stops
# being stable (extremes). The small variants feed the default report; the full ones are
# their own targets:  snakemake --cores 2 tradeoff  |  snakemake --cores 2 extremes

# the 3-D Taylor–Green vortex's spectral reference (benchmarks/tgv_spectral.py), and its spectra
TURBULENCE_REFERENCE = [str(TURBULENCE_CURVE), str(TURBULENCE_SPECTRA)]


rule sweep_table:
    input:
        runs=lambda w: run_files(PLAN.group(f"{w.sweep}_{w.variant}")),
        frames=lambda w: run_files(PLAN.group(f"{w.sweep}_{w.variant}"), "frames"),
        mp_step_limit=rules.readings.output.mp,
        turbulence_reference=TURBULENCE_REFERENCE,
        code=STUDY_CODE,
    output:
        f"{RESULTS}/tables/{{sweep}}_{{variant}}.csv",
    wildcard_constraints:
        sweep="|".join(SWEEPS),
        variant="|".join(VARIANTS),
    log:
        f"{LOGS}/sweep_table_{{sweep}}_{{variant}}.log",
    script:
        "../scripts/sweep_table.py"


# every frame's energy spectrum of a trade-off variant's 3-D Taylor–Green runs
rule turbulence_spectra:
    input:
        runs=lambda w: run_files(turbulence_runs(w.variant)),
        frames=lambda w: run_files(turbulence_runs(w.variant), "frames"),
        code=STUDY_CODE,
    output:
        f"{RESULTS}/tables/tradeoff_{{variant}}_spectra.csv",
    wildcard_constraints:
        variant="|".join(VARIANTS),
    log:
        f"{LOGS}/turbulence_spectra_{{variant}}.log",
    script:
        "../scripts/turbulence_spectra.py"


rule sweep_figure:
    input:
        table=f"{RESULTS}/tables/{{sweep}}_{{variant}}.csv",
        readings=rules.readings.output.vc,
        style=str(REPORTS / "sph.mplstyle"),
        turbulence_reference=TURBULENCE_REFERENCE,
        spectra=spectra_input,
        code=STUDY_CODE,
    output:
        f"{RESULTS}/figures/{{sweep}}_{{variant}}_{{entry}}.png",
    params:
        dpi=config["figures"]["dpi"],
    wildcard_constraints:
        sweep="|".join(SWEEPS),
        variant="|".join(VARIANTS),
    log:
        f"{LOGS}/sweep_figure_{{sweep}}_{{variant}}_{{entry}}.log",
    script:
        "../scripts/sweep_figure.py"


# the full sweeps' own pages (the small ones are sections of results/<study>/report/index.html)
rule sweep_page:
    input:
        template=str(REPORTS / "sweep_page.html.j2"),
        sections=str(REPORTS / "sweep_sections.html.j2"),
        style=str(REPORTS / "report_style.html.j2"),
        readings=rules.readings.output.vc,
        code=STUDY_CODE,
        tables=lambda w: sweep_inputs("full", w.sweep)["tables"],
        figures=lambda w: sweep_inputs("full", w.sweep)["figures"],
    output:
        f"{RESULTS}/report/{{sweep}}.html",
    params:
        config=lambda w: config[w.sweep]["full"],
    wildcard_constraints:
        sweep="|".join(SWEEPS),
    log:
        f"{LOGS}/sweep_page_{{sweep}}.log",
    script:
        "../scripts/sweep_page.py"


rule tradeoff:
    input:
        f"{RESULTS}/report/tradeoff.html",


rule extremes:
    input:
        f"{RESULTS}/report/extremes.html",
