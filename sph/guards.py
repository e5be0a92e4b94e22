"""Divergence guards: each check raises Diverged, with the reason, once a run has left the
physical range (docs/methods.md §1.9). The run then ends as `diverged`, its curve kept."""
import math

import numpy as np


class Diverged(Exception):
    """The run left the physical range; carries the reason."""


# The speed bound is SPEED_FACTOR × v_ref. v_ref is the fastest a particle moves if it starts at
# the scene's fastest speed and converts the whole height the scene spans into kinetic energy;
# SSPH's fastest particle (a splash jet) reached 2.1 v_ref on the tunnel (47.6 m/s) and on the
# blocks (31.7 m/s) and 1.0 v_ref on the dam break (default scale, measured): 3 leaves room for
# every splash SSPH makes and stops a runaway before its rows leave the physical range far
# behind (the former 10 v_ref let tunnel runs feed seconds of 40-190 m/s flow into the claims).
SPEED_FACTOR = 3.0


def reference_speed(st, emitter):
    """v_ref = √(v0² + 2|g|H) (m/s), v0 the larger of the initial max |v| and the inflow
    speed U, H the height the particles (fluid and solids) span; at least 10⁻³ m/s."""
    pts = np.concatenate([st.x[:st.n], st.xb]) if len(st.xb) else st.x[:st.n]
    g = float(np.linalg.norm(st.gravity))
    H = float(np.ptp(pts[:, 1])) if len(pts) else 0.0
    v0 = float(np.sqrt((st.v[:st.n] ** 2).sum(axis=1).max())) if st.n else 0.0
    u = emitter.speed if emitter else 0.0
    return max(math.sqrt(max(v0, u) ** 2 + 2 * g * H), 1e-3)


def fluid_domain(st, removal):
    """Where fluid may be without a removal box: the solids' bounding box grown by two
    supports, open upwards (against gravity) and along periodic axes; None = anywhere."""
    if removal is not None or not len(st.xb):
        return None
    lo = st.xb.min(axis=0) - 2 * st.support
    hi = st.xb.max(axis=0) + 2 * st.support
    up = int(np.argmax(-st.gravity)) if np.any(st.gravity) else -1
    if up >= 0:
        hi[up] = np.inf
    lo[st.periodic] = -np.inf
    hi[st.periodic] = np.inf
    return lo, hi


def check_positions(lo, hi, domain):
    """The fluid's bounding box lo–hi is finite and inside the domain (fluid_domain)."""
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise Diverged("non-finite particle position")
    if domain is not None and (np.any(lo < domain[0]) or np.any(hi > domain[1])):
        raise Diverged(f"fluid left the domain bounded by the solids (fluid spans "
                       f"{np.round(lo, 3).tolist()}–{np.round(hi, 3).tolist()} m)")


def check_grid(lo, hi, cell, max_cells):
    """A neighbour grid over lo–hi stays below max_cells cells."""
    if np.prod(np.maximum((hi - lo) / cell, 1.0)) > max_cells:
        raise Diverged(f"particles left the domain (grid would exceed {max_cells} cells)")


def check_speed(vmax, limit):
    """The fastest particle is finite and below the scene's speed bound."""
    if not math.isfinite(vmax):
        raise Diverged("non-finite velocity")
    if vmax > limit:
        raise Diverged(f"max speed {vmax:.4g} m/s exceeded the bound {limit:.4g} m/s")


def check_time_step(dt, vmax, min_time_step):
    """The CFL step is not below the scene's floor."""
    if dt < min_time_step:
        raise Diverged(f"time step {dt:.3g} s fell below min_time_step {min_time_step:.3g} s "
                       f"(max speed {vmax:.3g} m/s)")
