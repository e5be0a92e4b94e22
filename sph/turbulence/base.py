"""Interface every turbulence treatment implements (one module each, one registry line)."""


class TurbulenceModel:
    """A method owns its per-particle state (e.g. angular velocity ω) and parameters."""

    name = "none"        # canonical name (registry key, run directories, run.json)
    aliases = ()         # other accepted names (CLI, config)
    label = "none"       # short name in tables, legends and claims
    primary = None       # the swept parameter (x of the grid figures), a key of PARAMS
    symbol = None        # its symbol in labels, e.g. "α"
    color = "#333333"    # colour of its curves in every figure
    PARAMS = {}          # key -> sph.schema.Key, validated as scene keys under `turbulence.`
    FIELDS = []          # per-particle arrays (sph.fields.Field), allocated as attributes; the
    #                      engine sorts, emits and checkpoints the persistent ones (e.g. ω)

    def __init__(self, params, capacity):
        """params: the method's parameters (a missing one takes its default)."""
        self.params = {**{k: spec.default for k, spec in self.PARAMS.items()}, **params}
        self.omega = None
        for f in self.FIELDS:
            setattr(self, f.name, f.allocate(capacity))

    def start(self, st):
        """Once, after the first neighbour search and densities of a new run (not on resume)."""

    def apply(self, st):
        """Non-pressure stage, before viscosity: may add to st.a and change st.v / own state."""

    def rotational_inertia(self, st):
        """Moment of inertia per unit mass (m²) of a particle's ω in rotational_energy:
        ½ m I |ω|². Default r², the spin of the particle's own size."""
        return st.radius * st.radius
