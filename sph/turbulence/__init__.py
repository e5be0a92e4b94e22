"""Registry of turbulence treatments; 'none' first. A new method = one module + one line here."""
from ..schema import ConfigError, Key
from . import micropolar, none, velocity_correction

REGISTRY = {
    "none": none.MODEL,
    "micropolar": micropolar.MODEL,
    "velocity_correction": velocity_correction.MODEL,
}
ALIASES = {"ssph": "none", "mp": "micropolar", "vc": "velocity_correction"}


def canonical(name):
    """Full method name for a name or alias; ConfigError if unknown."""
    name = ALIASES.get(name, name)
    if name not in REGISTRY:
        allowed = sorted(REGISTRY) + sorted(ALIASES)
        raise ConfigError(f"turbulence.method: unknown method {name!r}; allowed: {', '.join(allowed)}")
    return name


def param_schema():
    """Schema of the `turbulence` scene table: the method and every method's parameters."""
    schema = {"method": Key("str", "none", "turbulence treatment",
                            choices=list(REGISTRY) + list(ALIASES))}
    for cls in REGISTRY.values():
        for key, spec in cls.PARAMS.items():
            schema[key] = spec
    return schema


def create(table, capacity):
    """Instantiate the method named in a validated `turbulence` table."""
    cls = REGISTRY[canonical(table["method"])]
    params = {k: table[k] for k in cls.PARAMS}
    return cls(params, capacity)
