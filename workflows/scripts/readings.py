"""Snakemake script of rule readings: VC's readings on a periodic shear mode (sph.study.readings)."""
from sph import outputs
from sph.study import script_setup
from sph.study.readings import readings_table

script_setup(snakemake)  # noqa: F821
rows = readings_table()
for r in rows:
    print(r)
outputs.atomic_write_json(snakemake.output[0], rows)  # noqa: F821
