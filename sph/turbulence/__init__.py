"""Registry of turbulence treatments, 'none' first. A method is one module (a TurbulenceModel
subclass carrying its parameters, label, symbol, primary parameter and colour) plus one line
in METHODS below; the engine, the CLI and the whole study read everything from here.

Methods outside the package: the modules named in the environment variable SPH_PLUGINS
(comma-separated, importable) are imported when this package loads; each calls register().
"""
import importlib
import os

from ..schema import ConfigError, Key, shown
from . import micropolar, none, velocity_correction

METHODS = [
    none.MODEL,
    micropolar.MODEL,
    velocity_correction.MODEL,
]

REGISTRY = {}      # canonical name -> class, in registration order
ALIASES = {}       # alias -> canonical name


def register(cls):
    """Add a method class; ConfigError if its name or an alias is taken."""
    for name in (cls.name, *cls.aliases):
        if name in REGISTRY or name in ALIASES:
            raise ConfigError(f"turbulence method {cls.__name__}: the name {name!r} is taken")
    REGISTRY[cls.name] = cls
    for a in cls.aliases:
        ALIASES[a] = cls.name
    return cls


for _cls in METHODS:
    register(_cls)
for _module in filter(None, (m.strip() for m in os.environ.get("SPH_PLUGINS", "").split(","))):
    importlib.import_module(_module)


def canonical(name):
    """Full method name for a name or alias; ConfigError if unknown."""
    name = ALIASES.get(name, name)
    if name not in REGISTRY:
        allowed = sorted(REGISTRY) + sorted(ALIASES)
        raise ConfigError(f"turbulence.method: unknown method {shown(name)}; allowed: {', '.join(allowed)}")
    return name


def swept():
    """Canonical names of the methods with a primary (swept) parameter, in registry order."""
    return [n for n, cls in REGISTRY.items() if cls.primary]


def owner(key):
    """Canonical name of the first method that has the parameter key, or None."""
    return next((n for n, cls in REGISTRY.items() if key in cls.PARAMS), None)


def param_schema(chosen=None):
    """Schema of the `turbulence` scene table: the method and the chosen method's parameters
    (None: every method's, for listings; a key two methods share is listed once)."""
    schema = {"method": Key("str", "none", "turbulence treatment",
                            choices=list(REGISTRY) + list(ALIASES))}
    for name, cls in REGISTRY.items():
        if chosen is None or name == chosen:
            for key, spec in cls.PARAMS.items():
                schema.setdefault(key, spec)
    return schema


def check_keys(table):
    """A raw `turbulence` table may only give the chosen method's parameters; returns the
    chosen method's canonical name (None if the method is not a name: validation says so)."""
    name = table.get("method", "none")
    if not isinstance(name, str):
        return None
    chosen = canonical(name)
    own = REGISTRY[chosen].PARAMS
    for key in table:
        if key == "method" or key in own:
            continue
        other = owner(key)
        if other is not None:
            raise ConfigError(f"turbulence.{key}: a parameter of {other}, not of the chosen "
                              f"method {chosen}; allowed for {chosen}: "
                              f"{', '.join(own) or 'no parameters'}")
    return chosen


def own_params(table):
    """The validated `turbulence` table reduced to the method and its own parameters."""
    cls = REGISTRY[canonical(table["method"])]
    return {"method": cls.name, **{k: table[k] for k in cls.PARAMS}}


def create(table, capacity):
    """Instantiate the method named in a validated `turbulence` table."""
    cls = REGISTRY[canonical(table["method"])]
    params = {k: table[k] for k in cls.PARAMS}
    return cls(params, capacity)
