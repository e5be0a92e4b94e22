"""A small schema: typed keys with defaults, units and ranges; unknown keys are errors.

One system for the scene files and the workflow config (sph.study.config_schema): a table
is a dict of specs; a leaf is a Key; ListOf is a list of tables chosen by their `type`;
Items is a list of one spec; MapOf is a table whose keys the user names.
"""
import copy
import math
import re


class ConfigError(ValueError):
    """Bad input: the message names the key, the value and what is allowed, on one line."""


SHOWN_MAX = 200         # characters of a quoted input kept in a message (a path fits)
_PLAIN_KEY = re.compile(r"[A-Za-z0-9_+=,/-]+")     # also a run's path (a=1,b=2/...)
_PLAIN_DOTTED = re.compile(r"[A-Za-z0-9_+-]+(\.[A-Za-z0-9_+-]+)*")


def shown(value):
    """User input as a message quotes it: its repr (a newline, tab or NUL escaped, so the
    message stays one line), cut after SHOWN_MAX characters with the full length given."""
    text = repr(value)
    if len(text) <= SHOWN_MAX:
        return text
    size = len(value) if isinstance(value, str) else len(text)
    return f"{text[:SHOWN_MAX]}... ({size} characters)"


def _named(text, pattern):
    """text bare when it is short plain text matching pattern, else shown()."""
    plain = isinstance(text, str) and len(text) <= SHOWN_MAX and pattern.fullmatch(text)
    return text if plain else shown(text)


def key_name(key):
    """A key as a message names it: bare when it is plain text (letters, digits, _ + -),
    else shown() (quoted and escaped), so that no key can break or fake a message."""
    return _named(key, _PLAIN_KEY)


def dotted_name(dotted):
    """A dotted key (`solver.density_tolerance`) as a message names it (see key_name)."""
    return _named(dotted, _PLAIN_DOTTED)


def join_key(path, key):
    """The dotted path of key inside the table at path, as a message names it."""
    return f"{path}.{key_name(key)}" if path else key_name(key)


