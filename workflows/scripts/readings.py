"""Snakemake script of rule readings: VC's readings on a periodic shear mode and MP's step-limit
constant on the same lattice (sph.study.readings)."""
from sph import outputs
from sph.study import script_setup
from sph.study.readings import _lattice, micropolar_reading, readings_table

script_setup(snakemake, plan=False)  # noqa: F821
st = _lattice()                     # one lattice for both readings
rows = readings_table(st=st)
for r in rows:
    print(r)
outputs.atomic_write_json(snakemake.output.vc, rows)  # noqa: F821
mp = micropolar_reading(st=st)
print(mp)
outputs.atomic_write_json(snakemake.output.mp, mp)  # noqa: F821
