"""Each of the paper's seven claims judged on synthetic tables that must pass and must fail
(sph/study/claims.py), so that a verdict cannot be stuck at one answer."""
import copy
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from sph.study.claims import FAILS, HOLDS, INCONCLUSIVE, NA, evaluate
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
           identity_differs=(), diverged=None, cpu=None):
    """energy/runs tables (and identity energy.csv files) for every planned run.

    kinetic(run, t), enstrophy(run, t): the curves; phases(run): the per-phase µs;
    radius_loss(r): fraction of E_kin a radius run loses by its end; cpu(run): the loop's CPU
    seconds (default 10 s every run, 1000 steps); diverged(run): the time
    a run blows up at (None: it completes), its curves growing ×e every 0.1 s over the last
    second before, as a runaway run's do up to the speed guard."""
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
        t_div = diverged(run) if diverged else None
        if t_div is not None:
            df = df[df["time"] <= t_div + 1e-9].copy()
            runaway = np.exp(np.clip(df["time"] - (t_div - 1.0), 0, None) / 0.1)
            df["kinetic_energy"] *= runaway
            df["enstrophy"] *= runaway
        energy.append(df)
        ph = phases(run)
        runs.append({"group": run.group, "scene": run.scene, "method": run.method,
                     "path": run.path, "status": "completed" if t_div is None else "diverged",
                     "particle_radius": r, "density0": 1000.0, "end_time": 4.0,
                     "end_time_reached": 4.0 if t_div is None else t_div, "steps": 1000,
                     "loop_cpu_seconds": cpu(run) if cpu else 10.0, **ph})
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


def by_method(judged):
    """A claim's (or one reading's) parts by the method their name starts with: MP, VC, ..."""
    return {p["name"].split(" ")[0]: p for p in judged["parts"]}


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
    parts = {p["name"].split(" (")[0]: p for p in c["parts"]}
    assert c["verdict"] == FAILS and parts["VC roughness rises"]["verdict"] == FAILS and \
        parts["VC enstrophy rises"]["verdict"] == HOLDS, c["evidence"]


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


def test_claim6_whole_run_cpu_time_against_ssph(plan, tmp_path):
    """The compared VC run's loop CPU time over SSPH's on the same scene and seed: ×1.05
    on both scenes holds (≤ ×1.1); ×1.2 on the blocks alone does not; members (seeds 1-5) at
    ×1.06-1.22 straddle ×1.1: inconclusive, the spread reported."""
    blocks = plan.config["figures"]["blocks_scene"]

    def cpu(blocks_factor):
        return lambda run: 10.0 * (1.0 if run.method != "velocity_correction"
                                   else blocks_factor(run) if run.scene == blocks else 1.05)
    for factor, want in ((lambda run: 1.05, HOLDS), (lambda run: 1.2, FAILS),
                         (lambda run: 1.02 + 0.04 * run.seed, INCONCLUSIVE)):
        c = verdicts(plan, tmp_path, radius_loss=lambda r: r, cpu=cpu(factor))[6]
        whole = [p for p in c["parts"] if p["name"] == "VC time to solution"][0]
        assert whole["verdict"] == want, whole["evidence"]
    assert whole["value"]["min"] == pytest.approx(0.06) and \
        whole["value"]["max"] == pytest.approx(0.22), whole["value"]


def test_claim7_loss_grows_with_radius(plan, tmp_path):
    """Eq. 5's spin energy Σ½J_iΩ² of the cylinder's lattices is 1.18, 0.593 and 0.249 % at
    r = 0.04, 0.03, 0.02 m: a loss of 10 r² (1.6, 0.9, 0.4 %) is within ×2 of it at every r
    and rises with r: holds. A loss that falls with r does not; nor does one ∝ r² but 100 r²,
    ten times what eq. 5's missing rotational degrees of freedom hold."""
    c = verdicts(plan, tmp_path, radius_loss=lambda r: 10 * r ** 2)[7]
    assert c["verdict"] == HOLDS and "r^2" in c["evidence"], c["evidence"]
    c = verdicts(plan, tmp_path, radius_loss=lambda r: 0.1 - r)[7]
    assert c["verdict"] == FAILS, c["evidence"]
    assert {p["name"]: p for p in c["parts"]}["loss vs radius"]["verdict"] == FAILS
    c = verdicts(plan, tmp_path, radius_loss=lambda r: 100 * r ** 2)[7]
    parts = {p["name"]: p for p in c["parts"]}
    assert parts["loss vs radius"]["verdict"] == HOLDS
    spin = parts["loss is eq. 5's spin energy"]
    assert spin["verdict"] == FAILS and 12 < spin["value"]["median"] < 16, spin
    assert c["verdict"] == FAILS


