"""The registry of formats: which reader a file's kind gets and what it returns (:class:`Source`), and which
writer each ``--format`` name is.

A new format is one module in :mod:`poe2dh.formats` plus one row of :data:`REGISTRY` (a writer) or one
branch of :func:`read_source` (a reader; its extension in :data:`poe2dh.io.sniff.INPUT_FORMATS`).
"""

from __future__ import annotations

import importlib
import math
import os
import re
from dataclasses import dataclass, replace

import numpy as np

from poe2dh.core.dh import DHModel
from poe2dh.errors import InputError
from poe2dh.formats.chain import chain_limits  # the front door's name for it too
from poe2dh.textio import files
from poe2dh.textio.files import parse_json

__all__ = ["EXPORTS", "EXTENSIONS", "FORMATS", "Format", "REGISTRY", "Source", "chain_limits", "export_kind",
           "hayati_source", "read_source", "read_table", "with_chain_limits"]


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
    hayati: bool = True  # writes the parallel-safe table too (else standard and modified only)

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
    Format("mjcf", "poe2dh.formats.mjcf.writer", "mjcf_text", limits=True, hayati=False,
           summary="MuJoCo model, one body per D-H frame; reads back exactly"),
    Format("sdf", "poe2dh.formats.sdf.writer", "sdf_text", limits=True, hayati=False, summary="SDFormat 1.9 model"),
)}
FORMATS = tuple(REGISTRY)

#: The file extension of each export format, for outputs named after their input (convert INPUTS -o FOLDER).
EXTENSIONS = {"text": ".txt", "json": ".json", "csv": ".csv", "yaml": ".yaml", "markdown": ".md", "latex": ".tex",
              "matlab": ".m", "rtb": ".py", "urdf": ".urdf", "mjcf": ".xml", "sdf": ".sdf"}


@dataclass(frozen=True)
class Source:
    """What :func:`poe2dh.io.load` read: the robot as a base-form POE model, and what the file holds besides.

    Parameters
    ----------
    model : POEModel
        The robot, n joints.
    kind : str
        The file's kind: ``"urdf"``, ``"xacro"``, ``"mjcf"``, ``"poe-json"``, ``"poe-yaml"``, ``"matrix"``,
        ``"dh-json"``, ``"dh-csv"``, ``"dh-yaml"``.
    path : str
        The file (``"<stdin>"``, or loads's name, for text).
    chain : URDFChain, MJCFChain or SDFChain, optional
        A URDF's, MJCF's or SDFormat model's chain: joint limits, the text the oracle parses.
    dh : DHModel, optional
        The D-H table as read (table input, or the table an MJCF or SDF written by poe2dh carries).
    hayati : HayatiModel, optional
        The parallel-safe table as read (``dh`` is then None).
    """

    model: object
    kind: str
    path: str
    chain: object = None  # URDFChain (URDF/xacro) or MJCFChain (MJCF): limits, the text for the oracle
    dh: object = None  # the D-H table as read: D-H table input, or the table an MJCF or SDF written by poe2dh carries
    hayati: object = None  # the HayatiModel as read, for a hayati table (same kinds; dh is then None)

    @property
    def _table(self):
        """The table as read (D-H or hayati), or None for a model file."""
        return self.dh if self.dh is not None else self.hayati

    @property
    def limits(self):
        """(lower, upper) joint limits for the samplers: a URDF or MJCF chain's, or a table's (an unbounded
        side at the samplers' default, pi or the length scale), else (None, None): the defaults."""
        if self.chain is not None:
            return self.chain.lower, self.chain.upper
        table = self._table
        if table is None or table.lower is None:
            return None, None
        from poe2dh.core.joints import PRISMATIC
        from poe2dh.core.poe import length_scale

        L = length_scale(self.model)
        default = np.array([L if t == PRISMATIC else math.pi for t in table.types])
        return (np.where(np.isfinite(table.lower), table.lower, -default),
                np.where(np.isfinite(table.upper), table.upper, default))

    def joint_limits(self) -> dict:
        """{joint name: (lower, upper)} of the joints the source bounds (chain or table), in q's unit: what a
        table of the same joints (a calibrated one) carries."""
        if self.chain is not None:
            return chain_limits(self.chain)
        table = self._table
        if table is None or table.lower is None:
            return {}
        return {nm: (float(lo), float(up)) for nm, lo, up in zip(table.names, table.lower, table.upper)
                if math.isfinite(lo) or math.isfinite(up)}

    def __repr__(self) -> str:  # the dataclass repr would dump the URDF chain and every array
        return f"<Source {self.kind} {self.path!r}: {self.model!r}>"


