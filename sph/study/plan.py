"""The study's runs, from the workflow config (validated against sph.study.config_schema).

A run is (scene, method, turbulence params, scene overrides) and lives in a directory
results/<study>/<group path>/<scene>/<method>/<tag>/ where tag names the params, e.g.
``profile=free_vortex__relax_factor=0.4`` (keys sorted) or ``baseline`` for `none`.
Study runs go to runs/, their ensemble members beside them (the tag ends in ``seed=k``),
the checks (claims 1 and 7, the other resolution) to checks/<name>/, the reference curves
to checks/reference/.
"""
import copy
import dataclasses
from dataclasses import dataclass, field

from ..schema import ConfigError, key_name, shown, validate
from .config_schema import CONFIG_SCHEMA

SWEEPS = ("tradeoff", "extremes")       # accuracy against cost; stability: each small and full
VARIANTS = ("small", "full")           # small: inside the default study; full: its own target
_VC = "velocity_correction"   # the method whose runs come in readings of eq. 8
GROUP_DIRS = {"study": "runs", "members": "runs", "identity": "checks/identity",
              "radius": "checks/radius", "coarse": "checks/coarse", "reference": "checks/reference",
              **{f"{s}_{v}": f"checks/{s}_{v}" for s in SWEEPS for v in VARIANTS}}
# the runs the claims and figures read: members are the study runs' ensemble members (seed
# k > 0), coarse the study judged again at the other resolution (checks.resolution)
REPORT_GROUPS = ("study", "members", "identity", "radius", "coarse")


@dataclass
class Run:
    group: str                 # study | identity | radius | reference
    scene: str
    method: str                # canonical method name
    params: dict               # turbulence key -> value
    overrides: list = field(default_factory=list)   # [(dotted scene key, value)], in order
    tag: str = ""
    entry: str = ""            # sweeps: the scene entry's id (its figure and answers)
    seed: int = 0              # ensemble member (group members): the scene's seed

    @property
    def path(self):
        """Directory relative to the results root."""
        return f"{GROUP_DIRS[self.group]}/{self.scene}/{self.method}/{self.tag}"

    @property
    def label(self):
        """Short human label: 'none', 'VC α=0.4 (literal)', 'MP ν_t=0.2'."""
        return run_label(self.method, self.params)

    def scene_overrides(self):
        """Every (dotted key, value) given to load_scene, the turbulence params last."""
        return list(self.overrides) + [(f"turbulence.{k}", v) for k, v in sorted(self.params.items())]

    def as_dict(self):
        return {"group": self.group, "scene": self.scene, "method": self.method,
                "params": dict(self.params), "overrides": [list(kv) for kv in self.overrides],
                "tag": self.tag, "path": self.path, "label": self.label, "entry": self.entry,
                "seed": self.seed}

    @classmethod
    def from_dict(cls, d):
        return cls(d["group"], d["scene"], d["method"], dict(d["params"]),
                   [tuple(kv) for kv in d["overrides"]], d["tag"], d.get("entry", ""),
                   d.get("seed", 0))


def _method_class(method):
    from .. import turbulence
    return turbulence.REGISTRY.get(method)


def label_of(method):
    """A method's short label (its registry class's), or its name if not registered."""
    cls = _method_class(method)
    return cls.label if cls else method


def primary_of(method):
    """(swept parameter key, symbol) of a method, or (None, None)."""
    cls = _method_class(method)
    return (cls.primary, cls.symbol) if cls and cls.primary else (None, None)


def color_of(method):
    cls = _method_class(method)
    return cls.color if cls else None


def swept_methods():
    """The registered methods with a swept parameter (every method but none), in order."""
    from .. import turbulence
    return turbulence.swept()


def fmt_value(v):
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, (int, float)):
        return f"{v:g}"
    return str(v)


# between a tag's key=value items: a comma would split the run's wildcard in Snakemake's
# --target-jobs (how a cluster job names its job), and "__" needs no quoting in a shell
TAG_SEPARATOR = "__"


def make_tag(method, params, extra=()):
    items = [f"{k}={fmt_value(v)}" for k, v in sorted(params.items())] + list(extra)
    if not items:
        return "baseline"
    tag = TAG_SEPARATOR.join(items)
    bad = set(tag) & set("/ \t\n\\'\"")
    if bad:
        raise ConfigError(f"params {shown(params)}: values may not contain {shown(''.join(sorted(bad)))}")
    return tag


