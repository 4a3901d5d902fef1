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
    if not data.strip():
        raise InputError(f"{path}: file is empty")
    if b"\0" in data:
        raise InputError(f"{path}: binary data, expected a text file")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(f"{path}: not UTF-8 text (byte {e.start})") from None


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
        doc = parse_json(text, path)
        schema = doc.get("schema") if isinstance(doc, dict) else None
        from .poe_files import POE_SCHEMA, poe_from_json_dict
        from .tables import DH_SCHEMA, from_dict

        if schema == POE_SCHEMA:
            model = poe_from_json_dict(doc, path)
            kind = "poe-json"
        elif schema == DH_SCHEMA:
            from .conversion import dh_to_poe

            model = dh_to_poe(from_dict(doc, path))
            kind = "dh-json"
        else:
            raise InputError(f"{path}: unknown schema {schema!r} (expected {POE_SCHEMA!r} or {DH_SCHEMA!r})")
        if types:
            raise InputError("--types applies to POE matrix files only; JSON declares its joint types")
        if unit:
            model = _with_unit(model, unit)
        return Source(_checked(model, path), kind, path)
    if text.lstrip().startswith("<"):
        raise InputError(f"{path}: looks like XML; name it .urdf (or .xacro) to load it as a URDF")
    from .poe_files import matrix_unit, model_from_matrix, parse_matrix

    robot = os.path.splitext(os.path.basename(path))[0]
    model = model_from_matrix(parse_matrix(text, path), types, path, unit=unit or matrix_unit(text), robot=robot)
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
    if ext == ".csv":
        from .readers import dh_from_csv

        model, kind = dh_to_poe(dh_from_csv(text, path)), "dh-csv"
    else:
        from .poe_files import POE_SCHEMA, poe_from_json_dict
        from .readers import load_yaml
        from .tables import DH_SCHEMA, from_dict

        doc = load_yaml(text, path)
        schema = doc.get("schema")
        if schema == DH_SCHEMA:
            model, kind = dh_to_poe(from_dict(doc, path)), "dh-yaml"
        elif schema == POE_SCHEMA:
            model, kind = poe_from_json_dict(doc, path), "poe-yaml"
        else:
            raise InputError(f"{path}: unknown schema {schema!r} (expected {DH_SCHEMA!r} or {POE_SCHEMA!r})")
    if unit:
        model = _with_unit(model, unit)
    return Source(_checked(model, path), kind, path)