# --- runs that blew up are not data ---------------------------------------------------------

def _divergence_at(scene, method, alpha_or_nu, t_div, seeds=None):
    """diverged(run) for tables(): the runs of scene, method and primary value blow up, every
    ensemble member of them (seeds=None) or those of the given seeds."""
    return lambda run: t_div if (run.group in ("study", "members") and run.scene == scene
                                 and run.method == method and param(run) == alpha_or_nu
                                 and (seeds is None or run.seed in seeds)) else None


def test_a_diverged_grid_run_never_enters_claim2s_average(plan, tmp_path):
    """Enstrophy rises with α, but one VC run blows up at 2.5 s: its window mean would be its
    runaway. Whether that runaway happens to keep the series rising (α = 0.6) or to break it
    (α = 0.2), VC's part is not measurable, naming the run; MP's part is still judged."""
    tunnel = plan.config["figures"]["tunnel_scene"]
    grows = lambda run, t: 1.0 + param(run) + 0 * t
    for alpha in (0.6, 0.2):
        c = verdicts(plan, tmp_path / str(alpha), enstrophy=grows, radius_loss=lambda r: r,
                     diverged=_divergence_at(tunnel, "velocity_correction", alpha, 2.5))[2]
        for entry in c["readings"]:
            parts = by_method(entry)
            assert parts["VC"]["verdict"] == NA, parts["VC"]
            assert f"α={alpha:g}" in parts["VC"]["evidence"].replace(" ", "") and \
                "diverged at t = 2.5 s" in parts["VC"]["evidence"], parts["VC"]["evidence"]
            assert parts["MP"]["verdict"] == HOLDS, parts["MP"]
            assert entry["verdict"] == NA


def test_a_diverged_compared_run_leaves_claims_3_to_5_not_measurable(plan, tmp_path):
    """The compared VC run blows up on both scenes: claim 3's ratio and VC's parts of claims
    4 and 5 are not measurable (never 'holds' from a runaway mean), MP's are judged."""
    compare = plan.config["figures"]["compare"]["velocity_correction"]
    vc_compared = lambda run: 2.5 if (run.group in ("study", "members")
                                      and run.method == "velocity_correction"
                                      and all(run.params.get(k) == v for k, v in compare.items())) \
        else None
    late_high = lambda run, t: (5.0 if run.method != "none" else 1.0) * np.exp(-0.01 * t)
    c = verdicts(plan, tmp_path, kinetic=late_high, radius_loss=lambda r: r, diverged=vc_compared)
    assert c[3]["verdict"] == NA and "diverged" in c[3]["evidence"], c[3]["evidence"]
    for n in (4, 5):
        parts = by_method(c[n])
        assert parts["VC"]["verdict"] == NA and "diverged" in parts["VC"]["evidence"], parts
        assert parts["MP"]["verdict"] == HOLDS, parts["MP"]
        assert c[n]["verdict"] == NA


def test_a_run_without_rows_in_the_window_is_not_measurable(plan, tmp_path):
    """A completed run whose enstrophy is NaN over the whole late window (claims 2-3) gives
    'not measurable', not 'does not hold'."""
    tunnel = plan.config["figures"]["tunnel_scene"]
    holed = lambda run, t: np.where((run.scene == tunnel) & (run.method == "micropolar")
                                    & (t >= 1.0), np.nan, 1.0 + param(run))
    c = verdicts(plan, tmp_path, enstrophy=holed, radius_loss=lambda r: r)
    mp = by_method(c[2])["MP"]
    assert mp["verdict"] == NA and "no enstrophy rows" in mp["evidence"], mp
    assert c[3]["verdict"] == NA, c[3]["evidence"]


