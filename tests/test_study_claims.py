"""Each of the paper's seven claims judged on synthetic tables that must pass and must fail
(sph/study/claims.py), so that a verdict cannot be stuck at one answer."""
import copy
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from sph.study.claims import FAILS, HOLDS, evaluate
from sph.study.plan import validate_config

ROOT = Path(__file__).resolve().parents[1]
BASE = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
T = np.arange(0.0, 4.0001, 0.05)


@pytest.fixture(scope="module")
def plan():
    return validate_config(copy.deepcopy(BASE), check=False)


def param(run):
    """The run's primary parameter (α or ν_t), 0 for none."""
    return float(run.params.get("relax_factor", run.params.get("transfer_coefficient", 0.0)))


def tables(plan, results, kinetic=None, enstrophy=None, phases=None, radius_loss=None,
           identity_differs=()):
    """energy/runs tables (and identity energy.csv files) for every planned run.

    kinetic(run, t), enstrophy(run, t): the curves; phases(run): the per-phase µs;
    radius_loss(r): fraction of E_kin a radius run loses by its end."""
    kinetic = kinetic or (lambda run, t: np.exp(-t))
    enstrophy = enstrophy or (lambda run, t: 1.0 + 0 * t)
    phases = phases or (lambda run: {"phase_turbulence_us": 1.0, "phase_density_solve_us": 9.0})
    energy, runs = [], []
    for run in plan.runs.values():
        r = dict(run.overrides).get("particle_radius", 0.1)
        e = kinetic(run, T)
        if run.group == "radius":
            e = 1.0 - radius_loss(r) * T / T[-1]
        df = pd.DataFrame({"path": run.path, "time": T, "kinetic_energy": e,
                           "enstrophy": enstrophy(run, T) * 1000 * 1000.0 * (2 * r) ** 3,
                           "n_fluid": 1000})
        energy.append(df)
        ph = phases(run)
        runs.append({"group": run.group, "scene": run.scene, "method": run.method,
                     "path": run.path, "status": "completed", "particle_radius": r,
                     "density0": 1000.0, "end_time": 4.0, "end_time_reached": 4.0, **ph})
        if run.group == "identity":
            d = Path(results) / run.path
            d.mkdir(parents=True, exist_ok=True)
            text = df.drop(columns="path").to_csv(index=False)
            if run.method in identity_differs:
                text = text.replace("0.5", "0.6", 1)
            (d / "energy.csv").write_text(text)
    return pd.concat(energy, ignore_index=True), pd.DataFrame(runs)


def verdicts(plan, tmp_path, roughness=None, **kw):
    """roughness(run, t): the free-surface roughness curve (m) of every run, or no frames."""
    energy, runs = tables(plan, tmp_path, **kw)
    surface = pd.DataFrame()
    if roughness is not None:
        surface = pd.concat([pd.DataFrame({"path": r.path, "time": T, "roughness": roughness(r, T)})
                             for r in plan.runs.values()], ignore_index=True)
    return {c["id"]: c for c in evaluate(plan, energy, runs, surface, tmp_path)}


def test_claim1_identity(plan, tmp_path):
    ok = verdicts(plan, tmp_path / "a", radius_loss=lambda r: r)[1]
    assert ok["verdict"] == HOLDS, ok["evidence"]
    bad = verdicts(plan, tmp_path / "b", radius_loss=lambda r: r,
                   identity_differs=("micropolar",))[1]
    assert bad["verdict"] == FAILS, bad["evidence"]


def test_claim2_turbulence_grows(plan, tmp_path):
    tunnel = plan.config["figures"]["tunnel_scene"]
    grows = lambda run, t: 1.0 + param(run) + 0 * t
    falls = lambda run, t: 1.0 - 0.5 * param(run) + 0 * t if run.scene == tunnel else 1 + 0 * t
    assert verdicts(plan, tmp_path, enstrophy=grows, radius_loss=lambda r: r)[2]["verdict"] == HOLDS
    assert verdicts(plan, tmp_path, enstrophy=falls, radius_loss=lambda r: r)[2]["verdict"] == FAILS


def test_claim2_needs_roughness_to_grow_too(plan, tmp_path):
    """With frames, claim 2 needs the surface roughness to rise along α and ν_t as well."""
    grows = lambda run, t: 1.0 + param(run) + 0 * t
    rough_grows = lambda run, t: 0.01 * (1.0 + param(run)) + 0 * t
    rough_falls = lambda run, t: 0.01 * (1.0 - 0.5 * param(run)) + 0 * t
    c = verdicts(plan, tmp_path, enstrophy=grows, roughness=rough_grows, radius_loss=lambda r: r)[2]
    assert c["verdict"] == HOLDS and "roughness" in c["evidence"], c["evidence"]
    c = verdicts(plan, tmp_path, enstrophy=grows, roughness=rough_falls, radius_loss=lambda r: r)[2]
    assert c["verdict"] == FAILS and "roughness does not rise" in c["evidence"], c["evidence"]


def test_claim3_equally_violent(plan, tmp_path):
    same = lambda run, t: 2.0 + 0 * t
    vc_wild = lambda run, t: (10.0 if run.method == "velocity_correction" else 1.0) + 0 * t
    assert verdicts(plan, tmp_path, enstrophy=same, radius_loss=lambda r: r)[3]["verdict"] == HOLDS
    c = verdicts(plan, tmp_path, enstrophy=vc_wild, radius_loss=lambda r: r)[3]
    assert c["verdict"] == FAILS and "= 10 " in c["evidence"], c["evidence"]


def test_claim6_cost(plan, tmp_path):
    """VC's phase 1.5 µs of a 9 µs rest against SSPH's 1.0 is +5.6 %: negligible (≤ 10 %);
    3.0 µs is +22 %: not."""
    def cost(vc_us):
        return lambda run: {"phase_turbulence_us": {"none": 1.0, "velocity_correction": vc_us,
                                                      "micropolar": 3.0}[run.method],
                            "phase_density_solve_us": 9.0}
    c = verdicts(plan, tmp_path, phases=cost(1.5), radius_loss=lambda r: r)[6]
    assert c["verdict"] == HOLDS and "5.56 %" in c["evidence"], c["evidence"]
    c = verdicts(plan, tmp_path, phases=cost(3.0), radius_loss=lambda r: r)[6]
    assert c["verdict"] == FAILS and "22.2 %" in c["evidence"], c["evidence"]


def test_claim7_loss_grows_with_radius(plan, tmp_path):
    c = verdicts(plan, tmp_path, radius_loss=lambda r: 10 * r ** 2)[7]
    assert c["verdict"] == HOLDS and "r^2" in c["evidence"], c["evidence"]
    c = verdicts(plan, tmp_path, radius_loss=lambda r: 0.1 - r)[7]
    assert c["verdict"] == FAILS, c["evidence"]
