"""Snakemake script of rule plots: every matplotlib figure (sph.study.figures)."""
from sph.study import script_setup
from sph.study.figures import make_all

plan = script_setup(snakemake)  # noqa: F821
out = snakemake.output  # noqa: F821
make_all(plan, snakemake.input.energy, snakemake.input.runs,  # noqa: F821
         {k: out[k] for k in out.keys()}, style=snakemake.input.style,  # noqa: F821
         dpi=snakemake.config["figures"]["dpi"],  # noqa: F821
         surface_csv=snakemake.input.surface)  # noqa: F821
