"""Regression of the engine's energy curves against reports/reference/ (ci-scale scenes, every
method), remade by `snakemake --cores 2 update_references`.

Tolerance, and what it covers. The engine gives bitwise-identical energy.csv for any thread
count (measured again for every curve below: deviation 0.0 between 1 and 2 threads). What can
still move the curves on another machine is the last bit of floating-point results that
differ between CPUs and libraries (libm, NumPy's SIMD paths, LLVM's instruction choice), then
grown by the flow's sensitivity over the run. We measured that growth on these exact curves
(dam_break, hydrostatic, taylor_green × none, VC α = 0.4, MP ν_t = 0.2; 2026-12, 2-core Xeon):

  1 vs 2 Numba threads                         deviation 0.0 (all 9 curves, bitwise)
  viscosity or gravity × (1 + 1e-12)           ≤ 8.3e-9  (worst: hydrostatic, VC, gravity)
  viscosity × (1 + 1e-9)                       ≤ 1.5e-10 (dam_break, taylor_green)
  viscosity × 1.01, α 0.40 → 0.41, ν_t 0.20 → 0.21, density tolerance × 2
                                               ≥ 5.1e-4  (smallest: taylor_green, ν × 1.01)

where deviation = max over the compared columns of max_t |Δ| / max_t |curve|. A 1e-12
relative perturbation is thousands of ulps, more than a last-bit difference between machines,
so TOLERANCE = 1e-6 covers cross-machine rounding with a margin of ~100× and still fails a
1 % change of the physics by a factor of ~500. Not covered: a change that flips a solver's
iteration count or the number of steps (the end times avoid step boundaries for that reason;
a 1e-9 viscosity change that added a step to the hydrostatic run moved its output times and
failed, as it should), and changes that have no effect on these short runs (a doubled density
tolerance left taylor_green unchanged: its density solve stays at the minimum iterations).
Measured by rerunning each reference with the `--set` perturbations above (`python -m sph run
SCENE --set viscosity=...`) and comparing with sph.study.references.deviation.
"""
import json
import math
from pathlib import Path

import numba
import pandas as pd
import pytest

from sph import turbulence
from sph.study.references import COMPARED, deviation

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT / "reports" / "reference"
TOLERANCE = 1e-6

MANIFEST = json.loads((REF / "manifest.json").read_text()) if (REF / "manifest.json").is_file() \
    else {"curves": [], "missing": []}


def _id(c):
    return c["file"].removesuffix(".csv")


@pytest.mark.slow
@pytest.mark.parametrize("curve", MANIFEST["curves"], ids=_id)
def test_energy_curve_matches_reference(curve, tmp_path):
    from sph.runner import run_to_dir
    from sph.scenes import load_scene
    if curve["method"] not in turbulence.REGISTRY:
        pytest.skip(f"method {curve['method']} is not in this build")
    overrides = [tuple(kv) for kv in curve["overrides"]] + \
        [(f"turbulence.{k}", v) for k, v in sorted(curve["params"].items())]
    scene = load_scene(curve["scene"], overrides, method=curve["method"])
    # one thread: results are bitwise the same for any count, and on 2 shared cores one
    # thread was twice as fast as two
    before = numba.get_num_threads()
    try:
        meta = run_to_dir(scene, tmp_path, threads=1)
    finally:
        numba.set_num_threads(before)
    ref = pd.read_csv(REF / curve["file"])
    new = pd.read_csv(tmp_path / "energy.csv")
    assert meta["status"] == curve["status"], f"status {meta['status']} (reference {curve['status']})"
    dev = deviation(ref, new, COMPARED)
    worst = max(dev, key=dev.get)
    assert dev[worst] <= TOLERANCE, (
        f"{curve['file']}: {worst} moved by {dev[worst]:.3g} of its scale (tolerance "
        f"{TOLERANCE:g}); all: {dev}. If the physics changed on purpose, run "
        f"`snakemake --cores 2 update_references` and commit reports/reference/.")


def test_every_registered_method_has_reference_curves():
    if not MANIFEST["curves"]:
        pytest.skip("no reference curves yet: run `snakemake --cores 2 update_references`")
    have = {c["method"] for c in MANIFEST["curves"]}
    lacking = sorted(set(turbulence.REGISTRY) - have)
    assert not lacking, f"no reference curves for {lacking}: run update_references"


def test_deviation_measure():
    t = [0.0, 0.1, 0.2]
    a = pd.DataFrame({"time": t, **{c: [0.0, 1.0, 2.0] for c in COMPARED}})
    b = a.copy()
    b.loc[2, "kinetic_energy"] = 2.0 + 2e-6
    d = deviation(a, b)
    assert d["kinetic_energy"] == pytest.approx(1e-6)
    assert d["enstrophy"] == 0.0
    assert math.isinf(deviation(a, b.iloc[:2])["kinetic_energy"])   # a shorter run fails
