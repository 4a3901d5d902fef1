"""The registry of formats: which module reads and writes what, and ``load``/``export`` over it."""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass, replace

from poe2dh.core.dh import DHModel
from poe2dh.errors import InputError
from poe2dh.formats._io import parse_json, read_text
from poe2dh.formats._table import CONVENTIONS

__all__ = ["EXTENSIONS", "FORMATS", "Format", "REGISTRY", "Source", "convert_source", "export", "load", "read_table"]


@dataclass(frozen=True)
class Format:
    """One export format: where its writer lives (imported only when used) and how it is called.

    The writer is ``module.function(model, convention, angle_unit, precision[, limits])`` -> str.
    ``readable``: a table for people, 6 significant digits unless a precision is given.
    ``limits``: the writer takes the source's joint limits (URDF).
    """

    name: str
    module: str
    function: str
    readable: bool = False
    limits: bool = False
    summary: str = ""

    def writer(self):
        return getattr(importlib.import_module(self.module), self.function)


#: Every export format, in the order the CLI lists them. A new format is one module plus one row here.
REGISTRY = {f.name: f for f in (
    Format("text", "poe2dh.formats.text", "text_table", readable=True, summary="aligned table for people"),
    Format("json", "poe2dh.formats.dh_json", "json_text", summary="poe2dh/general-dh/v1, reads back exactly"),
    Format("csv", "poe2dh.formats.dh_csv", "csv_text", summary="one row per step, metadata in # comments"),
    Format("yaml", "poe2dh.formats.dh_yaml", "yaml_text", summary="the JSON document as YAML"),
    Format("markdown", "poe2dh.formats.markdown", "markdown_text", readable=True, summary="table for docs"),
    Format("latex", "poe2dh.formats.latex", "latex_text", readable=True, summary="tabular for papers"),
    Format("matlab", "poe2dh.formats.matlab", "matlab_script", summary="Robotics System Toolbox rigidBodyTree"),
    Format("rtb", "poe2dh.formats.rtb", "rtb_script", summary="Robotics Toolbox for Python script"),
    Format("urdf", "poe2dh.formats.urdf.writer", "urdf_text", limits=True, summary="one link per D-H frame"),
)}
FORMATS = tuple(REGISTRY)

#: The file extension of each export format, for outputs named after their input (convert INPUTS -o FOLDER).
EXTENSIONS = {"text": ".txt", "json": ".json", "csv": ".csv", "yaml": ".yaml", "markdown": ".md", "latex": ".tex",
              "matlab": ".m", "rtb": ".py", "urdf": ".urdf"}


def export(model: DHModel, fmt: str, convention: str = "standard", angle_unit: str = "rad",
           precision: int | None = None, limits: dict | None = None) -> str:
    """Standard D-H model -> text of the given format (FORMATS) in the given convention and angle unit."""
    f = REGISTRY.get(fmt)
    if f is None:
        raise InputError(f"unknown format {fmt!r} (expected one of {', '.join(FORMATS)})")
    if convention not in CONVENTIONS:
        raise InputError(f"unknown convention {convention!r} (expected standard or modified)")
    if precision is not None and not 1 <= precision <= 17:
        raise InputError(f"--precision must be between 1 and 17 significant digits, got {precision}")
    if f.readable and precision is None:
        precision = 6
    if f.limits:
        return f.writer()(model, convention, angle_unit, precision, limits)
    return f.writer()(model, convention, angle_unit, precision)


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


