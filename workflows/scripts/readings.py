"""Snakemake script of rule readings: VC's readings on a periodic shear mode and MP's step-limit
constant on the same lattice (sph.study.readings)."""
from sph import outputs
from sph.study import script_setup
from sph.study.readings import micropolar_reading, readings_table

script_setup(snakemake)  # noqa: F821
rows = readings_table()
for r in rows:
    print(r)
outputs.atomic_write_json(snakemake.output.vc, rows)  # noqa: F821
mp = micropolar_reading()
print(mp)
outputs.atomic_write_json(snakemake.output.mp, mp)  # noqa: F821
