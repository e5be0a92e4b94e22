"""Snakemake script of rule report: results/<study>/report/index.html (sph.study.report)."""
from sph.study import script_setup
from sph.study.plan import study_results
from sph.study.report import sweep_sections, write_report

plan = script_setup(snakemake)  # noqa: F821
i = snakemake.input  # noqa: F821
figures = {k[len("fig_"):]: i[k] for k in i.keys() if k.startswith("fig_")}
renders = {k[len("status_"):]: i[k] for k in i.keys() if k.startswith("status_")}
sweeps = sweep_sections(plan, "small", list(i.sweep_tables), list(i.sweep_figures), i.readings)
write_report(plan, i.template, {"energy": i.energy, "runs": i.runs}, figures, renders,
             i.claims, snakemake.output[0], readings_json=i.readings,  # noqa: F821
             sweeps=sweeps, results=study_results(snakemake.config))  # noqa: F821
