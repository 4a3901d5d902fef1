"""Which format an output file gets: ``--format`` when given, else the extension of ``-o``; a batch's folder.

A file's name says what it holds (``convert robot.urdf -o robot.json`` is a JSON table, read back as
one), so an output named after one format never holds another: with no ``--format`` the extension
picks it, a ``--format`` the extension contradicts is refused, and an extension naming a format the
command does not write is refused too (naming what it does write).  An unknown extension (or none,
or stdout) leaves the format to ``--format`` or its default.
"""

from __future__ import annotations

import os

from poe2dh.errors import InputError

#: What a file's extension says it holds, for the refusals (the formats of every command, and images).
KINDS = {".txt": "text (or a POE matrix)", ".json": "JSON", ".csv": "CSV", ".yaml": "YAML", ".yml": "YAML",
         ".md": "markdown", ".tex": "LaTeX", ".m": "a MATLAB script", ".py": "a Python (rtb) script",
         ".urdf": "a URDF", ".xacro": "a xacro file", ".xml": "an MJCF model", ".sdf": "an SDFormat model",
         ".png": "an image",
         ".svg": "an image", ".pdf": "an image"}

#: Per command: the option holding the format of -o, the format each extension means, the default.
REPORTS = {".txt": "text", ".json": "json"}
FORMAT_OF = {
    "convert": ({".txt": "text", ".json": "json", ".csv": "csv", ".yaml": "yaml", ".yml": "yaml", ".md": "markdown",
                 ".tex": "latex", ".m": "matlab", ".py": "rtb", ".urdf": "urdf", ".xml": "mjcf", ".sdf": "sdf"},
                "text"),
    "dh2poe": ({".json": "json", ".txt": "txt"}, "text"),
    "verify": (REPORTS, "text"),
    "identifiability": (REPORTS, "text"),
}

#: Other table or model outputs, named by their own options: (extension -> format, default for other names).
TABLES = {".json": "json", ".csv": "csv", ".yaml": "yaml", ".yml": "yaml"}
POE_OUTPUTS = {".json": "json", ".txt": "txt"}


def _ext(path) -> str:
    return "" if path in (None, "-") else os.path.splitext(str(path))[1].lower()


def resolve_format(args) -> None:
    """Set args.format from -o when --format was not given (None); InputError when the two disagree."""
    spec = FORMAT_OF.get(getattr(args, "command", None))
    if spec is None:
        return
    by_ext, default = spec
    path = getattr(args, "output", None)
    ext = _ext(path)
    named = by_ext.get(ext)
    if named is None and ext in KINDS:
        raise InputError(f"-o {path}: {args.command} does not write {KINDS[ext]}; it writes "
                         f"{_listing(by_ext, default)}{_hint(args.command, ext)}")
    if args.format is None:
        args.format = named or default
    elif named is not None and named != args.format:
        raise InputError(f"-o {path} names a {named} file, but --format is {args.format}; drop --format (the "
                         f"extension decides) or name the file {_first_ext(by_ext, args.format)}")


def output_format(path, by_ext: dict, default: str, option: str, command: str) -> str:
    """The format of a table or model output named by option (--truth, --poe-output, calibrate -o)."""
    ext = _ext(path)
    if ext in by_ext:
        return by_ext[ext]
    if ext in KINDS:
        raise InputError(f"{option} {path}: {command} writes {_listing(by_ext, default)} there, not {KINDS[ext]}"
                         f"{_hint(command, ext)}")
    return default


def _listing(by_ext: dict, default: str) -> str:
    """'json (.json), txt (.txt), or text under any other name'."""
    inverse = {}
    for ext, fmt in by_ext.items():
        inverse.setdefault(fmt, []).append(ext)
    return ", ".join(f"{fmt} ({'/'.join(exts)})" for fmt, exts in inverse.items()) + \
        f", or {default} under any other name"


def _first_ext(by_ext: dict, fmt: str) -> str:
    return next((e for e, f in by_ext.items() if f == fmt), "with another extension")


def _hint(command: str, ext: str) -> str:
    """How to get the table or model file that name asks for, from a command that writes a table or model."""
    if command in ("dh2poe", "simulate", "calibrate") and ext in FORMAT_OF["convert"][0] and ext not in REPORTS:
        fmt = FORMAT_OF["convert"][0][ext]
        return f"; write a table, then 'poe2dh convert TABLE --format {fmt}'"
    return ""


#: The options naming an output file, as the user typed them.
FILE_OPTIONS = (("output", "-o"), ("truth", "--truth"), ("poe_output", "--poe-output"), ("urdf_output", "--urdf-output"))


def check_files(args) -> None:
    """A single run's outputs are files: a name ending in '/' (a folder, as a batch takes) is refused."""
    for attr, flag in FILE_OPTIONS:
        path = getattr(args, attr, None)
        if path and path.endswith(("/", os.sep)):
            raise InputError(f"{flag} {path}: names a folder, but one input writes one file; name the file "
                             f"(a folder is for several inputs)")


def check_folder(path: str) -> None:
    """A batch's -o is a folder: one that exists, or a new name ending in '/'; InputError otherwise."""
    if os.path.isdir(path):
        return
    if os.path.exists(path):
        raise InputError(f"-o {path}: several inputs write one file each into -o FOLDER, and this is a file")
    if not path.endswith(("/", os.sep)):
        raise InputError(f"-o {path}: several inputs write one file each into a folder; name an existing folder, "
                         f"or end a new one's name with / (-o {path}/)")