def run_label(method, params):
    name = label_of(method)
    if not params:
        return name
    key, sym = primary_of(method)
    parts = []
    if key in params:
        parts.append(f"{sym}={fmt_value(params[key])}")
    rest = [fmt_value(v) if isinstance(v, str) else f"{k}={fmt_value(v)}"
            for k, v in sorted(params.items()) if k != key]
    text = name + (" " + " ".join(parts) if parts else "")
    if rest:
        text += " (" + ", ".join(rest) + ")"
    return text


def _product(params):
    """Every combination of the grid's values: {key: [v, ...]} -> [{key: v}, ...]."""
    combos = [{}]
    for key, values in params.items():
        values = values if isinstance(values, list) else [values]
        combos = [{**c, key: v} for c in combos for v in values]
    return combos


def _dotted(overrides):
    return [(k, copy.deepcopy(v)) for k, v in (overrides or {}).items()]


@dataclass
class Plan:
    runs: dict                 # path -> Run (insertion order = report order)
    skipped: list              # [{scene, method, params, reason, where}]
    config: dict
    members: dict = field(default_factory=dict)   # study run path -> [members' paths, seed 1..]
    member: int = 0            # the view: member k of every study run that has one
    study_group: str = "study"  # the view: "coarse" judges the study at the other resolution
    resolved: dict = field(default_factory=dict, repr=False)  # path -> resolved scene (checked)

    def view(self, member=0, study_group="study"):
        """The same plan seen through member k (seed k) of every run with an ensemble (the
        others as they are), or with the other resolution's runs as the study."""
        return dataclasses.replace(self, member=member, study_group=study_group)

    def member_of(self, run):
        """The view's member of a run: seed `member` if it has one, else the run itself."""
        if self.member == 0 or run is None:
            return run
        paths = self.members.get(run.path, ())
        return self.runs[paths[self.member - 1]] if self.member <= len(paths) else run

    def ensemble(self, run):
        """A run's ensemble members, seeds 1 .. N ([] without an ensemble)."""
        return [self.runs[p] for p in self.members.get(run.path, ())]

    def study(self, scene=None):
        return [self.member_of(r) for r in self.runs.values() if r.group == self.study_group
                and (scene is None or r.scene == scene)]

    def group(self, name):
        return [r for r in self.runs.values() if r.group == name]

    def find(self, group, scene, method, **params):
        """The run of group/scene/method whose params (a param it does not give: the method's
        default) equal the given ones (first match); study runs as the view sees them."""
        for r in self.runs.values():
            if r.group == group and r.scene == scene and r.method == method and \
                    all(_same(param_value(r, k), v) for k, v in params.items()):
                return self.member_of(r) if group == self.study_group else r
        return None

    def baseline(self, scene, group=None):
        return self.find(group or self.study_group, scene, "none")


def param_value(run, key):
    """A run's turbulence parameter: its own value, else the method's default (None if the
    method has no such parameter or is not registered)."""
    if key in run.params:
        return run.params[key]
    cls = _method_class(run.method)
    spec = cls.PARAMS.get(key) if cls else None
    return spec.default if spec is not None else None


def _same(a, b):
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return abs(a - b) <= 1e-12 * max(1.0, abs(a), abs(b))
    return a == b


def study_results(config):
    """The study's results folder, relative to the working directory: results/<study>/."""
    return f"results/{config['study']}"


def validate_config(config, check=True):
    """The workflow's entry point (workflows/rules/common.smk) and the tests': check config
    against CONFIG_SCHEMA (sph.study.config_schema), fill its defaults in place, then plan the
    runs (build_plan). Returns the Plan; raises ConfigError with one line naming the key."""
    if not isinstance(config, dict):
        raise ConfigError(f"config: expected a table of keys, got {type(config).__name__}")
    filled = validate(CONFIG_SCHEMA, config, "")
    config.clear()
    config.update(filled)
    return build_plan(config, check=check)


