"""The paper's claims (docs/methods.md §6), each judged from the study's numbers.

Every claim gets a verdict — holds, does not hold, inconclusive, not measurable — and the
numbers it rests on. Each part of a claim compares one number with a threshold (the config's
`claims` table, defaults in sph.study.config_schema), once per ensemble member: member k of
every setting starts from the same seeded perturbation (seed k), so a claim is judged on
matched sets of runs. A part holds (does not hold) only if every measured member holds (does
not); members that disagree make it inconclusive; a member whose run diverged or did not
finish is not measured, and fewer than half the members measured make the part not
measurable. The as-built runs (seed 0, the unperturbed lattice) are judged beside them, and
alone for a part that reads a run without an ensemble. A claim of several parts does not hold if a part does not hold, and is otherwise
inconclusive, then not measurable, if a part is. The claims are judged again, one run per
setting, at the other resolution (checks.resolution).
"""
import copy
import dataclasses
import math
import statistics
from pathlib import Path

import numpy as np
import pandas as pd

from ..schema import ConfigError
from .plan import (compared_run, fmt_value, grid_series, label_of, load_run_scene, primary_of,
                   swept_methods, vc_readings, with_reading)

# the paper's claims 3-6 are about these two methods (registry names)
MP, VC = "micropolar", "velocity_correction"

HOLDS, FAILS, INCONCLUSIVE, NA = "holds", "does not hold", "inconclusive", "not measurable"


def combine(parts):
    verdicts = [p["verdict"] for p in parts]
    if not parts:
        return NA
    for v in (FAILS, INCONCLUSIVE, NA):
        if v in verdicts:
            return v
    return HOLDS


def part(name, verdict, evidence, value=None, runs=(), measure=""):
    """One part of a claim: its verdict, the evidence text, the number compared with the
    threshold (value; measure names it and the test) and the runs it was read from."""
    if value is not None and not math.isfinite(value):
        value = None
    runs = [r for r in runs if r is not None]
    return {"name": name, "verdict": verdict, "evidence": evidence, "value": value,
            "measure": measure, "runs": [r.path for r in runs],
            "labels": {r.path: r.label for r in runs}}


def ensemble_part(members, as_built):
    """One part judged over its ensemble members (the same part from each member's runs;
    members that read the same runs counted once), beside the as-built run's (seed 0). A part
    no member measured with its own runs is the as-built run's alone."""
    seen, ps = set(), []
    for p in members:
        key = tuple(p["runs"])
        if key not in seen:
            seen.add(key)
            ps.append(p)
    if not ps:
        return {**as_built, "members": 1, "measured": int(as_built["verdict"] in (HOLDS, FAILS)),
                "holds": int(as_built["verdict"] == HOLDS), "as_built": as_built["evidence"],
                "value": _spread([as_built["value"]] if as_built["verdict"] in (HOLDS, FAILS)
                                 and as_built["value"] is not None else [])}
    first, n = ps[0], len(ps)
    measured = [p for p in ps if p["verdict"] in (HOLDS, FAILS)]
    holds = sum(p["verdict"] == HOLDS for p in measured)
    if len(measured) < (n + 1) // 2 or not measured:
        verdict = NA
    else:
        verdict = HOLDS if holds == len(measured) else FAILS if holds == 0 else INCONCLUSIVE
    vals = sorted(p["value"] for p in measured if p["value"] is not None)
    measure = next((p["measure"] for p in measured if p["measure"]), first["measure"])
    out = {**first, "verdict": verdict, "measure": measure, "members": n,
           "measured": len(measured), "holds": holds, "value": _spread(vals),
           "as_built": f"{as_built['evidence']} ({as_built['verdict']})"}
    tally = f"{n} members: {holds} hold, {len(measured) - holds} do not"
    na = [p for p in ps if p["verdict"] not in (HOLDS, FAILS)]
    if na:
        reasons = list(dict.fromkeys(p["evidence"] for p in na))
        tally += f", {len(na)} not measured ({'; '.join(reasons[:2])}" + \
            (f"; and {len(reasons) - 2} more" if len(reasons) > 2 else "") + ")"
    common = [path for path in first["runs"] if all(path in p["runs"] for p in ps)]
    if common:
        names = [first["labels"][path] for path in common]
        tally += "; the same run in every member: " + ", ".join(names[:3]) + \
            (f" and {len(names) - 3} more" if len(names) > 3 else "")
    out["tally"] = tally
    spread = (f"; {measure or 'value'} median {fmt(out['value']['median'])} (min "
              f"{fmt(vals[0])}, max {fmt(vals[-1])})") if vals else ""
    out["evidence"] = f"{tally}{spread}; as built (seed 0): {out['as_built']}"
    return out


def _spread(vals):
    vals = sorted(vals)
    return {"median": statistics.median(vals), "min": vals[0], "max": vals[-1]} if vals else None


def aggregate(per_member, as_built):
    """[[part, ...] per member] and the as-built run's [part, ...] -> the parts judged over
    the members, in the as-built run's order (then any part only a member has)."""
    names, by = [], {}
    for parts in [as_built] + per_member:
        for p in parts:
            if p["name"] not in by:
                names.append(p["name"])
                by[p["name"]] = []
    for parts in per_member:
        for p in parts:
            by[p["name"]].append(p)
    built = {p["name"]: p for p in as_built}
    return [ensemble_part(by[name], built.get(name) or
                          {**by[name][0], "verdict": NA, "value": None,
                           "evidence": "not a part of the as-built runs' judgement"})
            for name in names]