def hayati_source(src: Source):
    """The hayati table of a source: the table as read (kept byte for byte), or the canonical one of its POE model."""
    if src.hayati is not None:
        return src.hayati
    from poe2dh.conversion.hayati import poe_to_hayati

    return with_chain_limits(poe_to_hayati(src.model), src)


def with_chain_limits(table, src: Source):
    """The table with the source chain's joint limits (URDF or MJCF), where every writer that can hold them finds them."""
    if src.chain is None:
        return table
    from poe2dh.formats.table import with_limits

    return with_limits(table, chain_limits(src.chain))


def read_source(path, types, unit, base, tip, packages, trust_xacro, roots, args, ext, text, model=None) -> Source:
    """The model text (or file, text None) at path, read by the reader of its kind ext (an extension) -> Source.

    model names the model of an SDFormat world (SDFormat input only)."""
    if model is not None and ext != ".sdf":
        raise InputError("--model applies to SDFormat input only (a model of a world file)")
    if ext == ".sdf":  # SDFormat, read by Drake (with the D-H table a poe2dh-written file carries)
        if types:
            raise InputError("--types applies to POE matrix files only; an SDFormat model declares its joint types")
        from poe2dh.formats.sdf.reader import load_chain as load_sdf_chain

        chain = load_sdf_chain(path, base, tip, model=model, packages=packages, roots=roots, text=text)
        return Source(_checked(chain.model, path), "sdf", path, chain, dh=chain.kept)
    if ext in (".urdf", ".xacro"):
        if types:
            raise InputError("--types applies to POE matrix files only; a URDF declares its joint types")
        from poe2dh.formats.urdf.reader import load_chain
        from poe2dh.formats.xacro import declares_xacro

        if text is None:
            text = files.read_text(path)
        xacro = ext == ".xacro"
        if not xacro and declares_xacro(text):
            import warnings

            from poe2dh.errors import InputNote

            warnings.warn(f"{path}: its <robot> declares the xacro namespace: read as xacro", InputNote, stacklevel=4)
            xacro = True
        chain = load_chain(path, base=base, tip=tip, packages=packages, trust_xacro=trust_xacro, roots=roots,
                           args=args, text=text, xacro=xacro)
        return Source(_checked(chain.model, path), "xacro" if xacro else "urdf", path, chain)
    if args:
        from poe2dh.formats.xacro import args_ignored

        args_ignored(path, args)
    if ext == ".xml":
        return _load_mjcf(path, types, base, tip, roots, text)
    if base or tip:
        raise InputError("--base/--tip apply to URDF, MJCF and SDFormat input only")
    if text is None:
        text = files.read_text(path)  # looked up on the module, so a test can substitute the one door
    if ext in (".yaml", ".yml") or (ext == ".csv" and _is_dh_csv(text)):
        return _load_table(text, path, ext, types, unit)
    if ext == ".json" or text.lstrip().startswith("{"):
        table = None
        doc = parse_json(text, path)
        schema = doc.get("schema") if isinstance(doc, dict) else None
        from poe2dh.formats.table import DH_SCHEMA
        from poe2dh.formats.dh_json import from_dict
        from poe2dh.formats.poe_json import POE_SCHEMA, poe_from_json_dict

        if schema == POE_SCHEMA:
            model = poe_from_json_dict(doc, path)
            kind = "poe-json"
        elif schema == DH_SCHEMA:
            table = from_dict(doc, path)
            model = _table_poe(table)
            kind = "dh-json"
        else:
            raise InputError(f"{path}: unknown schema {schema!r} (expected {POE_SCHEMA!r} or {DH_SCHEMA!r})")
        if types:
            raise InputError("--types applies to POE matrix files only; JSON declares its joint types")
        if unit:
            model, table = _with_unit(model, unit), None if table is None else _with_unit(table, unit)
        return _table_source(_checked(model, path), kind, path, table)
    if text.lstrip().startswith("<"):
        raise InputError(f"{path}: looks like XML; name it .urdf (.xacro) for URDF, .xml for MJCF, .sdf for SDFormat")
    kind = export_kind(text)
    if kind is not None:
        raise InputError(f"{path}: that is {EXPORTS[kind]}, which poe2dh does not read back; read the model it "
                         "came from, or the table written as JSON, CSV or YAML (poe2dh convert MODEL -o table.json)")
    from poe2dh.core.units import check_unit
    from poe2dh.formats.poe_json import matrix_form
    from poe2dh.formats.poe_matrix import matrix_unit, model_from_matrix, parse_matrix

    robot = "" if path.startswith("<") else os.path.splitext(os.path.basename(path))[0]
    unit = check_unit(unit, "--unit") if unit else matrix_unit(text, path)
    model = model_from_matrix(parse_matrix(text, path), types, path, unit=unit, robot=robot,
                              form=matrix_form(text, path))
    return Source(_checked(model, path), "matrix", path)