def test_collect_keeps_a_diverged_run_diverged_all_the_way_to_the_verdict(plan, tmp_path):
    """Run folders as the engine writes them (run.json, energy.csv) for the tunnel's none
    and compared MP and VC runs, VC diverged at 1.2 s: collect's runs and energy tables say
    `diverged` for it and `completed` for the others, and claim 3, judged from the files
    collect wrote, is not measurable because of that run."""
    from sph import outputs
    from sph.study.claims import evaluate_files
    from sph.study.collect import collect
    from sph.study.plan import compared_run
    tunnel = plan.config["figures"]["tunnel_scene"]
    runs = {m: compared_run(plan, tunnel, m) for m in ("micropolar", "velocity_correction")}
    runs["none"] = plan.baseline(tunnel)
    for method, run in runs.items():
        end = 1.2 if method == "velocity_correction" else 4.0
        t = T[T <= end + 1e-9]
        row = {c: 1.0 for c in outputs.ENERGY_COLUMNS}
        df = pd.DataFrame([{**row, "time": x, "enstrophy": 1000.0 * (1 + x), "n_fluid": 100}
                           for x in t])
        d = tmp_path / run.path
        d.mkdir(parents=True)
        df[outputs.ENERGY_COLUMNS].to_csv(d / "energy.csv", index=False)
        meta = {"status": "diverged" if end < 4 else "completed",
                "reason": "max speed above speed_limit" if end < 4 else "",
                "end_time_reached": end, "steps": 100, "loop_seconds": 1.0,
                "fluid_particle_steps_per_second": 1e4,
                "config": {"particle_radius": 0.05, "density0": 1000.0, "end_time": 4.0},
                "phase_seconds": {"turbulence": 0.1, "density_solve": 0.5}}
        (d / "run.json").write_text(json.dumps(meta))
    tables = tmp_path / "tables"
    tables.mkdir()
    collect(plan, tmp_path, tables / "energy.csv", tables / "runs.csv", tables / "surface.csv")
    status = pd.read_csv(tables / "runs.csv").set_index("path")["status"]
    energy = pd.read_csv(tables / "energy.csv")
    for method, run in runs.items():
        want = "diverged" if method == "velocity_correction" else "completed"
        assert status[run.path] == want
        assert set(energy.loc[energy["path"] == run.path, "status"]) == {want}
    c3 = {c["id"]: c for c in evaluate_files(plan, tables / "energy.csv", tables / "runs.csv",
                                             tables / "surface.csv", tmp_path)}[3]
    assert c3["verdict"] == NA and "diverged at t = 1.2 s" in c3["evidence"], c3["evidence"]


def test_claim4_needs_more_energy_than_ssph_not_about_as_much(plan, tmp_path):
    """Claim 4 on the blocks: MP and VC at ×1.05 SSPH's time-mean E_kin, VC peaking at 1.6 s
    above SSPH's peak, holds; MP at ×0.95 (a 5 % shortfall, inside any loosened margin) does
    not."""
    blocks = plan.config["figures"]["blocks_scene"]
    shape = lambda t: 0.1 + np.exp(-((t - 1.6) / 0.3) ** 2)

    def kinetic(mp_factor):
        return lambda run, t: shape(t) * (1.0 if run.scene != blocks or run.method == "none"
                                          else mp_factor if run.method == "micropolar" else 1.05)
    c = verdicts(plan, tmp_path / "a", kinetic=kinetic(1.05), radius_loss=lambda r: r)[4]
    assert c["verdict"] == HOLDS, c["evidence"]
    c = verdicts(plan, tmp_path / "b", kinetic=kinetic(0.95), radius_loss=lambda r: r)[4]
    mp = by_method(c)["MP"]
    assert mp["verdict"] == FAILS and "×0.95" in mp["evidence"], mp
    assert c["verdict"] == FAILS


def test_claim2_judges_the_window_not_the_whole_run(plan, tmp_path):
    """Enstrophy that falls with α and ν_t over the first half and rises over the second
    (the window, t ≥ 0.5 T): holds; the whole-run means fall with α and ν_t and would not."""
    order = lambda run, t: np.where(t < 2.0, 3.0 - 2.0 * param(run), 1.0 + param(run))
    c = verdicts(plan, tmp_path, enstrophy=order, radius_loss=lambda r: r)[2]
    assert c["verdict"] == HOLDS, c["evidence"]


def test_claim3_fails_for_a_vc_far_calmer_than_mp(plan, tmp_path):
    vc_calm = lambda run, t: (0.1 if run.method == "velocity_correction" else 1.0) + 0 * t
    c = verdicts(plan, tmp_path, enstrophy=vc_calm, radius_loss=lambda r: r)[3]
    assert c["verdict"] == FAILS and "= 0.1 " in c["evidence"], c["evidence"]


