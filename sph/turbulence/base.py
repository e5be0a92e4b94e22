"""Interface every turbulence treatment implements (one module each, one registry line)."""


class TurbulenceModel:
    """A method owns its per-particle state (e.g. angular velocity ω) and parameters."""

    name = "none"
    PARAMS = {}          # key -> sph.schema.Key, validated as scene keys under `turbulence.`
    has_omega = False

    def __init__(self, params, capacity):
        self.params = params
        self.omega = None

    def apply(self, st):
        """Non-pressure stage, before viscosity: may add to st.a and change st.v / own state."""

    def reset(self, lo, hi):
        """Particles lo..hi-1 were just emitted: their state starts at rest."""
        if self.omega is not None:
            self.omega[lo:hi] = 0.0

    def permute(self, order, n):
        """Reorder per-particle state: new i <- old order[i] for i < n (order has length n)."""
        if self.omega is not None:
            self.omega[:n] = self.omega[order[:n]]

    def state_arrays(self):
        """Arrays to checkpoint."""
        return {} if self.omega is None else {"omega": self.omega}
