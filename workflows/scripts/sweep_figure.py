"""Snakemake script of rule sweep_figure: a Pareto figure (tradeoff) or a stability map
(extremes) of one scene (sph.study.figures)."""
import json

import pandas as pd

from sph.study import script_setup
from sph.study.figures import pareto, stability_map, use_style
from sph.study.plan import entry_id, study_results, sweep_axes

plan = script_setup(snakemake)  # noqa: F821
w, i = snakemake.wildcards, snakemake.input  # noqa: F821
use_style(i.style)
table = pd.read_csv(i.table)
dpi = snakemake.params.dpi  # noqa: F821
cfg = plan.config[w.sweep][w.variant]
entry = next(sc for sc in cfg["scenes"] if entry_id(sc) == w.entry)
if w.sweep == "tradeoff":
    # the 3-D Taylor–Green entry's spectra table (rule turbulence_spectra); none for the others
    files = [i.spectra] if isinstance(i.spectra, str) else list(i.spectra)
    spectra = [pd.read_csv(f) for f in files]
    pareto(table, w.entry, entry["name"], snakemake.output[0], dpi,  # noqa: F821
           axis_columns=list(sweep_axes(cfg, entry)),
           results=study_results(snakemake.config),  # noqa: F821  (the runs' curves)
           spectra=spectra[0] if spectra else None)
else:
    # the map's y axis: the entry's first axis that is not a turbulence parameter
    axis = next(iter(sweep_axes(cfg, entry)), None)
    readings = json.loads(open(i.readings).read())
    stability_map(table, w.entry, axis, snakemake.output[0], readings, dpi)  # noqa: F821
