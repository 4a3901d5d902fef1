"""POE model as JSON (``poe2dh/poe/v1``): reader and writer, in base, tool or local form."""

from __future__ import annotations

import re

import numpy as np

from poe2dh.conversion.standard import joint_frames
from poe2dh.core import lie
from poe2dh.core.joints import TYPE_FROM_NAME, TYPE_NAMES
from poe2dh.core.poe import (
    LocalPOE,
    POEModel,
    ToolPOE,
    from_local,
    from_tool,
    to_local,
    to_tool,
)
from poe2dh.errors import InputError, ModelError
from poe2dh.formats.document import field, numbers, text_field
from poe2dh.textio.files import dumps

POE_SCHEMA = "poe2dh/poe/v1"


FORMS = ("base", "tool", "local")


FORM_COMMENT = re.compile(r"^[ \t]*#[ \t]*form[ \t]*[:=][ \t]*(\S*)", re.MULTILINE)


#: Forms a 6 x (n+1) matrix can hold (the local form needs a frame per joint).
MATRIX_FORMS = ("base", "tool")


def matrix_form(text: str, where: str = "POE matrix") -> str:
    """The form a matrix file declares in a '# form: base|tool' comment; 'base' without one."""
    m = FORM_COMMENT.search(text)
    if m is None:
        return "base"
    form = m.group(1).lower()
    if form not in MATRIX_FORMS:
        raise InputError(f"{where}: '# form: {m.group(1)}' (a POE matrix is base or tool form)")
    return form


def as_read(model, key):
    """What a reader stored of the file it built this model from (None for a model made otherwise).

    A file stores what the model is computed from in its own form (log M,
    Ad(M^-1) xi, local frames), and the model recomputes those in the last
    digits (exp(log M) != M, Ad(M) Ad(M^-1) != I in float64, a random walk
    that never settles), so a writer asked for the form it was read in writes
    the numbers read.  The stash lives on the model instance only: a model
    derived from it (dataclasses.replace, a new POEModel) has none.
    """
    stash = getattr(model, "_as_read", None)
    return None if stash is None else stash.get(key)


def keep_as_read(model, key, value):
    object.__setattr__(model, "_as_read", {key: value})
    return model


def _num(x: float) -> str:
    return repr(float(x) + 0.0)


def _mat(T: np.ndarray) -> list:
    return [[float(x) + 0.0 for x in row] for row in np.asarray(T)]


def _vec(x: np.ndarray) -> list:
    return [float(v) + 0.0 for v in x]


def poe_json_text(model: POEModel, form: str = "base") -> str:
    """Base-form model -> POE JSON text in the given form (see :func:`poe_to_json_dict`)."""
    return dumps(poe_to_json_dict(model, form))


def poe_to_json_dict(model: POEModel, form: str = "base") -> dict:
    """Base-form model -> POE JSON document in the given form."""
    doc = {"schema": POE_SCHEMA, "robot": model.robot, "base_link": model.base_link,
           "tip_link": model.tip_link, "length_unit": model.length_unit, "form": form}
    if form == "base":
        doc["joints"] = [{"name": n, "type": TYPE_NAMES[t], "twist": _vec(x)}
                         for n, t, x in zip(model.names, model.types, model.twists)]
        doc["tool"] = {"pose": _mat(model.M)}
    elif form == "tool":
        tm = as_read(model, ("json", "tool")) or to_tool(model)
        doc["joints"] = [{"name": n, "type": TYPE_NAMES[t], "twist": _vec(x)}
                         for n, t, x in zip(tm.names, tm.types, tm.twists)]
        doc["tool"] = {"pose": _mat(tm.M)}
    elif form == "local":
        lm = as_read(model, ("json", "local")) or to_local(model, joint_frames(model))
        doc["joints"] = [{"name": n, "type": TYPE_NAMES[t], "origin": _mat(H), "twist": _vec(x)}
                         for n, t, H, x in zip(lm.names, lm.types, lm.H[:-1], lm.twists)]
        doc["tool"] = {"origin": _mat(lm.H[-1])}
    else:
        raise InputError(f"unknown POE form {form!r} (expected base, tool or local)")
    return doc


def poe_from_json_dict(doc: dict, where: str) -> POEModel:
    """POE JSON document (any form) -> base-form POEModel."""
    if not isinstance(doc, dict):
        raise InputError(f"{where}: top level must be a JSON object")
    schema = field(doc, "schema", where, str)
    if schema != POE_SCHEMA:
        raise InputError(f"{where}: unknown schema {schema!r} (expected {POE_SCHEMA!r})")
    form = doc.get("form", "base")
    if form not in FORMS:
        raise InputError(f"{where}: unknown form {form!r} (expected base, tool or local)")
    joints = field(doc, "joints", where, list)
    if not joints:
        raise InputError(f"{where}: 'joints' is empty")
    names, types, twists, origins = [], [], [], []
    for i, j in enumerate(joints):
        jw = f"{where}: joints[{i}]"
        field(j, "name", jw, str)
        names.append(text_field(j, "name", jw, ""))
        tname = field(j, "type", jw, str)
        if not isinstance(tname, str) or tname not in TYPE_FROM_NAME:
            raise InputError(f"{jw}: unknown type {tname!r} (expected revolute, prismatic or helical)")
        types.append(TYPE_FROM_NAME[tname])
        twists.append(numbers(field(j, "twist", jw), (6,), f"{jw}.twist"))
        if form == "local":
            origins.append(numbers(field(j, "origin", jw), (4, 4), f"{jw}.origin"))
    tool = field(doc, "tool", where, dict)
    meta = dict(robot=text_field(doc, "robot", where, ""), base_link=text_field(doc, "base_link", where, "base"),
                tip_link=text_field(doc, "tip_link", where, "tool"),
                length_unit=text_field(doc, "length_unit", where, ""))
    try:
        if form == "local":
            origins.append(numbers(field(tool, "origin", f"{where}: tool"), (4, 4), f"{where}: tool.origin"))
            lm = LocalPOE(np.array(origins), np.array(twists), tuple(types), tuple(names))
            return keep_as_read(from_local(lm, **meta), ("json", "local"), lm)
        if "pose" in tool:
            M = numbers(tool["pose"], (4, 4), f"{where}: tool.pose")
        elif "twist" in tool:
            M = lie.exp(numbers(tool["twist"], (6,), f"{where}: tool.twist"))
        else:
            raise InputError(f"{where}: tool needs 'pose' (4x4) or 'twist' (log of the pose)")
        if form == "tool":
            tm = ToolPOE(np.array(twists), M, tuple(types), tuple(names))
            return keep_as_read(from_tool(tm, **meta), ("json", "tool"), tm)
        return POEModel(np.array(twists), M, tuple(types), tuple(names), **meta)
    except ModelError as e:
        raise ModelError(f"{where}: {e}") from None