def _late_curves(mp, vc):
    """kinetic(run, t) on the blocks: SSPH e^−t; MP and VC from the given shapes."""
    def kinetic(run, t):
        return {"none": np.exp(-t), "micropolar": mp(t), "velocity_correction": vc(t)}[run.method]
    return kinetic


def test_claim5_mp_equilibrium_and_vc_decay(plan, tmp_path):
    """The late window is the last 25 % (t ≥ 3 s). MP flat there at ×6 SSPH's late mean after
    decaying before it, VC at ×2 SSPH: holds. MP decaying throughout (slope −1 1/s), or VC
    staying high (×8): does not hold."""
    flat_late = lambda t: 4.0 * np.exp(-np.minimum(t, 3.0))
    decaying = lambda t: 4.0 * np.exp(-t)
    twice = lambda t: 2.0 * np.exp(-t)
    high = lambda t: 5.0 * np.exp(-np.minimum(t, 3.0))
    c = verdicts(plan, tmp_path / "a", kinetic=_late_curves(flat_late, twice),
                 radius_loss=lambda r: r)[5]
    assert c["verdict"] == HOLDS, c["evidence"]
    c = verdicts(plan, tmp_path / "b", kinetic=_late_curves(decaying, twice),
                 radius_loss=lambda r: r)[5]
    mp = by_method(c)["MP"]
    assert mp["verdict"] == FAILS and "d ln E/dt = -1 " in mp["evidence"], mp
    c = verdicts(plan, tmp_path / "c", kinetic=_late_curves(flat_late, high),
                 radius_loss=lambda r: r)[5]
    vc = by_method(c)["VC"]
    assert vc["verdict"] == FAILS, vc


def test_claim5_vc_that_stops_decaying_does_not_decay_like_ssph(plan, tmp_path):
    """Both methods face the same two measures. VC flat at 0.06 J over the late window,
    ×1.9 SSPH's late mean (inside rest_ratio = 3) while SSPH still decays at −1 1/s: VC's
    ratio part holds, its slope part (0 against ≤ −1 + 0.1) does not, and so the claim."""
    c = verdicts(plan, tmp_path, radius_loss=lambda r: r,
                 kinetic=_late_curves(lambda t: 4.0 * np.exp(-np.minimum(t, 3.0)),
                                      lambda t: 0.06 + 0 * t))[5]
    parts = {p["name"].split(": ")[-1]: p for p in c["parts"] if p["name"].startswith("VC")}
    assert parts["late E_kin"]["verdict"] == HOLDS, parts["late E_kin"]["evidence"]
    assert parts["late slope"]["verdict"] == FAILS, parts["late slope"]["evidence"]
    assert parts["late slope"]["value"]["median"] == pytest.approx(0.0, abs=1e-9)
    assert c["verdict"] == FAILS


# --- ensembles: a verdict must survive a perturbation of the initial state ------------------

def _blocks_energy(mp_factor):
    """kinetic(run, t): on the blocks SSPH's curve, VC at ×1.05 and MP at mp_factor(run)."""
    def kinetic(run, t):
        base = 0.1 + np.exp(-((t - 1.6) / 0.3) ** 2)
        factor = {"none": 1.0, "velocity_correction": 1.05}.get(run.method) or mp_factor(run)
        return base * factor
    return kinetic


def test_a_spread_that_straddles_the_threshold_is_inconclusive(plan, tmp_path):
    """MP's time-mean E_kin at ×0.97, 0.99, 1.01, 1.03, 1.05 SSPH's over the five members,
    seeds 1-5 (each member against the SSPH run of its own seed): claim 4's MP part is
    inconclusive, its median ×1.01 and spread 0.97–1.05 reported; all five at ×1.01–1.09:
    holds; all at ×0.91–0.99: does not hold. The as-built run (seed 0, here at ×0.95, ×0.99
    and ×0.89) is shown beside them and does not decide."""
    assert {len(v) for v in plan.members.values()} == {5}
    for shift, want in ((0.95, INCONCLUSIVE), (0.99, HOLDS), (0.89, FAILS)):
        c = verdicts(plan, tmp_path / str(shift), radius_loss=lambda r: r,
                     kinetic=_blocks_energy(lambda run: shift + 0.02 * run.seed))[4]
        mp = by_method(c)["MP"]
        assert mp["verdict"] == want and mp["members"] == 5 and mp["measured"] == 5, mp
        assert mp["value"]["min"] == pytest.approx(shift + 0.02, rel=1e-9)
        assert mp["value"]["max"] == pytest.approx(shift + 0.10, rel=1e-9)
        assert mp["value"]["median"] == pytest.approx(shift + 0.06, rel=1e-9)
        assert f"×{shift:g}" in mp["as_built"], mp["as_built"]
        assert c["verdict"] == want, c["evidence"]         # VC's parts hold throughout


