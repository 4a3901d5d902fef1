"""Read any supported model file into a base-form POE model.

Dispatch is by content and extension: ``.urdf``/``.xacro`` go to the URDF
loader; ``.json`` by its ``schema`` (POE or D-H table); ``.yaml``/``.yml`` the
same documents in YAML; a ``.csv`` whose header names theta and alpha is a D-H
table (:mod:`poe2dh.readers`); ``.txt``/other ``.csv`` (and anything else that
is text) as the seed's 6 x (n+1) POE matrix.
"""

from __future__ import annotations

import json
import os
import stat
from dataclasses import dataclass

from .errors import InputError

#: Files larger than this are refused before parsing (a robot description is kilobytes).
MAX_BYTES = 16 * 1024 * 1024


@dataclass(frozen=True)
class Source:
    """What was read: the base-form POE model and the file's kind ('urdf', 'xacro', 'poe-json', 'dh-json', 'matrix')."""

    model: object
    kind: str
    path: str
    chain: object = None  # URDFChain for URDF/xacro input (limits, the URDF text for Pinocchio)
    dh: object = None  # the D-H table as read, for D-H table input (kinds 'dh-json', 'dh-csv', 'dh-yaml')

    @property
    def limits(self):
        """(lower, upper) joint limits of a URDF source, else (None, None): the samplers' defaults."""
        return (self.chain.lower, self.chain.upper) if self.chain is not None else (None, None)


def read_text(path: str) -> str:
    """The file's UTF-8 text; InputError (naming the file) if missing, a directory, too big, binary or not UTF-8."""
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    if os.path.isdir(path):
        raise InputError(f"{path}: is a directory, expected a file")
    try:
        st = os.stat(path)
        # FIFOs, devices and sockets report no size and may never end: refuse them.
        if not stat.S_ISREG(st.st_mode):
            raise InputError(f"{path}: not a regular file")
        if st.st_size > MAX_BYTES:
            raise InputError(f"{path}: file is {st.st_size} bytes, over the {MAX_BYTES} byte limit")
        with open(path, "rb") as fh:
            data = fh.read(MAX_BYTES + 1)
        if len(data) > MAX_BYTES:
            raise InputError(f"{path}: file is over the {MAX_BYTES} byte limit")
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}") from None
    return decode_text(data, path)


def decode_text(data: bytes, where: str) -> str:
    """At most MAX_BYTES of UTF-8 text, not empty, no NUL bytes; InputError naming where otherwise."""
    if len(data) > MAX_BYTES:
        raise InputError(f"{where}: input is over the {MAX_BYTES} byte limit")
    # Trailing NULs are a C string's terminator some writers leave in (urdfdom reads such files);
    # a NUL anywhere else is binary data.
    data = data.rstrip(b"\0")
    if not data.strip():
        raise InputError(f"{where}: file is empty")
    if b"\0" in data:
        raise InputError(f"{where}: binary data (a NUL byte), expected a text file")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(f"{where}: not UTF-8 text (byte {e.start})") from None


def _no_constant(name):
    raise InputError(f"JSON literal {name} is not a number poe2dh accepts")


def _unique_keys(pairs):
    """JSON objects with a key given twice are refused: which one a reader keeps is arbitrary."""
    out = {}
    for k, v in pairs:
        if k in out:
            raise InputError(f"JSON key {k!r} appears twice in one object")
        out[k] = v
    return out


def parse_json(text: str, path: str):
    """Strict JSON: NaN/Infinity literals (which Python's json accepts) are refused."""
    try:
        return json.loads(text, parse_constant=_no_constant, object_pairs_hook=_unique_keys)
    except json.JSONDecodeError as e:
        raise InputError(f"{path}:{e.lineno}: invalid JSON: {e.msg}") from None
    except InputError as e:
        raise InputError(f"{path}: {e}") from None
    except RecursionError:
        raise InputError(f"{path}: JSON nested too deeply") from None