#: What poe2dh writes but never reads back: the tables for people and the scripts for other tools.
EXPORTS = {"text": "poe2dh's text export (a table for people)", "markdown": "poe2dh's markdown export (a table "
           "for documents)", "latex": "poe2dh's LaTeX export (a tabular for papers)", "matlab": "poe2dh's MATLAB "
           "export (a script for the Robotics System Toolbox)", "rtb": "poe2dh's rtb export (a script for the "
           "Robotics Toolbox for Python)", "show": "the output of 'poe2dh show' (for people)"}

#: How each of those begins (the first lines poe2dh writes): a format by its own signature, not by the file's name.
_EXPORT_SIGNS = (
    ("matlab", re.compile(r"^% MATLAB Robotics System Toolbox .*generated by poe2dh", re.M)),
    ("rtb", re.compile(r"^# Robotics Toolbox for Python .*generated by poe2dh", re.M)),
    ("latex", re.compile(r"\A%[^\n]*\n% generated by poe2dh")),
    ("markdown", re.compile(r"\A\*\*[^\n]*\*\*[^\n]*D-H|\A\*\*[^\n]*parallel-safe|^\| row \| name \|", re.M)),
    ("text", re.compile(r"\A# [^\n]*, \d+ joints?, [^\n]*\nrow +name +type +variable ")),
    ("show", re.compile(r"\A# [^\n]*\n# twist = \(w; v\)")),
)


def export_kind(text: str) -> str | None:
    """Which of poe2dh's export-only formats (EXPORTS) text is, or None."""
    head = text[:4096]
    return next((kind for kind, sign in _EXPORT_SIGNS if sign.search(head)), None)