def test_a_diverged_member_never_enters_the_spread(plan, tmp_path):
    """Member 2 of the compared VC run on the blocks blows up at 2.5 s (its runaway mean would
    be far above SSPH's): VC's part of claim 4 is judged on the other four (×1.05 each), its
    spread is theirs, and the evidence names the diverged member. Three of five diverged
    leave fewer than half measured: not measurable. The as-built run diverging alone changes
    nothing in the members' verdict."""
    blocks = plan.config["figures"]["blocks_scene"]
    kinetic = _blocks_energy(lambda run: 1.05)
    c = verdicts(plan, tmp_path / "one", radius_loss=lambda r: r, kinetic=kinetic,
                 diverged=_divergence_at(blocks, "velocity_correction", 0.4, 2.5, seeds={2}))[4]
    vc = [p for p in c["parts"] if p["name"].startswith("VC") and "SSPH" in p["name"]][0]
    assert vc["verdict"] == HOLDS and vc["members"] == 5 and vc["measured"] == 4, vc
    assert vc["value"]["max"] == pytest.approx(1.05, rel=1e-9), vc["value"]
    assert "1 not measured" in vc["evidence"] and "diverged at t = 2.5 s" in vc["evidence"]
    c = verdicts(plan, tmp_path / "three", radius_loss=lambda r: r, kinetic=kinetic,
                 diverged=_divergence_at(blocks, "velocity_correction", 0.4, 2.5,
                                         seeds={1, 3, 5}))[4]
    vc = [p for p in c["parts"] if p["name"].startswith("VC") and "SSPH" in p["name"]][0]
    assert vc["verdict"] == NA and vc["measured"] == 2, vc
    assert c["verdict"] == NA
    c = verdicts(plan, tmp_path / "built", radius_loss=lambda r: r, kinetic=kinetic,
                 diverged=_divergence_at(blocks, "velocity_correction", 0.4, 2.5, seeds={0}))[4]
    vc = [p for p in c["parts"] if p["name"].startswith("VC") and "SSPH" in p["name"]][0]
    assert vc["verdict"] == HOLDS and vc["measured"] == 5 and "diverged" in vc["as_built"], vc


def test_members_disagreeing_on_a_series_make_claim2_inconclusive(plan, tmp_path):
    """Claim 2 pairs member k of every grid run (the same seed): enstrophy rising with α in
    members 1-3 and falling in members 4-5 is inconclusive, not holds."""
    tunnel = plan.config["figures"]["tunnel_scene"]
    ens = lambda run, t: 1.0 + (param(run) if run.seed < 4 or run.scene != tunnel
                                else -0.5 * param(run)) + 0 * t
    c = verdicts(plan, tmp_path, enstrophy=ens, radius_loss=lambda r: r)[2]
    parts = {p["name"].split(" (")[0]: p for p in c["parts"]}
    assert parts["VC enstrophy rises"]["verdict"] == INCONCLUSIVE, parts
    assert parts["VC enstrophy rises"]["holds"] == 3
    assert c["verdict"] == INCONCLUSIVE


def test_the_other_resolution_is_judged_and_a_flip_is_flagged(plan, tmp_path):
    """The coarse runs (checks.resolution) are judged as a study of their own: enstrophy that
    rises with α and ν_t at the study's resolution and falls at the coarse one gives claim 2
    'holds' with the other resolution 'does not hold', flagged as differing."""
    ens = lambda run, t: 1.0 + (param(run) if run.group != "coarse" else -0.5 * param(run)) + 0 * t
    c = verdicts(plan, tmp_path, enstrophy=ens, radius_loss=lambda r: r)[2]
    entry = c["readings"][0]
    assert entry["verdict"] == HOLDS
    other = entry["other_resolution"]
    assert other["verdict"] == FAILS and other["differs"] and other["scale"] == "ci", other
    assert all(p["members"] == 1 for p in other["parts"])
    assert all(path.startswith("checks/coarse/") for p in other["parts"] for path in p["runs"])
