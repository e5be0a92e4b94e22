"""Does the order of the turbulence and viscosity phases change the claims' numbers?

    python benchmarks/phase_order.py                  # ci scale, 4 s, VC α = 0.4, seeds 1-5
    python benchmarks/phase_order.py --scale default --seeds 1,2,3

The engine runs turbulence, then viscosity (sph/simulate.py); SPlisHSPlasH computes viscosity
first. Viscosity only adds to the acceleration, so MP (which also only adds to it and reads v)
sees the same state either way; VC changes v itself, so viscosity then acts on v before or
after VC's increments. This runs VC with both orders, beside SSPH, on the two paper scenes and
prints the numbers claims 2-5 compare: on the tunnel the windowed specific enstrophy, on the
blocks the time-mean E_kin over SSPH's, the time of VC's maximum, and the late-mean E_kin over
SSPH's, for each ensemble member (seed; each against SSPH's run of the same seed), and their
median and range per order. Writes benchmarks/results/phase_order.{csv,md} atomically.
"""
import argparse
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sph.outputs import atomic_write_text, markdown_table, results_header, table_csv  # noqa: E402
from sph.runner import run  # noqa: E402
from sph.scenes import load_scene  # noqa: E402
from sph.simulate import Simulation  # noqa: E402
from sph.study.claims import late_mean, specific_enstrophy  # noqa: E402


ORDERS = (("turbulence, viscosity (ours)", False), ("viscosity, turbulence (SPlisHSPlasH)", True))
NUMBERS = ["window_enstrophy", "mean_energy_over_ssph", "peak_time", "late_energy_over_ssph"]


@contextmanager
def viscosity_first():
    """Simulation.phases with viscosity moved before turbulence, while inside."""
    original = Simulation.phases

    def swapped(self):
        phases = original(self)
        names = [n for n, _ in phases]
        i, j = names.index("turbulence"), names.index("viscosity")
        phases[i], phases[j] = phases[j], phases[i]
        return phases
    Simulation.phases = swapped
    try:
        yield
    finally:
        Simulation.phases = original


def energy(scene_name, scale, end_time, method, params, swap, seed):
    ov = [("scale", scale), ("end_time", end_time), ("seed", seed)] + \
        [(f"turbulence.{k}", v) for k, v in params.items()]
    scene = load_scene(scene_name, ov, method=method)
    if swap:
        with viscosity_first():
            rows, _, summary, _ = run(scene)
    else:
        rows, _, summary, _ = run(scene)
    return scene, pd.DataFrame(rows), summary["status"]


def numbers(scene_name, scene, df, none):
    t, e = df["time"].to_numpy(), df["kinetic_energy"].to_numpy()
    if scene_name == "hemisphere_tunnel":
        row = {"particle_radius": scene["particle_radius"], "density0": scene["density0"],
               "fluid_volume_factor": scene["fluid_volume_factor"]}
        ens = specific_enstrophy(df, row).to_numpy()
        return {"window_enstrophy": late_mean(t, ens, 0.5 * t[-1])}
    e0 = none["kinetic_energy"].to_numpy()
    late = t >= 0.75 * t[-1] - 1e-12
    return {"mean_energy_over_ssph": float(np.mean(e) / np.mean(e0)),
            "peak_time": float(t[int(np.argmax(e))]),
            "late_energy_over_ssph": float(np.mean(e[late]) / np.mean(e0[late]))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", default="ci")
    ap.add_argument("--end-time", type=float, default=4.0)
    ap.add_argument("--relax-factor", type=float, default=0.4)
    ap.add_argument("--seeds", default="1,2,3,4,5", help="ensemble members (0: as built)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "phase_order"))
    a = ap.parse_args(argv)
    header = results_header("Turbulence before viscosity, or after")
    vc = {"relax_factor": a.relax_factor, "profile": "free_vortex", "reading": "restore"}
    seeds = [int(x) for x in a.seeds.split(",")]
    rows = []
    for name in ("hemisphere_tunnel", "falling_blocks"):
        for seed in seeds:
            _, none, _ = energy(name, a.scale, a.end_time, "none", {}, False, seed)
            for order, swap in ORDERS:
                scene, df, status = energy(name, a.scale, a.end_time, "velocity_correction", vc,
                                           swap, seed)
                row = {"scene": name, "order": order, "seed": seed, "status": status,
                       **numbers(name, scene, df, none)}
                rows.append(row)
                print(row, flush=True)
    cols = ["scene", "order", "seed", "status"] + NUMBERS
    atomic_write_text(a.out + ".csv", table_csv(rows, cols))
    summary = []
    for name in ("hemisphere_tunnel", "falling_blocks"):
        for order, _ in ORDERS:
            sel = [r for r in rows if r["scene"] == name and r["order"] == order]
            out = {"scene": name, "order": order, "members": len(sel)}
            for k in NUMBERS:
                v = sorted(r[k] for r in sel if k in r)
                if v:
                    out[k] = f"{np.median(v):.4g} [{v[0]:.4g}–{v[-1]:.4g}]"
            summary.append(out)
    text = header + [
        "", f"VC α = {a.relax_factor:g} (free vortex, restore) at the {a.scale} scale, "
        f"{a.end_time:g} s. Tunnel: ½⟨|∇×v|²⟩ over t ≥ T/2 (1/s²); blocks: time-mean and "
        "late-mean (last quarter) E_kin over SSPH's, and the time of VC's maximum (s); each "
        "member against SSPH's run of its seed. Median [min–max] over the members:", ""] + \
        markdown_table(summary, ["scene", "order", "members"] + NUMBERS) + \
        ["", "Per member:", ""] + markdown_table(rows, cols) + [""]
    atomic_write_text(a.out + ".md", "\n".join(text))


if __name__ == "__main__":
    main()