class Data:
    """The tables, indexed by run path."""

    def __init__(self, plan, energy, runs, surface, results):
        self.plan, self.results = plan, Path(results)
        self.energy = {p: g.sort_values("time") for p, g in energy.groupby("path")}
        self.runs = {r["path"]: r for r in runs.to_dict("records") if isinstance(r["path"], str)
                     and r["path"]}
        self.surface = {p: g.sort_values("time") for p, g in surface.groupby("path")} \
            if len(surface) else {}

    def view(self, plan):
        """The same tables read through another view of the plan (a member, the coarse runs)."""
        other = copy.copy(self)
        other.plan = plan
        return other

    def status(self, run):
        return self.runs.get(run.path, {}).get("status", "missing") if run else "not planned"

    def series(self, run):
        if run is None:
            return None
        return self.energy.get(run.path)

    def note(self, run):
        row = self.runs.get(run.path, {})
        if row.get("status") == "diverged":
            return f" [{run.label} diverged at t = {row.get('end_time_reached', math.nan):.3g} s]"
        return ""

    def unusable(self, runs):
        """Why these runs cannot enter an average, or '': a run that diverged (its last rows
        are the blow-up up to the guard, not flow), or one that did not complete."""
        why = []
        for run in runs:
            status = self.status(run)
            if status == "diverged":
                row = self.runs[run.path]
                why.append(f"{run.label} diverged at t = {fmt(row.get('end_time_reached'))} s")
            elif status != "completed":
                why.append(f"{run.label} {status}")
        return "; ".join(why) + (" (a run that blew up is not averaged)" if why else "")


def specific_enstrophy(df, row):
    """½⟨|∇×v|²⟩ over the fluid (1/s²): the enstrophy column per unit fluid mass."""
    volume = float(row.get("fluid_volume_factor") or 1.0) * (2 * float(row["particle_radius"])) ** 3
    mass = float(row.get("density0") or 1000.0) * volume
    return df["enstrophy"] / (df["n_fluid"].clip(lower=1) * mass)


def late_mean(t, y, start):
    """Mean of y over t ≥ start, skipping NaN rows (the engine writes NaN enstrophy for a row
    taken right after an emitted layer appears)."""
    m = (t >= start - 1e-12) & np.isfinite(y)
    return float(np.mean(y[m])) if m.any() else math.nan


def monotone(values):
    return all(b > a for a, b in zip(values, values[1:]))


def smallest_rise(values):
    """min of consecutive ratios b/a (> 1 exactly when the positive values rise)."""
    ratios = [b / a if a > 0 else math.nan for a, b in zip(values, values[1:])]
    return min(ratios) if ratios and all(math.isfinite(r) for r in ratios) else math.nan


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}"


def member_count(plan):
    """The number of ensemble members (seeds 1 .. N; 0 without an ensemble)."""
    return max((len(v) for v in plan.members.values()), default=0)


def _judge_claim(claim, data, plan, members):
    """A claim's parts over the ensemble members of the plan's view, beside the as-built
    runs'. A part that reads a run with no ensemble is left out of the member views (its
    member would pair perturbed runs with an as-built one) and stands on the as-built runs."""
    def judge(k):
        return claim.judge(data.view(plan.view(member=k, study_group=plan.study_group)),
                           plan.config)
    ensembled = {p for paths in plan.members.values() for p in paths}
    per_member = [[p for p in judge(k) if all(path in ensembled for path in p["runs"])]
                  for k in range(1, members + 1)]
    return aggregate(per_member, judge(0))


def evaluate(plan, energy, runs, surface, results):
    """Every claim, judged once per reading of eq. 8 that the study ran (the VC runs of
    figures, grids and claims 2–5 are then those of that reading), over the ensemble's
    members, and again at the other resolution (checks.resolution: one run per setting);
    the top-level verdict is the compared reading's (figures.compare)."""
    data = Data(plan, energy, runs, surface, results)
    members = member_count(plan)
    coarse = plan.config["checks"]["resolution"]["enabled"] and bool(plan.group("coarse"))
    out = []
    for claim in CLAIMS:
        entries = []
        for reading in vc_readings(plan):
            p = with_reading(plan, reading)
            parts = _judge_claim(claim, data, p, members)
            entry = {"reading": reading, "verdict": combine(parts), "parts": parts,
                     "evidence": "; ".join(f"{q['name']}: {q['evidence']}" for q in parts)}
            if claim.resolved:
                other = _judge_claim(claim, data, p.view(study_group="coarse"), 0) if coarse else []
                entry["other_resolution"] = resolution_entry(entry["verdict"], other, plan)
            entries.append(entry)
        first = entries[0]
        see = [k.format(tunnel=plan.config["figures"]["tunnel_scene"]) for k in claim.see]
        out.append({"id": claim.id, "claim": claim.text, "figures": see,
                    "explanation": claim.explain(plan.config), "by_reading": claim.by_reading,
                    "verdict": first["verdict"], "parts": first["parts"],
                    "evidence": first["evidence"], "readings": entries})
    return out