def build_plan(config, check=True):
    """Every run of the study (config already validated, defaults filled).

    check: load each run's scene (scale preset, overrides, method params) now, so that a bad
    scene key or value stops the workflow before any job starts; the message names the
    config entry. Methods the engine does not register stop it too, unless
    missing_methods is 'skip' (they are then listed in plan.skipped and in the report).
    """
    from .. import turbulence
    runs, skipped, resolved = {}, [], {}
    skip_missing = config["missing_methods"] == "skip"

    def add(group, scene, method, params, overrides, where, extra_tag=(), check=check, entry=""):
        try:
            canon = turbulence.canonical(method)
        except ConfigError as e:
            # reference curves are made for the methods this build has (the manifest says
            # which); the study itself follows missing_methods
            if skip_missing or group == "reference":
                skipped.append({"group": group, "scene": scene, "method": method,
                                "params": params, "where": where,
                                "reason": f"method {shown(method)} is not registered in this build"})
                return None
            raise ConfigError(f"{where}: {e}") from None
        if canon == "none":
            params = {}
        run = Run(group, scene, canon, dict(params), list(overrides),
                  make_tag(canon, params, extra_tag), entry)
        if run.path in runs:
            return runs[run.path]
        if check:
            resolved[run.path] = _check_run(run, where)
        runs[run.path] = run
        return run

    scale = [("scale", config["scale"])]
    for n, sc in enumerate(config["scenes"]):
        ov = scale + _dotted(sc.get("overrides"))
        add("study", sc["name"], "none", {}, ov, f"scenes.{n} ({key_name(sc['name'])})")
        for g, entry in enumerate(config["grid"]):
            for combo in _product(entry["params"]):
                add("study", sc["name"], entry["method"], combo, ov, f"grid.{g} ({key_name(entry['method'])})")
    names = [sc["name"] for sc in config["scenes"]]
    for n, ex in enumerate(config["extra_runs"]):
        where = f"extra_runs.{n}"
        if ex["scene"] not in names:
            raise ConfigError(f"{where}.scene: {shown(ex['scene'])} is not one of the study's scenes "
                              f"({', '.join(names)})")
        sc = config["scenes"][names.index(ex["scene"])]
        add("study", ex["scene"], ex["method"], ex.get("params", {}),
            scale + _dotted(sc.get("overrides")), where)

    members = _ensemble_members(config, runs, add)
    res = config["checks"]["resolution"]
    if res["enabled"]:
        entries = {sc["name"]: sc for sc in config["scenes"]}
        for run in claim_settings(Plan(dict(runs), [], config), readings=None):
            ov = [("scale", res["scale"])] + _dotted(entries[run.scene].get("overrides")) + \
                _dotted(res["overrides"]) + _unframed(config, run.scene)
            add("coarse", run.scene, run.method, run.params, ov,
                f"checks.resolution (scene {key_name(run.scene)})")

    idc = config["checks"]["identity"]
    if idc["enabled"]:
        ov = [("scale", idc["scale"])] + _dotted(idc.get("overrides"))
        add("identity", idc["scene"], "none", {}, ov, "checks.identity")
        for method in swept_methods():
            key, _ = primary_of(method)
            add("identity", idc["scene"], method, {key: 0.0}, ov, "checks.identity")
    rad = config["checks"]["radius"]
    if rad["enabled"]:
        for r in rad["radii"]:
            ov = [("scale", rad["scale"])] + _dotted(rad.get("overrides")) + [("particle_radius", r)]
            add("radius", rad["scene"], "none", {}, ov, "checks.radius",
                extra_tag=(f"particle_radius={fmt_value(r)}",))
    ref = config["references"]
    for n, sc in enumerate(ref["scenes"]):
        ov = [("scale", ref["scale"])] + _dotted(sc.get("overrides"))
        for m in ref["methods"]:
            add("reference", sc["name"], m["method"], m.get("params", {}), ov,
                f"references.scenes.{n} ({key_name(sc['name'])})")

    for sweep in SWEEPS:
        for variant in VARIANTS:
            _sweep_runs(config[sweep][variant], f"{sweep}_{variant}", add, check)

    plan = Plan(runs, skipped, config, members, resolved=resolved)
    if check:
        _check_figures(plan)
    return plan


def claim_settings(plan, readings):
    """The study runs claims 2-6 read: on the tunnel scene the none run and every grid series
    (claims 2-3), on the blocks scene the none run and the compared runs (claims 4-5), each
    under every given reading of eq. 8 (None: every reading the study ran). These get an
    ensemble (ensemble.readings) and are run again at the other resolution (every reading)."""
    cfg = plan.config
    if readings is None:
        readings = list(dict.fromkeys(param_value(r, "reading") for r in plan.study()
                                      if param_value(r, "reading") is not None))
    tunnel, blocks = cfg["figures"]["tunnel_scene"], cfg["figures"]["blocks_scene"]
    out = [plan.baseline(tunnel), plan.baseline(blocks)]
    for method in swept_methods():
        key, _ = primary_of(method)
        compare = cfg["figures"]["compare"].get(method, {})
        cls = _method_class(method)
        pins = [{"reading": r} for r in readings] if "reading" in cls.PARAMS else [{}]
        for pin in pins:
            fixed = {**{k: v for k, v in compare.items() if k != key}, **pin}
            out += [r for _, r in grid_series(plan, tunnel, method, fixed) if r.method == method]
            out.append(plan.find("study", blocks, method, **{**compare, **pin}))
    seen = {}
    for r in out:
        if r is not None:
            seen.setdefault(r.path, r)
    return list(seen.values())