def _load_mjcf(path: str, types, base, tip, roots=(), text=None) -> Source:
    """A .xml file: MuJoCo MJCF (root <mujoco>) -> Source kind 'mjcf'; any other XML is refused, saying what it is."""
    import re

    from poe2dh.textio.files import refuse_entities
    from poe2dh.formats.mjcf.reader import is_mjcf, load_chain
    from poe2dh.formats.mjcf.writer import kept_table

    if text is None:
        text = files.read_text(path)
    refuse_entities(text, path)
    if not is_mjcf(text):
        head = re.sub(r"^(\s*(<\?.*?\?>|<!--.*?-->))*\s*", "", text, flags=re.S)
        tag = re.match(r"<([\w:.-]+)", head)
        if tag is None:
            raise InputError(f"{path}: a .xml file is read as MuJoCo MJCF, but this is not XML")
        if tag.group(1) == "robot":
            raise InputError(f"{path}: a URDF (root <robot>) in a .xml file; name it .urdf to load it as a URDF")
        raise InputError(f"{path}: root element <{tag.group(1)}>, not an MJCF model (<mujoco>); poe2dh reads "
                         "MJCF as .xml, URDF as .urdf, xacro as .xacro and SDFormat as .sdf")
    if types:
        raise InputError("--types applies to POE matrix files only; an MJCF declares its joint types")
    chain = load_chain(path, base=base, tip=tip, roots=roots, text=text)
    src = Source(_checked(chain.model, path), "mjcf", path, chain)
    kept = kept_table(chain)  # the exact table a poe2dh-written MJCF carries; its joint ranges are the chain's
    return src if kept is None else replace(src, dh=with_chain_limits(kept, src))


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
    from poe2dh.core.units import check_unit

    return replace(model, length_unit=check_unit(unit, "--unit"))


def _is_dh_csv(text: str) -> bool:
    # A POE matrix .csv is numbers only; a D-H table's header names theta and alpha.
    from poe2dh.formats.dh_csv import is_dh_csv

    return is_dh_csv(text)


def _load_table(text: str, path: str, ext: str, types, unit) -> Source:
    """D-H CSV table, or YAML (D-H table or POE document, by its schema) -> Source (kinds 'dh-csv', 'dh-yaml', 'poe-yaml')."""
    if types:
        raise InputError(f"--types applies to POE matrix files only; {path} declares its joint types")
    table = None
    if ext == ".csv":
        from poe2dh.formats.dh_csv import dh_from_csv

        table = dh_from_csv(text, path)
        model, kind = _table_poe(table), "dh-csv"
    else:
        from poe2dh.formats.table import DH_SCHEMA
        from poe2dh.formats.dh_json import from_dict
        from poe2dh.formats.dh_yaml import load_yaml
        from poe2dh.formats.poe_json import POE_SCHEMA, poe_from_json_dict

        doc = load_yaml(text, path)
        schema = doc.get("schema")
        if schema == DH_SCHEMA:
            table = from_dict(doc, path)
            model, kind = _table_poe(table), "dh-yaml"
        elif schema == POE_SCHEMA:
            model, kind = poe_from_json_dict(doc, path), "poe-yaml"
        else:
            raise InputError(f"{path}: unknown schema {schema!r} (expected {DH_SCHEMA!r} or {POE_SCHEMA!r})")
    if unit:
        model, table = _with_unit(model, unit), None if table is None else _with_unit(table, unit)
    return _table_source(_checked(model, path), kind, path, table)


def _table_poe(table):
    """The POE model of a table as read: D-H or hayati."""
    from poe2dh.core.hayati import HayatiModel

    if isinstance(table, HayatiModel):
        from poe2dh.conversion.hayati import hayati_to_poe

        return hayati_to_poe(table)
    from poe2dh.conversion.standard import dh_to_poe

    return dh_to_poe(table)


def _table_source(model, kind: str, path: str, table) -> Source:
    """Source keeping the table as read: a D-H table in .dh, a hayati table in .hayati."""
    from poe2dh.core.hayati import HayatiModel

    if isinstance(table, HayatiModel):
        return Source(model, kind, path, hayati=table)
    return Source(model, kind, path, dh=table)


def read_table(path: str) -> DHModel:
    """A D-H table file (JSON, CSV or YAML, any convention) -> standard DHModel (a hayati table converted)."""
    from poe2dh.core.hayati import HayatiModel

    table = _read_table(path)
    if isinstance(table, HayatiModel):
        from poe2dh.conversion.hayati import hayati_to_dh

        return hayati_to_dh(table)
    return table


def _read_table(path: str):
    from poe2dh.textio.files import parse_json, read_text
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