def load(path: str, types: str | None = None, unit: str | None = None, base: str | None = None,
         tip: str | None = None, packages: dict | None = None, trust_xacro: bool = False) -> Source:
    """Read a model file -> Source with a base-form POEModel (trust_xacro: let xacro run its Python)."""
    ext = os.path.splitext(path)[1].lower()
    if ext in (".urdf", ".xacro"):
        if types:
            raise InputError("--types applies to POE matrix files only; a URDF declares its joint types")
        from .urdf import load_chain

        chain = load_chain(path, base=base, tip=tip, packages=packages, trust_xacro=trust_xacro)
        return Source(_checked(chain.model, path), "xacro" if ext == ".xacro" else "urdf", path, chain)
    if base or tip:
        raise InputError("--base/--tip apply to URDF input only")
    text = read_text(path)
    if ext in (".yaml", ".yml") or (ext == ".csv" and _is_dh_csv(text)):
        return _load_table(text, path, ext, types, unit)
    if ext == ".json" or text.lstrip().startswith("{"):
        table = None
        doc = parse_json(text, path)
        schema = doc.get("schema") if isinstance(doc, dict) else None
        from .poe_files import POE_SCHEMA, poe_from_json_dict
        from .tables import DH_SCHEMA, from_dict

        if schema == POE_SCHEMA:
            model = poe_from_json_dict(doc, path)
            kind = "poe-json"
        elif schema == DH_SCHEMA:
            from .conversion import dh_to_poe

            table = from_dict(doc, path)
            model = dh_to_poe(table)
            kind = "dh-json"
        else:
            raise InputError(f"{path}: unknown schema {schema!r} (expected {POE_SCHEMA!r} or {DH_SCHEMA!r})")
        if types:
            raise InputError("--types applies to POE matrix files only; JSON declares its joint types")
        if unit:
            model, table = _with_unit(model, unit), None if table is None else _with_unit(table, unit)
        return Source(_checked(model, path), kind, path, dh=table)
    if text.lstrip().startswith("<"):
        raise InputError(f"{path}: looks like XML; name it .urdf (or .xacro) to load it as a URDF")
    from .poe_files import matrix_form, matrix_unit, model_from_matrix, parse_matrix

    robot = os.path.splitext(os.path.basename(path))[0]
    model = model_from_matrix(parse_matrix(text, path), types, path, unit=unit or matrix_unit(text), robot=robot,
                              form=matrix_form(text, path))
    return Source(_checked(model, path), "matrix", path)


def _checked(model, path):
    """Run the twist normalisation now, so its errors name the file (not only later in convert)."""
    from .errors import ModelError
    from .poe import normalised

    try:
        normalised(model)
    except ModelError as e:
        raise ModelError(f"{path}: {e}") from None
    return model


def _with_unit(model, unit):
    from dataclasses import replace

    return replace(model, length_unit=unit)


def _is_dh_csv(text: str) -> bool:
    # A POE matrix .csv is numbers only; a D-H table's header names theta and alpha.
    from .readers import is_dh_csv

    return is_dh_csv(text)


def _load_table(text: str, path: str, ext: str, types, unit) -> Source:
    """D-H CSV table, or YAML (D-H table or POE document, by its schema) -> Source (kinds 'dh-csv', 'dh-yaml', 'poe-yaml')."""
    from .conversion import dh_to_poe

    if types:
        raise InputError(f"--types applies to POE matrix files only; {path} declares its joint types")
    table = None
    if ext == ".csv":
        from .readers import dh_from_csv

        table = dh_from_csv(text, path)
        model, kind = dh_to_poe(table), "dh-csv"
    else:
        from .poe_files import POE_SCHEMA, poe_from_json_dict
        from .readers import load_yaml
        from .tables import DH_SCHEMA, from_dict

        doc = load_yaml(text, path)
        schema = doc.get("schema")
        if schema == DH_SCHEMA:
            table = from_dict(doc, path)
            model, kind = dh_to_poe(table), "dh-yaml"
        elif schema == POE_SCHEMA:
            model, kind = poe_from_json_dict(doc, path), "poe-yaml"
        else:
            raise InputError(f"{path}: unknown schema {schema!r} (expected {DH_SCHEMA!r} or {POE_SCHEMA!r})")
    if unit:
        model, table = _with_unit(model, unit), None if table is None else _with_unit(table, unit)
    return Source(_checked(model, path), kind, path, dh=table)


def conversion(src: Source, warn: bool = True):
    """The D-H table of a source with its diagnostics: converted from the POE model, or the table as read.

    A D-H table read from a file is kept as it is (re-deriving it through its
    POE model would change its last digits, and a hand-written table need not
    be the canonical one); it is still checked -- its POE model built and
    normalised, and the conversion of that model run for the diagnostics and
    the error bound, which then describe how far the table can be from its
    POE model.
    """
    from dataclasses import replace

    from .conversion import convert

    conv = convert(src.model, warn=warn and src.dh is None)
    return conv if src.dh is None else replace(conv, dh=src.dh)