def resolution_entry(verdict, parts, plan):
    """The other resolution's verdict of a claim, and whether it differs from the study's."""
    if not parts:
        return {"verdict": NA, "parts": [], "scale": None, "differs": False,
                "evidence": "checks.resolution is disabled"}
    other = combine(parts)
    decided = (HOLDS, FAILS)
    return {"verdict": other, "parts": parts, "scale": plan.config["checks"]["resolution"]["scale"],
            "differs": verdict in decided and other in decided and other != verdict,
            "evidence": "; ".join(f"{q['name']}: {q['evidence']}" for q in parts)}


# --- 1: identity ---------------------------------------------------------------------------

def claim1(data, cfg):
    plan = data.plan
    idc = plan.config["checks"]["identity"]
    if not idc["enabled"]:
        return [part("identity check", NA, "checks.identity is disabled")]
    base = plan.baseline(idc["scene"], group="identity")
    parts = []
    for method in swept_methods():
        key, sym = primary_of(method)
        name = f"{label_of(method)} {sym} = 0"
        run = plan.find("identity", idc["scene"], method, **{key: 0.0})
        if run is None or base is None or data.status(run) == "missing" or \
                data.status(base) == "missing":
            parts.append(part(name, NA, f"{label_of(method)} not run in this build",
                              runs=[base, run]))
            continue
        a = (data.results / base.path / "energy.csv").read_bytes()
        b = (data.results / run.path / "energy.csv").read_bytes()
        if a == b:
            n = len(a.splitlines()) - 1
            parts.append(part(name, HOLDS, f"energy.csv identical byte for byte to none's "
                                           f"({n} rows, {idc['scene']})", runs=[base, run]))
        else:
            ea, eb = data.series(base), data.series(run)
            k = min(len(ea), len(eb))
            ka, kb = ea["kinetic_energy"].to_numpy()[:k], eb["kinetic_energy"].to_numpy()[:k]
            rel = float(np.max(np.abs(ka - kb)) / max(np.max(np.abs(ka)), 1e-300))
            parts.append(part(name, FAILS, f"energy.csv differs from none's; max |ΔE_kin| / "
                                           f"max E_kin = {fmt(rel)}", rel, [base, run],
                              "max |ΔE_kin| / max E_kin"))
    return parts


# --- 2, 3: turbulence grows / equally violent ----------------------------------------------

def _window_metrics(data, run, start_frac):
    """(specific enstrophy mean, roughness mean or nan) over t ≥ start_frac·T of the run."""
    df = data.series(run)
    if df is None or not len(df):
        return math.nan, math.nan
    row = data.runs[run.path]
    t = df["time"].to_numpy()
    start = start_frac * float(row.get("end_time") or t[-1])
    ens = late_mean(t, specific_enstrophy(df, row).to_numpy(), start)
    s = data.surface.get(run.path)
    rough = math.nan
    if s is not None and len(s):
        rough = late_mean(s["time"].to_numpy(), s["roughness"].to_numpy(), start)
    return ens, rough


RISE = "smallest step ratio (rises: > 1)"


def claim2(data, cfg):
    scene = cfg["figures"]["tunnel_scene"]
    w = cfg["claims"]["window_start"]
    parts = []
    for method in swept_methods():
        key, sym = primary_of(method)
        series = grid_series(data.plan, scene, method)
        runs = [r for _, r in series]
        series = [(v, r) for v, r in series if data.series(r) is not None]
        name = f"{label_of(method)} enstrophy rises ({scene})"
        framed = any(r.path in data.surface for r in runs)
        rough_name = f"{label_of(method)} roughness rises ({scene})"

        def na(why):
            parts.append(part(name, NA, why, runs=runs))
            if framed:
                parts.append(part(rough_name, NA, why, runs=runs))
        if len(series) < 2 or all(v == 0 for v, _ in series):
            na(f"fewer than two {label_of(method)} runs with {sym} ≥ 0 finished")
            continue
        if bad := data.unusable(r for _, r in series):
            na(bad)
            continue
        m = [_window_metrics(data, r, w) for _, r in series]
        vals = ", ".join(fmt_value(v) for v, _ in series)
        ens = [a for a, _ in m]
        notes = "".join(data.note(r) for _, r in series)
        if not all(math.isfinite(x) for x in ens):
            na(f"{sym} = {vals}: no enstrophy rows for t ≥ {w:g}·T in "
               + ", ".join(r.label for (_, r), x in zip(series, ens) if not math.isfinite(x)))
            continue
        parts.append(part(name, HOLDS if monotone(ens) else FAILS,
                          f"{sym} = {vals}: ½⟨|∇×v|²⟩ for t ≥ {w:g}·T = "
                          + ", ".join(fmt(x) for x in ens) + " 1/s²" + notes,
                          smallest_rise(ens), runs, RISE))
        if not framed:
            continue
        rough = [b for _, b in m]
        if all(math.isfinite(x) for x in rough):
            parts.append(part(rough_name, HOLDS if monotone(rough) else FAILS,
                              f"{sym} = {vals}: surface roughness for t ≥ {w:g}·T = "
                              + ", ".join(fmt(100 * x) for x in rough) + " cm"
                              + ("" if monotone(rough) else " (does not rise)"),
                              smallest_rise(rough), runs, RISE))
        else:
            parts.append(part(rough_name, NA, "roughness not measurable (no frames in the "
                                              "window)", runs=runs))
    return parts


