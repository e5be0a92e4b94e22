"""Snakemake script of rule collect: the tidy tables (sph.study.collect)."""
from sph.study import script_setup
from sph.study.plan import study_results
from sph.study.collect import collect

plan = script_setup(snakemake)  # noqa: F821
results = study_results(snakemake.config)  # noqa: F821  (results/<study>/)
out = snakemake.output  # noqa: F821
collect(plan, results, out.energy, out.runs, out.surface)
