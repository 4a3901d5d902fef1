"""D-H table (or POE document) as YAML: reader and writer."""

from __future__ import annotations

import re

from poe2dh.core.dh import DHModel
from poe2dh.errors import InputError, missing_dependency
from poe2dh.textio import escape
from poe2dh.textio.files import check_strings, is_number, json_int, number
from poe2dh.formats.table import FIELDS, header_line, num_text, to_dict

__all__ = ['yaml_text', 'load_yaml']


def _yaml_num(x: float, precision: int | None) -> str:
    """A float PyYAML (YAML 1.1) reads back as a float: the mantissa needs a '.' ('1e-05' is a string there)."""
    s = num_text(x, precision)
    mant, e, exp = s.partition("e")
    if "." not in mant:
        mant += ".0"
    return mant + (e + exp if e else "")


def _yaml_str(s: str) -> str:
    # Quoting keeps 'yes', 'null', '1e3' strings.
    return escape.yaml_str(s)


def yaml_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
              precision: int | None = None) -> str:
    """The poe2dh/general-dh/v1 document as YAML (same keys), one flow mapping per row; readable by any YAML parser.

    Convention "hayati" takes a HayatiModel: each row has its step's keys (x, y, alpha, beta for a hayati step,
    theta, d, alpha, a for a dh step).
    """
    doc = to_dict(model, convention, angle_unit)
    f = FIELDS[convention]

    def flow(d, keys):
        parts = []
        for k in (k for k in keys if k in d):  # a hayati table's row has its own step's keys only
            v = d[k]
            parts.append(f"{k}: {_yaml_num(v, precision) if isinstance(v, float) else _yaml_str(v)}")
        return "{" + ", ".join(parts) + "}"

    lines = [f"# {header_line(model, convention, angle_unit)}",
             "# the joint variable q_i adds s_i q_i to theta (revolute, helical) or d (prismatic; helical: s_i h_i q_i)"]
    for k in ("schema", "robot", "base_link", "tip_link", "convention", "length_unit", "angle_unit"):
        lines.append(f"{k}: {_yaml_str(doc[k])}")
    lines.append(f"base: {flow(doc['base'], f['base'])}")
    lines.append("joints:")
    for j in doc["joints"]:
        lines.append(f"  - {flow(j, ('name', 'type', 'pitch', 'scale') + f['joint'] + _limit_keys(j))}")
    lines.append(f"tool: {flow(doc['tool'], f['tool'])}")
    return "\n".join(lines) + "\n"


_YAML_INT = re.compile(r"^[-+]?[0-9]+$")
_YAML_FLOAT = re.compile(r"^[-+]?(?:[0-9]+\.[0-9]*|\.[0-9]+|[0-9]+(?:\.[0-9]*)?[eE][-+]?[0-9]+)$")


_NUMERIC_KEYS = ("theta", "d", "alpha", "a", "x", "y", "beta", "pitch", "scale", "lower", "upper")


def _limit_keys(j: dict) -> tuple:
    return tuple(k for k in ("lower", "upper") if k in j)


def _coerce_numbers(doc):
    """PyYAML reads YAML 1.1, where '1e-3' is a string; in the numeric fields, take such strings as numbers."""
    def fix(d):
        if isinstance(d, dict):
            for k in _NUMERIC_KEYS:
                v = d.get(k)
                if isinstance(v, str) and is_number(v.strip()):
                    d[k] = number(v.strip(), k)

    if isinstance(doc, dict):
        for key in ("base", "tool"):
            fix(doc.get(key))
        for j in doc.get("joints") or []:
            fix(j)
    return doc


def load_yaml(text: str, where: str) -> dict:
    """YAML text -> the document (a dict); PyYAML imported here, InputError if it is missing or the text is bad."""
    try:
        import yaml
    except ImportError:
        raise missing_dependency("yaml", f"{where}: reading YAML") from None
    class NoAliases(yaml.SafeLoader):
        """Safe loader refusing aliases: a table never needs them, and nested ones expand exponentially."""

        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                mark = self.peek_event().start_mark
                raise yaml.composer.ComposerError(None, None, "aliases (*name) are not accepted", mark)
            return super().compose_node(parent, index)

        def construct_mapping(self, node, deep=False):
            # A key given twice: which one wins is arbitrary, so refuse it (as for JSON).
            seen = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if not isinstance(key, (str, int, float)) or isinstance(key, bool):
                    raise yaml.constructor.ConstructorError(None, None, "keys must be plain words",
                                                            key_node.start_mark)
                if key in seen:
                    raise yaml.constructor.ConstructorError(None, None, f"key {key!r} appears twice",
                                                            key_node.start_mark)
                seen.add(key)
            return super().construct_mapping(node, deep=deep)

    # YAML 1.1 (PyYAML) reads 010 as 8, 1:30 as 90, 0x10 as 16 and 1_000 as 1000; here only ASCII
    # decimal text is a number (as YAML 1.2 reads 010), anything else stays a string and is refused
    # where a number is needed.
    NoAliases.yaml_implicit_resolvers = {
        k: [(tag, rx) for tag, rx in v if tag not in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")]
        for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
    NoAliases.add_implicit_resolver("tag:yaml.org,2002:int", _YAML_INT, list("-+0123456789"))
    NoAliases.add_implicit_resolver("tag:yaml.org,2002:float", _YAML_FLOAT, list("-+0123456789."))
    NoAliases.add_constructor("tag:yaml.org,2002:int", lambda loader, node: json_int(loader.construct_scalar(node)))
    NoAliases.add_constructor("tag:yaml.org,2002:float",
                              lambda loader, node: number(loader.construct_scalar(node), "a YAML number"))
    try:
        doc = yaml.load(text, Loader=NoAliases)  # noqa: S506 (a SafeLoader subclass)
    except InputError as e:
        raise InputError(f"{where}: {e}") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f":{mark.line + 1}" if mark is not None else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise InputError(f"{where}{at}: invalid YAML: {problem}") from None
    if not isinstance(doc, dict):
        raise InputError(f"{where}: top level must be a mapping with a 'schema' key")
    return _coerce_numbers(check_strings(doc, where))