def claim3(data, cfg):
    scene = cfg["figures"]["tunnel_scene"]
    w, x = cfg["claims"]["window_start"], cfg["claims"]["similar_ratio"]
    mp, vc = (compared_run(data.plan, scene, m) for m in (MP, VC))
    if vc is None or mp is None or data.series(vc) is None or data.series(mp) is None:
        return [part(f"VC vs MP ({scene})", NA, "the compared VC or MP run is missing "
                                                "(figures.compare)", runs=[vc, mp])]
    name = f"enstrophy {vc.label} / {mp.label}"
    framed = vc.path in data.surface or mp.path in data.surface
    similar = f"ratio (similar: within [{fmt(1 / x)}, {fmt(x)}])"
    if bad := data.unusable([vc, mp]):
        return [part(name, NA, bad, runs=[vc, mp])] + \
            ([part("roughness ratio", NA, bad, runs=[vc, mp])] if framed else [])
    ev, mv = _window_metrics(data, vc, w), _window_metrics(data, mp, w)
    ratio = ev[0] / mv[0] if mv[0] > 0 else math.nan
    if not math.isfinite(ratio):
        parts = [part(name, NA, f"no positive enstrophy for t ≥ {w:g}·T ({fmt(ev[0])} / "
                                f"{fmt(mv[0])} 1/s²)", runs=[vc, mp])]
    else:
        parts = [part(name, HOLDS if 1 / x <= ratio <= x else FAILS,
                      f"{fmt(ev[0])} / {fmt(mv[0])} 1/s² = {fmt(ratio)} (similar: within "
                      f"[{fmt(1 / x)}, {fmt(x)}])" + data.note(vc) + data.note(mp),
                      ratio, [vc, mp], similar)]
    if framed:
        if math.isfinite(ev[1]) and math.isfinite(mv[1]) and mv[1] > 0:
            rr = ev[1] / mv[1]
            parts.append(part("roughness ratio", HOLDS if 1 / x <= rr <= x else FAILS,
                              f"{fmt(100 * ev[1])} / {fmt(100 * mv[1])} cm = {fmt(rr)}",
                              rr, [vc, mp], similar))
        else:
            parts.append(part("roughness ratio", NA, "no roughness in the window",
                              runs=[vc, mp]))
    return parts


# --- 4, 5: falling blocks energy ------------------------------------------------------------

def claim4(data, cfg):
    scene = cfg["figures"]["blocks_scene"]
    lo, hi = cfg["claims"]["peak_time"]
    none = data.plan.baseline(scene)
    mp, vc = (compared_run(data.plan, scene, m) for m in (MP, VC))
    if none is None or data.series(none) is None:
        return [part("energy", NA, f"no finished none run of {scene}", runs=[none])]
    if bad := data.unusable([none]):
        return [part("energy", NA, bad, runs=[none])]
    base = data.series(none)
    e0 = float(np.mean(base["kinetic_energy"]))
    parts = []
    for run, short in ((mp, "MP"), (vc, "VC")):
        name = f"{run.label} > SSPH" if run is not None else f"{short} > SSPH"
        if run is None or data.series(run) is None:
            parts.append(part(name, NA, f"no finished {short} run of {scene}", runs=[none, run]))
            continue
        if bad := data.unusable([run]):
            parts.append(part(name, NA, bad, runs=[none, run]))
            continue
        e = float(np.mean(data.series(run)["kinetic_energy"]))
        ratio = e / e0 if e0 > 0 else math.nan
        parts.append(part(name, HOLDS if e > e0 else FAILS,
                          f"time-mean E_kin {fmt(e)} J vs SSPH {fmt(e0)} J (×{fmt(ratio)})"
                          + data.note(run), ratio, [none, run], "× SSPH's time-mean (> 1)"))
    for name in ("VC peak time", "VC peak height"):
        if vc is None or data.series(vc) is None:
            parts.append(part(name, NA, f"no finished VC run of {scene}", runs=[none, vc]))
        elif bad := data.unusable([vc]):
            parts.append(part(name, NA, bad, runs=[none, vc]))
    if len(parts) > 2:
        return parts
    df = data.series(vc)
    t, ek = df["time"].to_numpy(), df["kinetic_energy"].to_numpy()
    if t[-1] < hi:
        why = f"the run ends at {fmt(t[-1])} s, before the peak window [{lo:g}, {hi:g}] s closes"
        return parts + [part(n, NA, why, runs=[none, vc]) for n in ("VC peak time",
                                                                     "VC peak height")]
    i = int(np.argmax(ek))
    peak0 = float(base["kinetic_energy"].max())
    t0 = float(base["time"].to_numpy()[int(np.argmax(base["kinetic_energy"].to_numpy()))])
    height = ek[i] / peak0 if peak0 > 0 else math.nan
    parts.append(part("VC peak time", HOLDS if lo <= t[i] <= hi else FAILS,
                      f"max E_kin at t = {fmt(t[i])} s (window [{lo:g}, {hi:g}] s); SSPH's at "
                      f"{fmt(t0)} s" + block_events(none), float(t[i]), [none, vc],
                      f"time of the maximum, s (in [{lo:g}, {hi:g}])"))
    parts.append(part("VC peak height", HOLDS if ek[i] > peak0 else FAILS,
                      f"max E_kin {fmt(ek[i])} J vs SSPH's max {fmt(peak0)} J (×{fmt(height)})",
                      height, [none, vc], "× SSPH's maximum (> 1)"))
    return parts


