"""Drake's parse of a checked SDFormat model: a MultibodyPlant without a SceneGraph, read from a private folder.

Without a SceneGraph Drake skips visual and collision geometry, so no mesh is ever opened and a missing one
never matters.  The folder holds the model and the copies of its includes the guard pass checked, and
nothing else; Drake's log messages are collected as notes instead of printed.
"""

from __future__ import annotations

import os
import re
import warnings

from poe2dh.errors import InputError, InputNote
from poe2dh.formats.sdf.guard import INCLUDES

__all__ = ['drake_plant']

#: The model's file in the folder Drake reads from (its includes sit beside it under their keys).
_MAIN = "poe2dh_model.sdf"


def _pydrake(where: str):
    try:
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import MultibodyPlant
    except ImportError:
        from poe2dh.errors import missing_dependency

        raise missing_dependency("pydrake", f"{where}: SDFormat input") from None
    return MultibodyPlant, Parser


class _DrakeLog:
    """Drake's log messages (its parser's warnings) collected while it reads, instead of printed."""

    def __init__(self):
        import logging

        self.logger, self.messages = logging.getLogger("drake"), []
        outer = self

        class Handler(logging.Handler):
            def emit(self, record):
                outer.messages.append((record.levelno >= logging.ERROR, record.getMessage()))

        self.handler = Handler()

    def __enter__(self):
        self.propagate, self.logger.propagate = self.logger.propagate, False
        self.logger.addHandler(self.handler)
        return self

    def __exit__(self, *exc):
        self.logger.removeHandler(self.handler)
        self.logger.propagate = self.propagate


def _message(msg: str, folder: str, where: str, names: dict) -> str:
    """Drake's (multi-line) message as one line, its copies' paths shown as the model names them."""
    for d in {folder, os.path.realpath(folder)}:
        msg = msg.replace(f"/{d}/{_MAIN}", where).replace(f"{d}/{_MAIN}", where)
        for key, name in names.items():
            msg = msg.replace(f"package://{INCLUDES}/{key}", name)
            msg = msg.replace(f"/{d}/{key}", name).replace(f"{d}/{key}", name)
        msg = msg.replace(d, "<the model's folder>")
    msg = "; ".join(line.strip() for line in msg.splitlines() if line.strip()) or "(no message)"
    # "FILE:LINE: error: what" as "line LINE: what" (the file is named before it)
    msg = re.sub(rf"^{re.escape(where)}:(\d+): (error|warning): ", r"line \1: ", msg)
    return re.sub(r"^(error|warning): ", "", msg)


def drake_plant(where: str, text: str, files: dict, names: dict | None = None, notes: bool = True):
    """Drake's finalized MultibodyPlant (no SceneGraph: geometry skipped) of the model text and its included files
    (key -> bytes), and the model instances it added; read from a private folder holding only those.

    Drake's warnings become notes (notes=False: dropped); its errors an InputError naming where.
    """
    import tempfile

    MultibodyPlant, Parser = _pydrake(where)
    names = names or {}
    log = _DrakeLog()
    with tempfile.TemporaryDirectory(prefix="poe2dh-sdf-") as d:
        for key, data in [(_MAIN, text.encode("utf-8")), *files.items()]:
            fd = os.open(os.path.join(d, key), os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
        plant = MultibodyPlant(0.0)
        parser = Parser(plant)
        parser.package_map().Add(INCLUDES, d)
        with log:
            try:
                instances = parser.AddModels(os.path.join(d, _MAIN))
            except Exception as e:  # Drake raises RuntimeError (sometimes other types) on what it cannot read
                # SDFormat's own reason (a pose of 5 numbers) is in its error log, Drake's message says where
                why = [re.sub(r"^SDFormat Error \[[^]]*\] Error Code \d+: Msg: ", "", m) for bad, m in log.messages
                       if bad]
                msg = _message(str(e) + "".join(f" ({w})" for w in dict.fromkeys(why)), d, where, names)
                if "not defined in SDF" in msg:
                    msg += (" (Drake refuses an element SDFormat does not define: remove it, or give it a namespace "
                            "of its own, <my:element> with xmlns:my on <sdf>, which Drake ignores)")
                raise InputError(f"{where}: Drake cannot read this model: {msg}") from None
            try:
                plant.Finalize()
            except Exception as e:
                msg = _message(str(e), d, where, names)
                if "loop" in msg:
                    msg = ("its joints form a loop, which Drake's MultibodyPlant does not model; poe2dh reads "
                           "serial chains: remove the joint that closes the loop, or read the robot's URDF")
                raise InputError(f"{where}: Drake cannot build this model: {msg}") from None
        if notes:
            for msg in dict.fromkeys(_message(m, d, where, names) for _, m in log.messages):
                warnings.warn(f"{where}: Drake: {msg}", InputNote, stacklevel=3)
    return plant, tuple(instances)
