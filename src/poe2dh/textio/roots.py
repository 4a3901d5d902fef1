"""Which folders a model may pull files from (its own folder, --root, --package), and the check each such file passes.

A model's includes (MJCF, xacro) and packages are read only from inside these folders, compared after
every symlink and '..' is resolved (realpath): a link inside the model's folder that points out of it
leads out of it.  Only regular files are opened: a FIFO or a device could block or never end.
"""

from __future__ import annotations

import os
import stat

from poe2dh.errors import InputError

__all__ = ["STDIN", "folder_of", "inside", "read_included", "roots_of"]

#: The label a model read from standard input (or given as text) carries; its folder is the current one.
STDIN = "<stdin>"


def folder_of(path: str) -> str:
    """The real folder a model's relative references start from: its own, or the current one for text input."""
    if path.startswith("<"):
        return os.path.realpath(os.getcwd())
    return os.path.realpath(os.path.dirname(os.path.abspath(path)))


def roots_of(path: str, roots=(), packages: dict | None = None) -> tuple[str, ...]:
    """The model's folder, then each --root and --package folder, as real paths."""
    extra = [os.path.realpath(os.fspath(r)) for r in roots or ()]
    extra += [os.path.realpath(d) for d in (packages or {}).values()]
    return tuple(dict.fromkeys([folder_of(path), *extra]))


def inside(path: str, roots) -> bool:
    """True if path, with its symlinks resolved, is one of the roots or lies below one."""
    real = os.path.realpath(path)
    return any(real == r or real.startswith(r.rstrip(os.sep) + os.sep) for r in roots)


def read_included(full: str, roots, where: str, what: str, hint: str = "pass --root DIR to allow files inside DIR") -> str:
    """The text of a file a model pulls in (what: e.g. "<include file='a.xml'>"), after the roots and file-kind checks.

    InputError naming where, what and --root if the file lies outside every root (roots None: anywhere, for
    a model the user trusts); naming the file if it is
    missing, not a regular file (FIFO, device, socket, folder), too large or not UTF-8 text.
    """
    from poe2dh.textio import files

    real = os.path.realpath(full)
    if roots is not None and not inside(real, roots):
        link = "" if real == os.path.normpath(os.path.abspath(full)) else f" (a link to {real})"
        raise InputError(f"{where}: {what}{link} is outside the model's folder {roots[0]}"
                         f"{' and the --root folders' if len(roots) > 1 else ''}; {hint}")
    try:
        mode = os.stat(real).st_mode
    except FileNotFoundError:
        raise InputError(f"{where}: {what}: {full}: no such file") from None
    except OSError as e:
        raise InputError(f"{where}: {what}: {full}: cannot read: {e.strerror}") from None
    if not stat.S_ISREG(mode):
        raise InputError(f"{where}: {what}: {full}: not a regular file (a FIFO, device or folder is never opened)")
    return files.read_text(real)