def _scene_of(run):
    """The run's resolved scene table, or None for a scene this build cannot load."""
    try:
        return load_run_scene(run)
    except ConfigError:
        return None


def block_events(run):
    """'; the blocks enter the water at t = a s and stop at the floor at b s' for a scene with
    falling solids (y = y0 − ½gt² from rest), from its resolved table; '' otherwise."""
    scene = _scene_of(run)
    if scene is None:
        return ""
    g = float(np.linalg.norm(scene["gravity"]))
    falling = [b for b in scene["boundaries"] if b.get("motion") == "fall"]
    if not falling or not scene["fluid_blocks"] or g <= 0:
        return ""
    d = 2 * scene["particle_radius"]
    top = max(f["max"][1] for f in scene["fluid_blocks"] if f["type"] == "box")
    bottom = min(b["min"][1] for b in falling)
    floor = min(b["floor"] for b in falling) + 2 * d
    enter = math.sqrt(2 * max(bottom - top, 0.0) / g)
    stop = math.sqrt(2 * max(bottom - floor, 0.0) / g)
    return f"; the blocks enter the water at t = {fmt(enter)} s and stop at the floor at {fmt(stop)} s"


def _late(df, frac):
    t, e = df["time"].to_numpy(), df["kinetic_energy"].to_numpy()
    start = t[-1] * (1 - frac)
    m = (t >= start - 1e-12) & np.isfinite(e)
    mean = float(np.mean(e[m])) if m.any() else math.nan
    slope = math.nan
    if m.sum() >= 3 and np.all(e[m] > 0):
        slope = float(np.polyfit(t[m], np.log(e[m]), 1)[0])
    return start, mean, slope


def claim5(data, cfg):
    """MP keeps moving: late mean ≥ equilibrium_ratio × SSPH's and slope ≥ equilibrium_slope;
    VC decays like SSPH: late mean ≤ rest_ratio × SSPH's and slope ≤ SSPH's +
    |equilibrium_slope| (the same two measures for both methods)."""
    c = cfg["claims"]
    scene = cfg["figures"]["blocks_scene"]
    none = data.plan.baseline(scene)
    mp, vc = (compared_run(data.plan, scene, m) for m in (MP, VC))
    if none is None or data.series(none) is None:
        return [part("late time", NA, f"no finished none run of {scene}", runs=[none])]
    if bad := data.unusable([none]):
        return [part("late time", NA, bad, runs=[none])]
    start, e0, s0 = _late(data.series(none), c["late_fraction"])
    if start < c["min_late_start"]:
        return [part("late time", NA, f"the late window starts at {fmt(start)} s, before "
                                      f"{c['min_late_start']:g} s (run too short)", runs=[none])]
    tol = abs(c["equilibrium_slope"])
    tests = {  # method: (short, ratio test, its text, slope test, its text)
        MP: ("equilibrium", lambda r: r >= c["equilibrium_ratio"], f"≥ ×{c['equilibrium_ratio']:g}",
             lambda s: s >= c["equilibrium_slope"], f"≥ {c['equilibrium_slope']:g} 1/s"),
        VC: ("decays", lambda r: r <= c["rest_ratio"], f"≤ ×{c['rest_ratio']:g}",
             lambda s: s <= s0 + tol, f"≤ SSPH's {fmt(s0)} + {tol:g} 1/s"),
    }
    parts = []
    for run, method in ((mp, MP), (vc, VC)):
        short, ok_ratio, ratio_text, ok_slope, slope_text = tests[method]
        label = run.label if run is not None else label_of(method)
        names = (f"{label} {short}: late E_kin", f"{label} {short}: late slope")
        if run is None or data.series(run) is None:
            parts += [part(n, NA, f"no finished {label_of(method)} run", runs=[none, run])
                      for n in names]
            continue
        if bad := data.unusable([run]):
            parts += [part(n, NA, bad, runs=[none, run]) for n in names]
            continue
        _, em, sm = _late(data.series(run), c["late_fraction"])
        ratio = em / e0 if e0 > 0 else math.nan
        parts.append(part(names[0], HOLDS if math.isfinite(ratio) and ok_ratio(ratio) else FAILS,
                          f"late mean E_kin (t ≥ {fmt(start)} s) {fmt(em)} J = ×{fmt(ratio)} "
                          f"SSPH's {fmt(e0)} J (needs {ratio_text})" + data.note(run), ratio,
                          [none, run], f"× SSPH's late mean ({ratio_text})"))
        if math.isfinite(sm):
            parts.append(part(names[1], HOLDS if ok_slope(sm) else FAILS,
                              f"d ln E/dt = {fmt(sm)} 1/s (needs {slope_text})", sm, [none, run],
                              f"d ln E/dt, 1/s ({slope_text})"))
        else:
            parts.append(part(names[1], NA, "no positive late E_kin to fit", runs=[none, run]))
    return parts


# --- 6: cost ---------------------------------------------------------------------------------

# the engine times the turbulence method's stage alone under this name (sph/simulate.py PHASES)
TURBULENCE_PHASE = "phase_turbulence_us"


