"""How a model's text arrives (a file, standard input, a string) and which reader its kind is.

The kind is --input-format's, else the file's extension, else (standard input, a string) the
content's: XML by its root element (<robot>, <mujoco>, <sdf>), JSON, YAML (a ``schema:`` line), a D-H CSV (its header), else a
POE matrix.  A model's text where a file name belongs (``poe2dh.load(xml_text)``) is named as such.
"""

from __future__ import annotations

import os
import re
import sys

from poe2dh.errors import InputError
from poe2dh.textio.files import MAX_BYTES, decode_text
from poe2dh.textio.roots import STDIN

__all__ = ["INPUT_FORMATS", "STDIN", "excerpt", "kind", "looks_like_text", "read_stdin", "sniff"]


#: The extension each --input-format reads the input as.
INPUT_FORMATS = {"urdf": ".urdf", "xacro": ".xacro", "mjcf": ".xml", "sdf": ".sdf", "json": ".json", "yaml": ".yaml",
                 "csv": ".csv", "txt": ".txt"}


def looks_like_text(path: str) -> bool:
    """A model's text passed where a file name belongs (no file name holds a newline or starts with '<' or '{')."""
    head = path.lstrip("\ufeff \t\r\n")
    return ("\n" in path or head[:1] in ("<", "{")) and not os.path.exists(path)


def excerpt(text: str) -> str:
    """The text's start, whitespace collapsed, for a message."""
    head = " ".join(text.split())
    return f"it starts {head[:40]!r}" if len(head) > 40 else repr(head)


def read_stdin() -> str:
    """Standard input's text, at most MAX_BYTES of UTF-8 (the same checks as a file's)."""
    stream = getattr(sys.stdin, "buffer", None)
    if stream is None:
        raise InputError("-: standard input is closed")
    try:
        data = stream.read(MAX_BYTES + 1)
    except OSError as e:
        raise InputError(f"-: cannot read standard input: {e.strerror or e}") from None
    return decode_text(data, STDIN)


def kind(label: str, input_format: str | None, text: str | None) -> str:
    """The extension the input is read by: --input-format's, the file's own, or (text input) the content's."""
    if input_format is not None:
        if input_format not in INPUT_FORMATS:
            raise InputError(f"unknown input format {input_format!r} (expected one of {', '.join(INPUT_FORMATS)})")
        return INPUT_FORMATS[input_format]
    if text is None:
        return os.path.splitext(label)[1].lower()
    return sniff(text, label)


def sniff(text: str, label: str) -> str:
    """The extension text would carry: XML by its root element, JSON, YAML (a schema line), a D-H CSV, else a POE matrix."""
    from poe2dh.formats.mjcf.reader import is_mjcf
    from poe2dh.formats.sdf.reader import is_sdf

    head = text.lstrip("\ufeff \t\r\n")
    if head.startswith("<"):
        if is_mjcf(head):
            return ".xml"
        if is_sdf(head):
            return ".sdf"
        if re.search(r"<robot\b", head):
            from poe2dh.formats.xacro import declares_xacro

            return ".xacro" if declares_xacro(head) else ".urdf"
        raise InputError(f"{label}: XML, but neither a URDF (<robot>), an MJCF (<mujoco>) nor an SDFormat (<sdf>) "
                         "model; pass --input-format")
    if head.startswith("{"):
        return ".json"
    if re.search(r"^schema\s*:", text, re.M):
        return ".yaml"
    from poe2dh.formats.dh_csv import is_dh_csv

    return ".csv" if is_dh_csv(text) else ".txt"