def load(path: str, types: str | None = None, unit: str | None = None, base: str | None = None,
         tip: str | None = None, packages: dict | None = None, trust_xacro: bool = False) -> Source:
    """Read a model file -> Source with a base-form POEModel (trust_xacro: let xacro run its Python)."""
    ext = os.path.splitext(path)[1].lower()
    if ext in (".urdf", ".xacro"):
        if types:
            raise InputError("--types applies to POE matrix files only; a URDF declares its joint types")
        from poe2dh.formats.urdf.reader import load_chain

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
        from poe2dh.formats._table import DH_SCHEMA
        from poe2dh.formats.dh_json import from_dict
        from poe2dh.formats.poe_json import POE_SCHEMA, poe_from_json_dict

        if schema == POE_SCHEMA:
            model = poe_from_json_dict(doc, path)
            kind = "poe-json"
        elif schema == DH_SCHEMA:
            from poe2dh.conversion.standard import dh_to_poe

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
    from poe2dh.formats.poe_json import matrix_form
    from poe2dh.formats.poe_matrix import matrix_unit, model_from_matrix, parse_matrix

    robot = os.path.splitext(os.path.basename(path))[0]
    model = model_from_matrix(parse_matrix(text, path), types, path, unit=unit or matrix_unit(text), robot=robot,
                              form=matrix_form(text, path))
    return Source(_checked(model, path), "matrix", path)


def _checked(model, path):
    """Run the twist normalisation now, so its errors name the file (not only later in convert)."""
    from poe2dh.core.poe import normalised
    from poe2dh.errors import ModelError

    try:
        normalised(model)
    except ModelError as e:
        raise ModelError(f"{path}: {e}") from None
    return model


def _with_unit(model, unit):

    return replace(model, length_unit=unit)


def _is_dh_csv(text: str) -> bool:
    # A POE matrix .csv is numbers only; a D-H table's header names theta and alpha.
    from poe2dh.formats.dh_csv import is_dh_csv

    return is_dh_csv(text)


def _load_table(text: str, path: str, ext: str, types, unit) -> Source:
    """D-H CSV table, or YAML (D-H table or POE document, by its schema) -> Source (kinds 'dh-csv', 'dh-yaml', 'poe-yaml')."""
    from poe2dh.conversion.standard import dh_to_poe

    if types:
        raise InputError(f"--types applies to POE matrix files only; {path} declares its joint types")
    table = None
    if ext == ".csv":
        from poe2dh.formats.dh_csv import dh_from_csv

        table = dh_from_csv(text, path)
        model, kind = dh_to_poe(table), "dh-csv"
    else:
        from poe2dh.formats._table import DH_SCHEMA
        from poe2dh.formats.dh_json import from_dict
        from poe2dh.formats.dh_yaml import load_yaml
        from poe2dh.formats.poe_json import POE_SCHEMA, poe_from_json_dict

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


def convert_source(src: Source, warn: bool = True):
    """The D-H table of a source with its diagnostics: converted from the POE model, or the table as read.

    A D-H table read from a file is kept as it is (re-deriving it through its
    POE model would change its last digits, and a hand-written table need not
    be the canonical one); it is still checked -- its POE model built and
    normalised, and the conversion of that model run for the diagnostics and
    the error bound, which then describe how far the table can be from its
    POE model.
    """

    from poe2dh.conversion.standard import convert

    conv = convert(src.model, warn=warn and src.dh is None)
    return conv if src.dh is None else replace(conv, dh=src.dh)


def read_table(path: str) -> DHModel:
    """A D-H table file (JSON, CSV or YAML, either convention) -> standard DHModel."""
    from poe2dh.formats._io import parse_json, read_text
    from poe2dh.formats.dh_json import from_dict

    ext = os.path.splitext(path)[1].lower()
    text = read_text(path)
    if ext == ".csv":
        from poe2dh.formats.dh_csv import dh_from_csv

        return dh_from_csv(text, path)
    if ext in (".yaml", ".yml"):
        from poe2dh.formats.dh_yaml import load_yaml

        return from_dict(load_yaml(text, path), path)
    if ext == ".json":
        doc = parse_json(text, path)
        if not isinstance(doc, dict):
            raise InputError(f"{path}: expected a D-H table object")
        return from_dict(doc, path)
    raise InputError(f"{path}: --like needs a D-H table (.json, .csv or .yaml)")