def _finite(x):
    try:
        return math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def extra_cost(data, run):
    """Extra time per step of run's turbulence phase over its scene's none run, as a fraction
    of the step: p_run/(T_run − p_run) − p_none/(T_none − p_none), where p is the phase's and
    T the whole step's time per fluid-particle step. Dividing each run by its own remaining
    step time cancels a machine slowed down by other jobs (runs share the cores)."""
    base = data.plan.baseline(run.scene)
    if base is None or base.path not in data.runs or run.path not in data.runs:
        return math.nan
    b, r = data.runs[base.path], data.runs[run.path]

    def share(row):
        phases = [float(v) for k, v in row.items() if k.startswith("phase_") and _finite(v)]
        p = float(row[TURBULENCE_PHASE]) if _finite(row.get(TURBULENCE_PHASE)) else math.nan
        rest = sum(phases) - p
        return p / rest if rest > 0 else math.nan

    return share(r) - share(b)


def claim6(data, cfg):
    limit = cfg["claims"]["negligible_cost"]
    per = {}
    for run in data.plan.study():
        if run.method in swept_methods():
            x = extra_cost(data, run)
            if math.isfinite(x):
                per.setdefault(run.method, []).append((x, run))
    if VC not in per:
        return [part("VC cost per step", NA, "no finished VC run with a none run of the same "
                                             f"scene (and a {TURBULENCE_PHASE} column)"),
                whole_run_cost(data, cfg)]
    xs = per[VC]
    worst = max(xs, key=lambda t: t[0])
    ev = (f"VC's turbulence phase adds {fmt(100 * np.median([x for x, _ in xs]))} % (median), "
          f"{fmt(100 * worst[0])} % (worst, {worst[1].scene} {worst[1].label}) to the rest of "
          f"the step, over SSPH's share, in {len(xs)} runs (negligible: ≤ {100 * limit:g} %)")
    for method in swept_methods():
        if method == VC:
            continue
        ev += (f"; {label_of(method)} adds {fmt(100 * np.median([x for x, _ in per[method]]))} % "
               f"(median)" if method in per else f"; {label_of(method)} not measured")
    return [part("VC cost per step", HOLDS if worst[0] <= limit else FAILS, ev, worst[0],
                 [r for _, r in xs], f"worst extra share of the step (≤ {limit:g})"),
            whole_run_cost(data, cfg)]


def cpu_ratio(data, run):
    """(CPU time of run's loop / its scene's none run's, steps ratio), or a reason string:
    time to solution, every phase, extra iterations and extra steps included. CPU time over
    every thread counts the work done, not the time spent waiting for a busy host."""
    base = data.plan.baseline(run.scene)
    if base is None:
        return f"no none run of {run.scene}"
    if bad := data.unusable([base, run]):
        return bad
    b, r = data.runs[base.path], data.runs[run.path]
    if not (_finite(b.get("loop_cpu_seconds")) and _finite(r.get("loop_cpu_seconds"))) or \
            float(b["loop_cpu_seconds"]) <= 0:
        return f"no loop CPU time in {run.label}'s or none's run.json"
    steps = float(r["steps"]) / float(b["steps"]) if _finite(b.get("steps")) and \
        float(b["steps"]) > 0 and _finite(r.get("steps")) else math.nan
    return float(r["loop_cpu_seconds"]) / float(b["loop_cpu_seconds"]), steps


def whole_run_cost(data, cfg):
    """Claim 6 as time to solution: the compared VC run's loop CPU time over SSPH's on the
    same scene and end time, on every study scene; the worst scene decides."""
    limit = cfg["claims"]["negligible_cost"]
    name = "VC time to solution"
    scenes = list(dict.fromkeys(r.scene for r in data.plan.study()))
    found, why, runs = [], [], []
    for scene in scenes:
        vc = compared_run(data.plan, scene, VC)
        if vc is None:
            continue
        runs += [data.plan.baseline(scene), vc]
        got = cpu_ratio(data, vc)
        if isinstance(got, str):
            why.append(f"{scene}: {got}")
            continue
        others = [r for m in swept_methods() if m != VC
                  for r in [compared_run(data.plan, scene, m)] if r is not None]
        extra = [f"{label_of(r.method)} ×{fmt(g[0])}" for r in others
                 for g in [cpu_ratio(data, r)] if not isinstance(g, str)]
        found.append((got[0] - 1, scene, got[1], extra))
    if not found or why:
        return part(name, NA, "; ".join(why) or "no compared VC run", runs=runs)
    worst = max(found)
    ev = "; ".join(f"{sc}: ×{fmt(1 + x)} SSPH's CPU time ({fmt(steps)}× its steps"
                   + (", " + ", ".join(ex) if ex else "") + ")" for x, sc, steps, ex in found)
    return part(name, HOLDS if worst[0] <= limit else FAILS,
                ev + f" (negligible: ≤ ×{1 + limit:g})", worst[0], runs,
                f"worst extra CPU time over SSPH's (≤ {limit:g})")


# --- 7: radius --------------------------------------------------------------------------------