def one_line(text):
    """A message we did not build (argparse's) with every unprintable character escaped."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def _finite_tree(value):
    """True if no float anywhere in value (nested lists and tables) is NaN or infinite."""
    if isinstance(value, dict):
        return all(_finite_tree(v) for v in value.values())
    if isinstance(value, (list, tuple)):
        return all(_finite_tree(v) for v in value)
    return not isinstance(value, float) or math.isfinite(value)


def _number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class Key:
    """One leaf: kind in {float, int, bool, str, vec3, bools3, scalar, any}.

    scalar: a finite number, a boolean, or a str (matching pattern); any: any value whose
    numbers are finite. pattern: a regular expression a str must match whole.
    """

    def __init__(self, kind, default, doc="", unit="", lo=None, hi=None, lo_open=False,
                 hi_open=False, choices=None, required=False, pattern=None):
        self.kind, self.default, self.doc, self.unit = kind, default, doc, unit
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        self.choices, self.required, self.pattern = choices, required, pattern

    def allowed(self):
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        if self.kind == "scalar":
            return "a finite number, a boolean or a str" + (
                f" matching {self.pattern}" if self.pattern else "")
        if self.kind == "any":
            return "any value with finite numbers"
        kind = ("an " if self.kind[0] in "aeiou" else "a ") + self.kind
        if self.pattern is not None:
            return f"{kind} matching {self.pattern}"
        if self.lo is None and self.hi is None:
            return kind
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        lo = "-inf" if self.lo is None else repr(self.lo)
        hi = "inf" if self.hi is None else repr(self.hi)
        return f"{kind} in {left}{lo}, {hi}{right}" + (f" {self.unit}" if self.unit else "")

    def check(self, path, value):
        bad = ConfigError(f"{path}: invalid value {shown(value)}; allowed: {self.allowed()}")
        k = self.kind
        if k == "any":
            if not _finite_tree(value):
                raise bad
            return value
        if k == "bool":
            if not isinstance(value, bool):
                raise bad
            return value
        if k == "scalar":
            if isinstance(value, bool) or (_number(value) and math.isfinite(value)):
                return value
            k = "str"
        if k == "str":
            if not isinstance(value, str):
                raise bad
            if self.choices is not None and value not in self.choices:
                raise bad
            if self.pattern is not None and not re.fullmatch(self.pattern, value):
                raise bad
            return value
        if k in ("vec3", "bools3"):
            if not isinstance(value, (list, tuple)) or len(value) != 3:
                raise ConfigError(f"{path}: invalid value {shown(value)}; allowed: a list of 3 "
                                  + ("booleans" if k == "bools3" else "numbers"))
            if k == "bools3":
                if not all(isinstance(v, bool) for v in value):
                    raise ConfigError(f"{path}: invalid value {shown(value)}; allowed: 3 booleans")
                return [bool(v) for v in value]
            out = []
            for v in value:
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise ConfigError(f"{path}: invalid value {shown(value)}; allowed: 3 finite numbers")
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


class Items:
    """A list whose entries all follow one spec (a Key, a table, an Items or a MapOf)."""

    def __init__(self, item, default=(), doc="", unit="", min_items=0, max_items=None,
                 required=False):
        self.item, self.default, self.doc, self.unit = item, list(default), doc, unit
        self.min_items, self.max_items, self.required = min_items, max_items, required

    def allowed(self):
        n = (f"{self.min_items}" if self.max_items == self.min_items else
             f"{self.min_items} or more" if self.max_items is None else
             f"{self.min_items} to {self.max_items}")
        item = self.item.allowed() if isinstance(self.item, Key) else "tables"
        return f"a list of {n} entries, each {item}"


class MapOf:
    """A table whose keys the user names (matching key_pattern), every value one spec."""

    def __init__(self, value, key_pattern, key_doc="a name", default=None, doc="", min_keys=0):
        self.value, self.key_pattern, self.key_doc = value, key_pattern, key_doc
        self.default = {} if default is None else default
        self.doc, self.min_keys, self.required = doc, min_keys, False

    def allowed(self):
        return f"a table of {self.key_doc} (text matching {self.key_pattern}) -> values"


def _check(spec, value, where):
    """A present value against its spec (Key, table, ListOf, Items or MapOf)."""
    if isinstance(spec, dict):
        return validate(spec, value, where)
    if isinstance(spec, ListOf):
        if not isinstance(value, list):
            raise ConfigError(f"{where}: expected a list, got {shown(value)}")
        out = []
        for n, item in enumerate(value):
            ipath = f"{where}.{n}"
            kind = item.get("type") if isinstance(item, dict) else None
            if not isinstance(kind, str) or kind not in spec.variants:
                got = item.get("type") if isinstance(item, dict) else item
                raise ConfigError(f"{ipath}.type: invalid value {shown(got)}; allowed: one of "
                                  + ", ".join(spec.variants))
            variant = dict(spec.variants[item["type"]])
            variant["type"] = Key("str", item["type"])
            out.append(validate(variant, item, ipath))
        return out
    if isinstance(spec, Items):
        if not isinstance(value, list) or len(value) < spec.min_items or (
                spec.max_items is not None and len(value) > spec.max_items):
            raise ConfigError(f"{where}: invalid value {shown(value)}; allowed: {spec.allowed()}")
        return [_check(spec.item, v, f"{where}.{n}") for n, v in enumerate(value)]
    if isinstance(spec, MapOf):
        if value is None:
            value = {}
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: expected a table of keys, got {shown(value)}")
        out = {}
        for k, v in value.items():
            if not isinstance(k, str) or not re.fullmatch(spec.key_pattern, k):
                raise ConfigError(
                    f"{where}: invalid key {shown(k)}; allowed: {spec.key_doc} (text) matching "
                    f"{spec.key_pattern}" + ("" if isinstance(k, str) else
                                             " (YAML reads 0:, 1.5: or true: as a number or boolean)"))
            out[k] = _check(spec.value, v, f"{where}.{k}")
        if len(out) < spec.min_keys:
            raise ConfigError(f"{where}: invalid value {shown(value)}; allowed: at least "
                              f"{spec.min_keys} key(s)")
        return out
    if value is None and spec.default is None and not spec.required:
        return None
    return spec.check(where, value)


def validate(schema, data, path=""):
    """Return data with defaults filled; raise ConfigError on unknown keys or bad values."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path or 'scene'}: expected a table of keys, got {shown(data)}")
    for key in data:
        if key not in schema:
            where = join_key(path, key)
            raise ConfigError(f"{where}: unknown key; allowed keys here: {', '.join(sorted(schema))}")
    out = {}
    for key, spec in schema.items():
        where = f"{path}.{key}" if path else key
        if key in data:
            out[key] = _check(spec, data[key], where)
        elif isinstance(spec, dict):
            out[key] = validate(spec, None, where)
        elif isinstance(spec, ListOf):
            out[key] = []
        elif spec.required:
            raise ConfigError(f"{where}: missing required key ({spec.allowed()})")
        elif isinstance(spec, MapOf):
            out[key] = _check(spec, copy.deepcopy(spec.default), where)
        else:
            out[key] = copy.deepcopy(spec.default)
    return out


def set_dotted(tree, dotted, value):
    """Set tree[a][b][...] = value for 'a.b...' (integers index lists)."""
    if not isinstance(dotted, str):
        raise ConfigError(f"{shown(dotted)}: invalid key; allowed: a dotted key name (str)")
    parts = dotted.split(".")
    node = tree
    for n, part in enumerate(parts):
        last = n == len(parts) - 1
        if isinstance(node, list):
            try:
                idx = int(part)
                node[idx]
            except (ValueError, IndexError):
                raise ConfigError(f"{dotted_name(dotted)}: no list item {shown(part)}") from None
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
            raise ConfigError(f"{dotted_name(dotted)}: {dotted_name('.'.join(parts[:n]))} is not a "
                              "table")


def describe(schema, path=""):
    """Lines 'key (unit): doc [default]' for --help."""
    lines = []
    for key, spec in schema.items():
        where = f"{path}.{key}" if path else key
        if isinstance(spec, dict):
            lines += describe(spec, where)
        elif isinstance(spec, ListOf):
            lines.append(f"{where}: list of tables with type in {', '.join(spec.variants)}")
        elif isinstance(spec, Items) and isinstance(spec.item, dict):
            lines.append(f"{where}: {spec.doc} (a list of tables)")
            lines += describe(spec.item, f"{where}.N")
        elif isinstance(spec, MapOf) and isinstance(spec.value, dict):
            lines.append(f"{where}: {spec.doc} ({spec.key_doc} -> table)")
            lines += describe(spec.value, f"{where}.NAME")
        else:
            unit = f" [{spec.unit}]" if getattr(spec, "unit", "") else ""
            default = "required" if spec.required else f"default {spec.default!r}"
            lines.append(f"{where}{unit}: {spec.doc} ({default}; {spec.allowed()})")
    return lines
