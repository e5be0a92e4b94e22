"""A small schema: typed keys with defaults, units and ranges; unknown keys are errors."""
import copy
import math


class ConfigError(ValueError):
    """Bad input: the message names the key, the value and what is allowed."""


class Key:
    """One leaf: kind in {float, int, bool, str, vec3, bools3, any}."""

    def __init__(self, kind, default, doc="", unit="", lo=None, hi=None, lo_open=False,
                 hi_open=False, choices=None, required=False):
        self.kind, self.default, self.doc, self.unit = kind, default, doc, unit
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        self.choices, self.required = choices, required

    def allowed(self):
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        if self.lo is None and self.hi is None:
            return f"a {self.kind}"
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        lo = "-inf" if self.lo is None else repr(self.lo)
        hi = "inf" if self.hi is None else repr(self.hi)
        return f"a {self.kind} in {left}{lo}, {hi}{right}" + (f" {self.unit}" if self.unit else "")

    def check(self, path, value):
        bad = ConfigError(f"{path}: invalid value {value!r}; allowed: {self.allowed()}")
        k = self.kind
        if k == "any":
            return value
        if k == "bool":
            if not isinstance(value, bool):
                raise bad
            return value
        if k == "str":
            if not isinstance(value, str):
                raise bad
            if self.choices is not None and value not in self.choices:
                raise bad
            return value
        if k in ("vec3", "bools3"):
            if not isinstance(value, (list, tuple)) or len(value) != 3:
                raise ConfigError(f"{path}: invalid value {value!r}; allowed: a list of 3 "
                                  + ("booleans" if k == "bools3" else "numbers"))
            if k == "bools3":
                if not all(isinstance(v, bool) for v in value):
                    raise ConfigError(f"{path}: invalid value {value!r}; allowed: 3 booleans")
                return [bool(v) for v in value]
            out = []
            for v in value:
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise ConfigError(f"{path}: invalid value {value!r}; allowed: 3 finite numbers")
                out.append(float(v))
            return out
        if k == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                if isinstance(value, float) and value.is_integer():
                    value = int(value)
                else:
                    raise bad
        elif k == "float":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise bad
            value = float(value)
            if not math.isfinite(value):
                raise bad
        if self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo)):
            raise bad
        if self.hi is not None and (value > self.hi or (self.hi_open and value == self.hi)):
            raise bad
        return value


class ListOf:
    """A list of tables, each chosen by its 'type' key from variants."""

    def __init__(self, variants, doc=""):
        self.variants, self.doc = variants, doc


def validate(schema, data, path=""):
    """Return data with defaults filled; raise ConfigError on unknown keys or bad values."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path or 'scene'}: expected a table of keys, got {data!r}")
    for key in data:
        if key not in schema:
            where = f"{path}.{key}" if path else str(key)
            raise ConfigError(f"{where}: unknown key; allowed keys here: {', '.join(sorted(schema))}")
    out = {}
    for key, spec in schema.items():
        where = f"{path}.{key}" if path else key
        present = key in data
        if isinstance(spec, dict):
            out[key] = validate(spec, data.get(key), where)
        elif isinstance(spec, ListOf):
            items = data.get(key, [])
            if not isinstance(items, list):
                raise ConfigError(f"{where}: expected a list, got {items!r}")
            out[key] = []
            for n, item in enumerate(items):
                ipath = f"{where}.{n}"
                kind = item.get("type") if isinstance(item, dict) else None
                if not isinstance(kind, str) or kind not in spec.variants:
                    got = item.get("type") if isinstance(item, dict) else item
                    raise ConfigError(f"{ipath}.type: invalid value {got!r}; allowed: one of "
                                      + ", ".join(spec.variants))
                variant = dict(spec.variants[item["type"]])
                variant["type"] = Key("str", item["type"])
                out[key].append(validate(variant, item, ipath))
        else:
            if not present:
                if spec.required:
                    raise ConfigError(f"{where}: missing required key ({spec.allowed()})")
                out[key] = copy.deepcopy(spec.default)
            elif data[key] is None and spec.default is None:
                out[key] = None
            else:
                out[key] = spec.check(where, data[key])
    return out


def set_dotted(tree, dotted, value):
    """Set tree[a][b][...] = value for 'a.b...' (integers index lists)."""
    if not isinstance(dotted, str):
        raise ConfigError(f"{dotted!r}: invalid key; allowed: a dotted key name (str)")
    parts = dotted.split(".")
    node = tree
    for n, part in enumerate(parts):
        last = n == len(parts) - 1
        if isinstance(node, list):
            try:
                idx = int(part)
                node[idx]
            except (ValueError, IndexError):
                raise ConfigError(f"{dotted}: no list item {part!r}") from None
            if last:
                node[idx] = value
            else:
                node = node[idx]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            else:
                if node.get(part) is None:
                    node[part] = {}
                node = node[part]
        else:
            raise ConfigError(f"{dotted}: {'.'.join(parts[:n])} is not a table")


def describe(schema, path=""):
    """Lines 'key (unit): doc [default]' for --help."""
    lines = []
    for key, spec in schema.items():
        where = f"{path}.{key}" if path else key
        if isinstance(spec, dict):
            lines += describe(spec, where)
        elif isinstance(spec, ListOf):
            lines.append(f"{where}: list of tables with type in {', '.join(spec.variants)}")
        else:
            unit = f" [{spec.unit}]" if spec.unit else ""
            lines.append(f"{where}{unit}: {spec.doc} (default {spec.default!r}; {spec.allowed()})")
    return lines
