"""xacro input: compiled to URDF text with includes guarded, before the URDF reader sees it."""

from __future__ import annotations

import contextlib
import io
import os
import re
import warnings

from poe2dh.errors import InputError, InputNote
from poe2dh.formats._io import _refuse_entities

__all__ = ['read_urdf_text']


_INCLUDE = re.compile(r"<xacro:include\b[^>]*\bfilename\s*=\s*[\"']([^\"']+)[\"']")


_FIND = re.compile(r"^\$\(find\s+([^)\s]+)\)")

_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


def _relay_xacro_messages(path: str, printed: str) -> None:
    """xacro prints its warnings on stderr, coloured, each with a 'when processing file: string' line:
    relay each warning once as one poe2dh note naming the file (its errors become the InputError instead)."""
    from poe2dh.formats._escape import visible

    seen = set()
    for line in _ANSI.sub("", printed).splitlines():
        line = line.strip()
        if not line or line.startswith("when processing file:") or line in seen:
            continue
        seen.add(line)
        text = line[len("warning:"):].strip() if line.startswith("warning:") else line
        warnings.warn(f"{path}: xacro: {visible(text)}", InputNote, stacklevel=4)


def _guard_includes(path: str, text: str, packages: dict | None, seen: set) -> None:
    """Apply the entity guard and size limit to every file a xacro includes, before xacro parses it.

    Resolves plain paths (relative to the including file) and $(find PKG) from
    --package; includes it cannot resolve are left to xacro, which reports them.
    """
    from poe2dh.formats._io import read_text

    for target in _INCLUDE.findall(text):
        m = _FIND.match(target)
        if m:
            if not packages or m.group(1) not in packages:
                continue
            target = packages[m.group(1)] + target[m.end():]
        elif "$(" in target:
            continue
        full = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(path)), target))
        if full in seen or not os.path.exists(full):
            continue
        seen.add(full)
        sub = read_text(full)
        _refuse_entities(sub, full)
        _guard_includes(full, sub, packages, seen)


def read_urdf_text(path: str, packages: dict | None = None, trust_xacro: bool = False) -> str:
    """URDF text of a .urdf file, or of a .xacro compiled with xacrodoc (extra 'xacro').

    xacro expressions go through poe2dh.xacro_safe (no Python, no environment, files only from the
    model's folders) unless trust_xacro.
    """
    from poe2dh.formats._io import read_text

    text = read_text(path)
    _refuse_entities(text, path)
    if path.lower().endswith(".xacro"):
        try:
            from xacrodoc import XacroDoc
            from xacrodoc import packages as xpackages

            from poe2dh.formats import xacro_safe
        except ImportError:
            raise InputError(f"{path}: .xacro input needs xacrodoc: pip install 'poe2dh[xacro]'") from None
        try:
            _guard_includes(path, text, packages, {os.path.abspath(path)})
        except InputError as e:
            raise InputError(f"{path}: in an included file: {e}") from None
        try:
            # Includes resolve relative to the including file, as xacro does; meshes never
            # matter for kinematics, so package:// paths are left unresolved.
            full = os.path.abspath(path)  # before the chdir: path may be relative to the caller's folder
            cwd = os.getcwd()
            xpackages.reset()  # each read starts from the default look-up (ROS_PACKAGE_PATH as it is now)
            try:
                if packages:  # before the chdir too: relative package folders are the caller's
                    xpackages.update_package_cache(packages)
                os.chdir(os.path.dirname(full))
                printed = io.StringIO()
                with xacro_safe.guard(full, packages, trusted=trust_xacro, label=path), \
                        contextlib.redirect_stderr(printed):
                    text = XacroDoc.from_file(full, walk_up=True,
                                              resolve_packages=False).to_urdf_string()
                _relay_xacro_messages(path, printed.getvalue())
            finally:
                os.chdir(cwd)
                # xacrodoc keeps --package folders and every walked-up file's packages in a process-wide
                # finder: without this a later read (another file, or no --package) would still find them
                xpackages.reset()
        except InputError:
            raise
        except Exception as e:  # xacro raises many types; all mean a bad file for us
            msg = str(e).splitlines()[0] if str(e) else type(e).__name__
            if msg.startswith("<class"):  # xacrodoc: "<class ...>: M M" repeats its message
                msg = msg.split(">:", 1)[-1].strip()
                if len(msg) % 2 == 1 and msg[: len(msg) // 2] == msg[len(msg) // 2 + 1:]:
                    msg = msg[: len(msg) // 2]
            raise InputError(f"{path}: xacro failed: {msg}") from None
        _refuse_entities(text, path)
    return text
