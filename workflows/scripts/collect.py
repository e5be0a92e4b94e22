"""Snakemake script of rule collect: the tidy tables (sph.study.collect)."""
from sph.study import script_setup
from sph.study.collect import collect

plan = script_setup(snakemake)  # noqa: F821
out = snakemake.output  # noqa: F821
collect(plan, "results", out.energy, out.runs, out.surface)
