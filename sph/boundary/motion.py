"""Prescribed motion of solids: falling blocks (docs/methods.md §5.1). No two-way coupling:
the fluid does not push back."""
import math

import numpy as np


def fall_drop(body, t, g, gap):
    """How far a `motion: fall` body has fallen by time t (m): ½gt² until its bottom is gap
    (m) above its floor, then that distance; and its time of rest (s)."""
    drop = max(body["min"][1] - (body["floor"] + gap), 0.0)
    t_stop = math.sqrt(2 * drop / g) if g > 0 else math.inf
    tt = min(t, t_stop)
    return 0.5 * g * tt * tt, t_stop


class FallingSolids:
    """Boundaries with `motion: fall`: y(t) = y0 − ½gt², v = −gt, until the bottom is
    `gap`·d above the floor (room for one layer of water at rest density, which a sampled
    solid cannot expel), then at rest. Empty (false) when the scene has none."""

    def __init__(self, boundaries, body, xb, spacing, gravity, gap):
        self.bodies = [(n, b) for n, b in enumerate(boundaries) if b.get("motion") == "fall"]
        self.selections = [np.flatnonzero(body == n) for n, _ in self.bodies]
        self.y0 = [xb[sel, 1].copy() for sel in self.selections]   # heights at t = 0 (m)
        self.spacing, self.gap = spacing, gap
        self.g = -float(gravity[1])

    def __bool__(self):
        return bool(self.bodies)

    def update(self, st, t):
        """Positions and velocities of the falling solids' particles at time t."""
        g = self.g
        for (_, b), sel, y0 in zip(self.bodies, self.selections, self.y0):
            dy, t_stop = fall_drop(b, t, g, self.gap * self.spacing)
            st.xb[sel, 1] = y0 - dy
            st.v_b[sel, 1] = -g * t if t < t_stop else 0.0

    def max_speed(self, st):
        return float(np.abs(st.v_b[:, 1]).max()) if self else 0.0