def _unframed(config, scene):
    """No frames for a member or other-resolution run of a scene whose frames no claim reads
    (only the tunnel's roughness, claims 2-3, comes from frames; Figures 1 and 4 draw seed 0)."""
    return [] if scene == config["figures"]["tunnel_scene"] else [("frames.fps", 0.0)]


def _ensemble_members(config, runs, add):
    """Add members 1 .. members (seeds) of every ensemble setting; returns {path: [member
    paths]}. The as-built run (seed 0) is not a member: its unperturbed lattice is a special
    state (docs/methods.md §6.1)."""
    ens = config["ensemble"]
    if ens["members"] == 0:
        return {}
    plan = Plan(dict(runs), [], config)
    members = {}
    for run in claim_settings(plan, ens["readings"]):
        members[run.path] = []
        for k in range(1, ens["members"] + 1):
            m = add("members", run.scene, run.method, run.params,
                    run.overrides + [("seed", k), ("perturbation", ens["perturbation"])]
                    + _unframed(config, run.scene),
                    f"ensemble (member {k} of {run.path})", extra_tag=(f"seed={k}",), check=False)
            m.seed = k
            members[run.path].append(m.path)
    return members


def sweep_settings(axes, design):
    """The axis settings of a sweep: [{dotted key: value}] in order. one_at_a_time: the first
    value of every axis (the base), then each other value with the rest at the base;
    product: every combination."""
    if not axes:
        return [{}]
    if design == "product":
        return _product(axes)
    base = {k: v[0] for k, v in axes.items()}
    out = [base]
    for k, values in axes.items():
        out += [{**base, k: v} for v in values[1:]]
    return out


def _sweep_runs(cfg, group, add, check):
    """The runs of one sweep (tradeoff or extremes, small or full): every scene × method
    combination × axis setting. The tag names the axis values, e.g.
    ``relax_factor=0.4__cfl_factor=0.5__particle_radius=0.0156``.

    check: each scene is loaded once per axis setting (with the entry's first method) and
    once per method combination (at the base setting), not once per product: bad values still stop the
    workflow before any job starts, and planning stays fast."""
    if not cfg["enabled"]:
        return
    ids = [entry_id(sc) for sc in cfg["scenes"]]
    for n, sc in enumerate(cfg["scenes"]):
        where = f"{group.replace('_', '.')}.scenes.{n} ({key_name(sc['name'])})"
        if ids[n] in ids[:n]:
            raise ConfigError(f"{where}.id: {shown(ids[n])} also names entry {ids.index(ids[n])}; "
                              f"allowed: a distinct id per entry (two entries of one scene "
                              f"need ids)")
        settings = sweep_settings(sweep_axes(cfg, sc), cfg["design"])
        ov = [("scale", cfg["scale"])] + _dotted(sc["overrides"])
        prefix = () if ids[n] == sc["name"] else (f"entry={ids[n]}",)
        checked = set()        # the settings loaded once already
        for m in sc["methods"] or cfg["methods"]:
            for combo in _product(m["params"]):
                for k, setting in enumerate(settings):
                    extra = prefix + tuple(f"{a}={fmt_value(v)}" for a, v in setting.items())
                    add(group, sc["name"], m["method"], combo, ov + list(setting.items()),
                        where, extra_tag=extra, check=check and (k == 0 or k not in checked),
                        entry=ids[n])
                    checked.add(k)


def entry_id(scene_entry):
    """A sweep scene entry's id: its own, else the scene's name."""
    return scene_entry["id"] or scene_entry["name"]


def sweep_axes(cfg, scene_entry):
    """The axes of one scene entry of a sweep: its own, then the shared ones it does not set."""
    return {**scene_entry["axes"],
            **{k: v for k, v in cfg["axes"].items() if k not in scene_entry["axes"]}}


def _check_run(run, where):
    """The run's resolved scene; a bad key or value is a ConfigError naming the entry."""
    from ..scenes import load_scene
    try:
        return load_scene(run.scene, run.scene_overrides(), method=run.method)
    except ConfigError as e:
        raise ConfigError(f"{where}: run {key_name(run.path)}: {e}") from None


def _check_figures(plan):
    cfg = plan.config
    names = [sc["name"] for sc in cfg["scenes"]]
    for key in ("tunnel_scene", "blocks_scene"):
        scene = cfg["figures"][key]
        if scene not in names:
            raise ConfigError(f"figures.{key}: {shown(scene)} is not one of the study's scenes "
                              f"({', '.join(names)})")
    from .. import turbulence
    for method in cfg["figures"]["compare"]:
        if method not in turbulence.REGISTRY and cfg["missing_methods"] != "skip":
            raise ConfigError(f"figures.compare.{method}: not a registered method's full name; "
                              f"allowed: {', '.join(turbulence.REGISTRY)}")


