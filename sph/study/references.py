"""Reference energy curves of the ci-scale scenes (reports/reference/) and their comparison.

`snakemake --cores 2 update_references` runs the `references` runs of the config and calls
write_references(); tests/test_regression_energy.py reruns every curve in the manifest and
calls compare().
"""
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .. import outputs

COMPARED = ["kinetic_energy", "potential_energy", "enstrophy", "rotational_energy"]


def write_references(plan, results, ref_dir):
    results, ref_dir = Path(results), Path(ref_dir)
    entries = []
    meta0 = None
    for run in plan.group("reference"):
        src = results / run.path
        meta = json.loads((src / "run.json").read_text())
        meta0 = meta0 or meta
        name = f"{run.scene}/{run.method}" + ("" if run.tag == "baseline" else f"__{run.tag}") \
            + ".csv"
        outputs.atomic_write_bytes(ref_dir / name, (src / "energy.csv").read_bytes())
        entries.append({"file": name, "scene": run.scene, "method": run.method,
                        "params": run.params, "overrides": [list(kv) for kv in run.overrides],
                        "status": meta.get("status"), "steps": meta.get("steps"),
                        "rows": len(pd.read_csv(src / "energy.csv"))})
    manifest = {
        "about": "Energy curves of the ci-scale scenes; remade by `snakemake --cores 2 "
                 "update_references`, checked by tests/test_regression_energy.py",
        "made": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "git_commit": (meta0 or {}).get("git_commit", outputs.git_commit()),
        "versions": (meta0 or {}).get("versions", outputs.versions()),
        "host": (meta0 or {}).get("host", outputs.host()),
        "compared_columns": COMPARED,
        "curves": entries,
        "missing": [{"scene": s["scene"], "method": s["method"], "params": s["params"],
                     "reason": s["reason"]} for s in plan.skipped if s["group"] == "reference"],
    }
    outputs.atomic_write_json(ref_dir / "manifest.json", manifest)
    return manifest


def deviation(ref, new, columns=COMPARED):
    """{column: max_t |new − ref| / max_t |ref|} over the common output times.

    Normalised by the curve's own scale (not pointwise), so values near zero — the energy
    at rest, the enstrophy of a still tank — do not blow the relative error up.
    """
    if len(ref) != len(new) or not np.allclose(ref["time"], new["time"], rtol=0, atol=1e-9):
        return {c: np.inf for c in columns}
    out = {}
    for c in columns:
        a, b = ref[c].to_numpy(dtype=float), new[c].to_numpy(dtype=float)
        scale = np.max(np.abs(a))
        out[c] = 0.0 if scale == 0 and np.all(b == 0) else \
            float(np.max(np.abs(b - a)) / (scale if scale > 0 else 1.0))
    return out
