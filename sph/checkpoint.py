"""Checkpoints: everything the next step reads, so a resumed run continues bit for bit.

One file, ``checkpoint.npz``, written atomically (temp file, fsync, rename): particle arrays
(x, v, pressure warm starts, the method's state, moving solids), the grid layout (it fixes
the cell order, hence the summation order), and a JSON record of the scalars and of the
energy rows written so far. A checkpoint belongs to one resolved scene and one version of the
engine's sources: resuming with another stops with a ConfigError.
"""
import hashlib
import io
import json

import numpy as np

from .outputs import atomic_write_bytes, engine_hash
from .schema import ConfigError, one_line, shown

FORMAT = 1
NAME = "checkpoint.npz"


def scene_fingerprint(scene):
    """sha256 of the resolved scene (keys sorted), the identity a checkpoint is bound to."""
    return hashlib.sha256(json.dumps(scene, sort_keys=True, default=str).encode()).hexdigest()


def save(path, sim, record):
    """Write sim's state and the run record (a dict of JSON values) to path atomically."""
    st, n = sim.st, sim.st.n
    arrays = {key: a[:n] for key, _, a in sim.persistent_fields()}   # sph/fields.py
    if sim.falling:                                   # moving solids; static ones are rebuilt
        arrays.update(xb=st.xb, v_b=st.v_b)
    meta = {
        "format": FORMAT,
        "scene": scene_fingerprint(sim.scene),
        "engine": engine_hash(),
        "method": sim.scene["turbulence"]["method"],
        "n": n, "time": st.time, "dt": st.dt,
        "step_count": sim.step_count, "n_emitted": sim.n_emitted, "n_removed": sim.n_removed,
        "emitted_layers": sim.emitter.emitted_layers if sim.emitter else 0,
        "last": sim.last, "iteration_sums": sim.iteration_sums, "timers": sim.timers,
        "grid_bounds": [list(map(float, b)) for b in sim.grid_bounds],
        "record": record,
    }
    buf = io.BytesIO()
    np.savez(buf, meta=np.frombuffer(json.dumps(meta, default=_plain).encode(), dtype=np.uint8),
             **arrays)
    atomic_write_bytes(path, buf.getvalue())


def load(path, scene):
    """Read a checkpoint made for this scene; returns (meta, arrays)."""
    try:
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError) as e:
        raise ConfigError(f"--resume: cannot read checkpoint {shown(str(path))}: "
                          f"{one_line(e)}") from None
    meta = json.loads(arrays.pop("meta").tobytes().decode())
    if meta.get("format") != FORMAT:
        raise ConfigError(f"--resume: checkpoint {shown(str(path))} has format "
                          f"{meta.get('format')}; "
                          f"this engine reads format {FORMAT}")
    if meta.get("engine") != engine_hash():
        raise ConfigError(f"--resume: checkpoint {shown(str(path))} was made by other engine "
                          f"sources ({meta.get('engine')}, now {engine_hash()}); delete it or run "
                          f"without --resume")
    if meta["scene"] != scene_fingerprint(scene):
        raise ConfigError(f"--resume: checkpoint {shown(str(path))} was made with another scene "
                          f"config (method {meta['method']}); delete it or run without --resume")
    return meta, arrays


def matches(path, scene):
    """Whether the checkpoint at path is readable and belongs to scene."""
    try:
        load(path, scene)
    except ConfigError:
        return False
    return True


def restore(sim, meta, arrays):
    """Put a freshly built Simulation into the checkpointed state."""
    from .neighbors import Grid
    st = sim.st
    n = meta["n"]
    st.n = n
    for key, _, a in sim.persistent_fields():
        a[:n] = arrays[key]
    if "xb" in arrays:
        st.xb[:] = arrays["xb"]
        st.v_b[:] = arrays["v_b"]
    st.time, st.dt = meta["time"], meta["dt"]
    sim.step_count, sim.n_emitted, sim.n_removed = (meta["step_count"], meta["n_emitted"],
                                                    meta["n_removed"])
    if sim.emitter is not None:
        sim.emitter.emitted_layers = meta["emitted_layers"]
    sim.last.update(meta["last"])
    sim.iteration_sums.update(meta["iteration_sums"])
    sim.timers.update(meta["timers"])
    lo, hi = (np.array(b) for b in meta["grid_bounds"])
    sim.grid_bounds = (lo, hi)
    sim.grid = Grid(lo, hi, st.support, st.periodic, st.period)
    if len(st.xb):
        sim.cells_b.build(sim.grid, st.xb, len(st.xb))
    sim.lists_current = False
    return meta["record"]


def _plain(o):
    if hasattr(o, "item"):
        return o.item()
    if hasattr(o, "tolist"):
        return o.tolist()
    raise TypeError(f"not JSON: {type(o)}")
