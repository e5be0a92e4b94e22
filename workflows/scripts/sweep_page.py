"""Snakemake script of rule sweep_page: results/<study>/report/<sweep>.html (sph.study.report)."""
from sph.study import script_setup
from sph.study.report import write_sweep_page

plan = script_setup(snakemake)  # noqa: F821
i = snakemake.input  # noqa: F821
write_sweep_page(plan, snakemake.wildcards.sweep, i.template, list(i.tables),  # noqa: F821
                 list(i.figures), snakemake.output[0], readings_json=i.readings)  # noqa: F821