def load_run_scene(run, plan=None):
    """The resolved scene table of a run (as the simulation job sees it); the plan's own copy
    where it checked the run."""
    if plan is not None and run.path in plan.resolved:
        return plan.resolved[run.path]
    from ..scenes import load_scene
    return load_scene(run.scene, run.scene_overrides(), method=run.method)


def vc_readings(plan):
    """The readings of eq. 8 among the study's VC runs (a run that names none: the default),
    the compared one first; [None] without VC runs (every claim is then judged once)."""
    found = []
    for r in plan.study():
        reading = param_value(r, "reading") if r.method == _VC else None
        if reading is not None and reading not in found:
            found.append(reading)
    if not found:
        return [None]
    compared = plan.config["figures"]["compare"].get(_VC, {}).get("reading", found[0])
    return sorted(found, key=lambda x: (x != compared, found.index(x)))


def with_reading(plan, reading):
    """The plan whose compared VC run (figures.compare) is the one of this reading of eq. 8
    (None: the plan as it is)."""
    if reading is None:
        return plan
    cfg = copy.deepcopy(plan.config)
    cfg["figures"]["compare"].setdefault(_VC, {})["reading"] = reading
    return dataclasses.replace(plan, config=cfg)


def panel_families(plan):
    """[(method, plan view, title, reading)]: one panel per swept method, VC once per reading
    of eq. 8 that the study ran (the claims are judged under each)."""
    out = []
    for method in swept_methods():
        for reading in (vc_readings(plan) if method == _VC else [None]):
            out.append((method, with_reading(plan, reading),
                        label_of(method) + (f" ({reading})" if reading else ""), reading))
    return out


def compare_runs(plan, scene):
    """[none, then each swept method in registry order (MP, VC)] runs (None where absent) that
    Figures 4 and 5 compare."""
    return [plan.baseline(scene)] + [compared_run(plan, scene, m) for m in swept_methods()]


def compared_run(plan, scene, method):
    """The study run of a method that the figures and claims compare (figures.compare)."""
    return plan.find(plan.study_group, scene, method,
                     **plan.config["figures"]["compare"].get(method, {}))


def grid_series(plan, scene, method, fixed=None):
    """[(value, run)] along the method's primary parameter, value 0 = the none run.

    fixed: other params the runs must match (e.g. the VC profile); by default the values
    of figures.compare for that method.
    """
    key, _ = primary_of(method)
    if key is None:
        return []
    if fixed is None:
        fixed = {k: v for k, v in plan.config["figures"]["compare"].get(method, {}).items()
                 if k != key}
    out = []
    base = plan.baseline(scene)
    if base is not None:
        out.append((0.0, base))
    for r in plan.study(scene):
        if r.method == method and key in r.params and \
                all(_same(param_value(r, k), v) for k, v in fixed.items()):
            out.append((float(r.params[key]), r))
    out.sort(key=lambda t: t[0])
    return out


# the pyvista renders (sph.study.render) and the scene each draws (a figures key)
RENDER_SCENE = {"figure1": "tunnel_scene", "figure4": "blocks_scene",
                "surface_tunnel": "tunnel_scene", "surface_blocks": "blocks_scene"}


@dataclass(frozen=True)
class FigureSpec:
    """One matplotlib figure of the study: its key (rules, report), kind, file and scene."""
    key: str
    kind: str                  # figure5 | claims_tunnel | grid | profiles | cost | radius
    file: str                  # under results/<study>/figures/
    scene: str = None
    quantity: str = None       # grid figures: kinetic_energy | enstrophy


GRID_QUANTITIES = {"kinetic_energy": "energy", "enstrophy": "enstrophy"}


def figure_key(kind, scene=None, quantity=None):
    """The key of a figure: its kind, and for the grids the quantity and scene."""
    return kind if kind != "grid" else f"grid_{GRID_QUANTITIES[quantity]}_{scene}"


def figure_specs(plan):
    """Every matplotlib figure of the study: the one place their keys and files are made."""
    specs = [FigureSpec(k, k, f"{k}.png") for k in ("figure5", "claims_tunnel", "profiles",
                                                      "cost", "radius")]
    for sc in plan.config["scenes"]:
        for quantity, short in GRID_QUANTITIES.items():
            specs.append(FigureSpec(figure_key("grid", sc["name"], quantity), "grid",
                                    f"{short}_{sc['name']}.png", sc["name"], quantity))
    return specs

