"""Snakemake script of rule render: Figure 1 or 4, a surface figure, or a placeholder (sph.study.render)."""
from sph.study import script_setup
from sph.study.plan import study_results
from sph.study.render import render_figure

plan = script_setup(snakemake)  # noqa: F821
results = study_results(snakemake.config)  # noqa: F821  (results/<study>/)
status = render_figure(snakemake.wildcards.fig, plan, results,  # noqa: F821
                       snakemake.output.png, snakemake.output.status,  # noqa: F821
                       theme=snakemake.input.theme)  # noqa: F821
print(status)