def claim7(data, cfg):
    rad = cfg["checks"]["radius"]
    if not rad["enabled"]:
        return [part("radius check", NA, "checks.radius is disabled")]
    pts, bad = [], []
    for run in data.plan.group("radius"):
        df = data.series(run)
        if df is None:
            continue
        if data.status(run) != "completed":
            bad.append(f"r = {fmt_value(dict(run.overrides)['particle_radius'])} m "
                       f"{data.status(run)}" + data.note(run))
            continue
        r = float(data.runs[run.path]["particle_radius"])
        e = df["kinetic_energy"].to_numpy()
        loss = 1 - e[-1] / e[0] if e[0] > 0 else math.nan
        pts.append((r, loss, float(df["time"].iloc[-1]), run))
    if len(pts) < 2:
        return [part("radius check", NA, "fewer than two completed radius runs"
                     + (" (" + "; ".join(bad) + ")" if bad else ""))]
    pts.sort(key=lambda p: p[0])
    losses = [p[1] for p in pts]
    ok = monotone(losses)
    ev = ", ".join(f"r = {fmt(p[0])} m: {fmt(100 * p[1])} %" for p in pts)
    ev = f"SSPH's E_kin lost by t = {fmt(pts[0][2])} s ({rad['scene']}): " + ev
    if all(l > 0 for l in losses):
        slope = float(np.polyfit(np.log([p[0] for p in pts]), np.log(losses), 1)[0])
        ev += f"; loss ∝ r^{fmt(slope, 2)} (eq. 5: r²)"
    if bad:
        ev += "; left out: " + "; ".join(bad)
    runs = [p[3] for p in pts]
    parts = [part("loss vs radius", HOLDS if ok else FAILS, ev + " (any consistent scheme's "
                  "error grows with r: this part cannot tell eq. 5 from another cause)",
                  runs=runs)]
    k = cfg["claims"]["spin_energy_factor"]
    ratios = [(p[0], p[1] / f, f) for p in pts for f in [spin_fraction(p[3])] if f > 0]
    if len(ratios) < len(pts):
        return parts + [part("loss is eq. 5's spin energy", NA, "the scene is not a rigid "
                             "rotation of a fluid lattice", runs=runs)]
    ok = all(1 / k <= x <= k for _, x, _ in ratios)
    mean = math.exp(float(np.mean([math.log(x) for _, x, _ in ratios]))) \
        if all(x > 0 for _, x, _ in ratios) else math.nan
    parts.append(part("loss is eq. 5's spin energy", HOLDS if ok else FAILS,
                      "lost / Σ½J_iΩ² (J_i = m d²/6, the spin a particle of side d would hold) = "
                      + ", ".join(f"r = {fmt(r)} m: {fmt(100 * l, 3)} % / {fmt(100 * f, 3)} % = "
                                  f"×{fmt(x)}" for (r, x, f), l in zip(ratios, losses))
                      + f" (eq. 5 explains the loss if within ×[{fmt(1 / k)}, {fmt(k)}])",
                      mean, runs, f"geometric mean of lost / spin energy (in [{fmt(1 / k)}, "
                                  f"{fmt(k)}] at every r)"))
    return parts


def spin_fraction(run):
    """Eq. 5's energy share of a rigidly rotating lattice: Σ ½ J_i |Ω|² over Σ ½ m |Ω × x|²
    with J_i = m d²/6 (a cube of side d about any axis through its centre), the energy the
    particles' missing rotational degrees of freedom would hold; 0 if the run's scene is not
    a rigid rotation."""
    from ..scenes.build import fluid_lattice
    scene = _scene_of(run)
    if scene is None:
        return 0.0
    iv = scene["initial_velocity"]
    if iv["type"] != "rigid_rotation" or not scene["fluid_blocks"]:
        return 0.0
    d = 2 * scene["particle_radius"]
    x = np.concatenate([fluid_lattice(b, d) for b in scene["fluid_blocks"]])
    omega = np.array(iv["angular_velocity"], dtype=float)
    v2 = (np.cross(omega, x - np.array(iv["center"])) ** 2).sum(axis=1).mean()
    return float(d * d / 6 * (omega @ omega) / v2) if v2 > 0 else 0.0


@dataclasses.dataclass(frozen=True)
class Claim:
    id: int
    text: str          # the claim, in the paper's words
    see: tuple         # the report's figures and sections that show it (figure keys;
                       # "{tunnel}": the tunnel scene's name)
    judge: object      # (Data, config) -> [part, ...]
    explain: object    # config -> what the paper says, what is measured, the threshold, why
    resolved: bool = True   # judged again at the other resolution (its runs depend on it)
    by_reading: bool = True  # its runs, and so its verdict, depend on VC's reading of eq. 8


def _explain1(cfg):
    c = cfg["checks"]["identity"]
    return (f"The paper says VC with α = 0 and MP with ν_t = 0 are SSPH. Both run the "
            f"{c['scene']} scene ({c['scale']} scale, {c['overrides'].get('end_time', '')} s) "
            f"beside the none run, and their energy.csv must equal none's byte for byte: with "
            f"the parameter at 0 a model must not touch the flow at all, so even a round-off "
            f"difference fails it.")


def _explain2(cfg):
    c = cfg["claims"]
    return (f"The paper's Figure 1 shows the wake behind the hemisphere growing more turbulent "
            f"as α and ν_t rise. For every value of the grid we average two measures over the "
            f"second part of the run (t ≥ {c['window_start']:g}·T, once the inflow has filled "
            f"the channel): the specific enstrophy ½⟨|∇×v|²⟩ (1/s², half the squared "
            f"vorticity per unit fluid mass) and the free surface's roughness (the RMS of its "
            f"height about the local mean, away from the walls; cm). The claim holds if both rise at every step of the "
            f"grid (the smallest ratio of consecutive values is above 1): a strict rise is the "
            f"plainest reading of \"grows\". The figure's whiskers are the ensemble's spread; a "
            f"part whose members disagree is inconclusive.")


def _explain3(cfg):
    x = cfg["claims"]["similar_ratio"]
    vc = cfg["figures"]["compare"].get(VC, {})
    mp = cfg["figures"]["compare"].get(MP, {})
    return (f"The paper sets VC at α = {vc.get('relax_factor', '?')} beside MP at "
            f"ν_t = {mp.get('transfer_coefficient', '?')} as equally violent. We divide the "
            f"compared VC run's window means (claim 2's two measures) by the MP run's; it holds "
            f"if each ratio lies within ×[{1 / x:.3g}, {x:g}], the band drawn around MP in the "
            f"figure. ×{x:g} is our reading of \"about as violent\" for quantities that vary by "
            f"factors along the grid (the config's claims.similar_ratio).")


def _explain4(cfg):
    lo, hi = cfg["claims"]["peak_time"]
    return (f"In the paper's Figure 5 both models carry more kinetic energy than SSPH once the "
            f"blocks hit the water, and VC has a large peak near 1.6 s. We compare each "
            f"model's time-mean E_kin over the whole run with SSPH's (the dotted lines of "
            f"Figure 5; above 1 holds), and require VC's maximum to fall inside "
            f"[{lo:g}, {hi:g}] s (the yellow window: ±{(hi - lo) / 2:g} s around "
            f"{(hi + lo) / 2:g} s; the paper's text names 1.6 s but no drop height or impact "
            f"time to tie it to our scene, so the numbers state our impact times beside it) "
            f"and to exceed SSPH's maximum.")


def _explain5(cfg):
    c = cfg["claims"]
    return (f"The paper says MP settles into a dynamic equilibrium whose kinetic energy does "
            f"not decay, while VC comes to rest like SSPH. Over the last "
            f"{100 * c['late_fraction']:g} % of the run (the grey window of Figure 5; it must "
            f"start after {c['min_late_start']:g} s, once the splash is over) we take each "
            f"model's mean E_kin against SSPH's (the thick segments) and the slope of "
            f"ln E_kin. MP holds if its late mean is at least ×{c['equilibrium_ratio']:g} "
            f"SSPH's and its slope at least {c['equilibrium_slope']:g} 1/s (not decaying); VC "
            f"holds if its late mean is at most ×{c['rest_ratio']:g} SSPH's and it decays at "
            f"least as fast as SSPH less {abs(c['equilibrium_slope']):g} 1/s.")


def _explain6(cfg):
    n = cfg["claims"]["negligible_cost"]
    return (f"The paper says VC adds a negligible cost per step, unlike MP. The engine times "
            f"the turbulence stage on its own; its extra share of the step over SSPH's share "
            f"must stay ≤ {100 * n:g} % in every VC run, and the compared VC run's CPU time "
            f"for the whole run ≤ ×{1 + n:g} SSPH's on every scene (time to solution: extra "
            f"steps and solver iterations count). Timings depend on the machine and on the "
            f"jobs beside it: the verdict can change between machines.")


def _explain7(cfg):
    r = cfg["checks"]["radius"]
    k = cfg["claims"]["spin_energy_factor"]
    return (f"The paper's eq. 5 says SSPH loses rotational energy because a particle cannot "
            f"hold its own spin, so the loss grows with the particle radius r. A fluid cylinder "
            f"({r['scene']}) spins rigidly at r = {', '.join(f'{x:g}' for x in r['radii'])} m "
            f"for {r['overrides'].get('end_time', '')} s. It holds if the fraction of E_kin "
            f"lost grows with r and is within ×[{1 / k:.3g}, {k:g}] of the spin energy "
            f"Σ½J_iΩ² the particles cannot hold, eq. 5's own prediction.")


# The paper's claims, each with the function that judges it (docs/methods.md §6).
CLAIMS = [
    Claim(1, "α = 0 and ν_t = 0 equal SSPH.", ("checks",), claim1, _explain1, resolved=False,
          by_reading=False),
    Claim(2, "Turbulence grows with α and with ν_t (hemisphere tunnel: enstrophy and "
             "free-surface roughness).",
          ("claims_tunnel", "grid_enstrophy_{tunnel}", "figure1", "surface_tunnel"), claim2,
          _explain2),
    Claim(3, "VC at α = 0.4 looks about as violent as MP at ν_t = 0.2.",
          ("claims_tunnel", "figure1", "surface_tunnel"), claim3, _explain3),
    Claim(4, "Falling blocks: MP and VC both carry more kinetic energy than SSPH; VC has a "
             "large peak near t = 1.6 s.", ("figure5", "figure4", "surface_blocks"), claim4,
          _explain4),
    Claim(5, "Late time: MP settles into a dynamic equilibrium whose kinetic energy does not "
             "decay; VC decays to rest like SSPH.", ("figure5",), claim5, _explain5),
    Claim(6, "VC costs negligible extra time per step (against MP's).", ("cost",), claim6,
          _explain6, by_reading=False),
    Claim(7, "Rotational energy lost by SSPH grows with particle radius (eq. 5).",
          ("radius",), claim7, _explain7, resolved=False, by_reading=False),
]


def evaluate_files(plan, energy_csv, runs_csv, surface_csv, results):
    return evaluate(plan, pd.read_csv(energy_csv), pd.read_csv(runs_csv),
                    pd.read_csv(surface_csv), results)
