"""xacro input: compiled to URDF text with includes guarded and packages found, before the URDF reader sees it.

``$(find PKG)`` is resolved from ``--package PKG=DIR`` first, then the model's own package (the nearest
folder above it whose package.xml names PKG), then ``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH`` (the
user's own ROS set-up; a note says which found it).  Files are read only from the model's folder, its own
package, the --package folders and the --root folders: a package found on a ROS path is known by its
place, but its files are read only inside a --root.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import warnings

from poe2dh.errors import InputError, InputNote
from poe2dh.textio.files import refuse_entities

__all__ = ['args_ignored', 'declares_xacro', 'find_package', 'read_urdf_text']


_INCLUDE = re.compile(r"<xacro:include\b[^>]*\bfilename\s*=\s*[\"']([^\"']+)[\"']")


_FIND = re.compile(r"^\$\(find\s+([^)\s]+)\)")

_FIND_ANY = re.compile(r"\$\(find\s+([^)\s$]+)\)")

_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")

_XACRO_NS = re.compile(r"<robot\b[^>]*\bxmlns:xacro\s*=")

_COMMENT = re.compile(r"<!--.*?-->", re.S)

_XACRO_USE = re.compile(r"<xacro:|\$\{|\$\(")


def declares_xacro(text: str) -> bool:
    """True when the root <robot> declares the xacro namespace and the text (outside comments) uses xacro:
    a xacro element, ${...} or $(...) -- a .urdf that is really xacro.  Many compiled URDFs keep the
    declaration alone, and are plain URDF."""
    m = _XACRO_NS.search(text)
    return m is not None and _XACRO_USE.search(_COMMENT.sub("", text[m.start():])) is not None


def args_ignored(path: str, args: dict) -> None:
    """A note: xacro arguments given for an input that is not xacro (compare's other model, a batch's URDFs)."""
    shown = " ".join(f"{k}:={v}" for k, v in args.items())
    warnings.warn(f"{path}: xacro arguments ({shown}) ignored: not a xacro model", InputNote, stacklevel=4)


def _relay_xacro_messages(path: str, printed: str) -> None:
    """xacro prints its warnings on stderr, coloured, each with a 'when processing file: string' line:
    relay each warning once as one poe2dh note naming the file (its errors become the InputError instead)."""
    from poe2dh.textio.escape import visible

    seen = set()
    for line in _ANSI.sub("", printed).splitlines():
        line = line.strip()
        if not line or line.startswith("when processing file:") or line in seen:
            continue
        seen.add(line)
        text = line[len("warning:"):].strip() if line.startswith("warning:") else line
        warnings.warn(f"{path}: xacro: {visible(text)}", InputNote, stacklevel=4)


def _own_package(folder: str, name: str) -> str | None:
    """The nearest folder at or above folder whose package.xml names the package (xacro's walk up), if any."""
    d = folder
    while True:
        manifest = os.path.join(d, "package.xml")
        if os.path.isfile(manifest):
            with contextlib.suppress(OSError, UnicodeDecodeError):
                with open(manifest, encoding="utf-8") as fh:
                    if re.search(rf"<name>\s*{re.escape(name)}\s*</name>", fh.read(65536)):
                        return d
        parent = os.path.dirname(d)
        if parent == d:
            return None
        d = parent


def find_package(name: str, packages: dict | None, folder: str) -> tuple[str, str] | None:
    """(folder of ROS package name, what found it), in the order --package, the model's own package,
    ROS_PACKAGE_PATH (ROS 1: packages anywhere below its folders), AMENT_PREFIX_PATH (ROS 2's ament index:
    PREFIX/share/ament_index/resource_index/packages/NAME marks PREFIX/share/NAME); None if none has it."""
    if packages and name in packages:
        return packages[name], "--package"
    own = _own_package(folder, name)
    if own:
        return own, "the model's own package"
    ros = [p for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    if ros:
        import rospkg

        with contextlib.suppress(rospkg.ResourceNotFound):
            return rospkg.RosPack(ros_paths=ros).get_path(name), "ROS_PACKAGE_PATH"
    for prefix in (p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p):
        share = os.path.join(prefix, "share")
        if os.path.isfile(os.path.join(share, "ament_index", "resource_index", "packages", name)):
            return os.path.join(share, name), "AMENT_PREFIX_PATH"
    return None


def _guard_includes(path: str, text: str, ctx: dict, seen: set) -> None:
    """Apply the roots check, entity guard and size limit to every file a xacro includes, before xacro parses it;
    find every package a text names with $(find PKG) (into ctx["found"]).

    Resolves plain paths (relative to the including file) and $(find PKG); includes it cannot resolve, or
    that do not exist, are left to xacro, which reports them.
    """
    from poe2dh.textio.roots import read_included

    for name in _FIND_ANY.findall(text):
        if name not in ctx["found"]:
            ctx["found"][name] = find_package(name, ctx["packages"], ctx["folder"])
    for target in _INCLUDE.findall(text):
        m = _FIND.match(target)
        if m:
            hit = ctx["found"].get(m.group(1))
            if hit is None:
                continue
            target = hit[0] + target[m.end():]
        elif "$(" in target or "${" in target or any(c in target for c in "*?["):
            continue
        full = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(path)), target))
        if full in seen or not os.path.lexists(full):
            continue
        seen.add(full)
        sub = read_included(full, ctx["roots"], path, f"include of {target!r}",
                            hint="pass --root DIR or --package NAME=DIR for it, or --trust-xacro")
        refuse_entities(sub, full)
        _guard_includes(full, sub, ctx, seen)


def read_urdf_text(path: str, packages: dict | None = None, trust_xacro: bool = False, *, roots=(),
                   args: dict | None = None, text: str | None = None, xacro: bool | None = None) -> str:
    """URDF text of a .urdf file, or of a xacro compiled with xacrodoc (extra 'xacro').

    ``text``: the content when already read (path is then its label); ``xacro``: expand it (default: a
    .xacro name); ``args``: xacro arguments; ``roots``: more folders includes may come from.  xacro
    expressions go through poe2dh.xacro_safe (no Python, no environment, files only from the model's
    folders and roots) unless trust_xacro.
    """
    from poe2dh.textio.files import read_text
    from poe2dh.textio.roots import folder_of, roots_of

    if text is None:
        text = read_text(path)
    refuse_entities(text, path)
    if xacro is None:
        xacro = path.lower().endswith(".xacro")
    if not xacro:
        if args:
            args_ignored(path, args)
        return text
    try:
        from xacrodoc import XacroDoc
        from xacrodoc import packages as xpackages

        from poe2dh.sandbox import evaluator
    except ImportError:
        raise InputError(f"{path}: xacro input needs xacrodoc: pip install 'poe2dh[xacro]'") from None
    folder = folder_of(path)
    allowed = roots_of(path, roots, packages)
    ctx = {"packages": packages, "folder": folder, "found": {}, "roots": None if trust_xacro else allowed}
    try:
        _guard_includes(path, text, ctx, {os.path.abspath(path)})
    except InputError as e:
        if str(e).startswith(f"{path}: "):
            raise
        raise InputError(f"{path}: in an included file: {e}") from None
    found = {k: v for k, v in ctx["found"].items() if v is not None}
    for name, (where, how) in found.items():
        if how in ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH"):  # the user's own set-up, said once per read
            warnings.warn(f"{path}: $(find {name}) is {where} (found through {how})", InputNote, stacklevel=2)
    try:
        cwd = os.getcwd()
        xpackages.reset()  # each read starts from the default look-up, then ours
        try:
            # before the chdir: relative package folders are the caller's
            xpackages.update_package_cache({k: v for k, (v, _) in found.items()})
            # Includes resolve relative to the including file, as xacro does; meshes never
            # matter for kinematics, so package:// paths are left unresolved.
            os.chdir(folder)
            printed = io.StringIO()
            label = os.path.join(folder, os.path.basename(path)) if not path.startswith("<") else \
                os.path.join(folder, "model.xacro")
            with evaluator.guard(label, packages, trusted=trust_xacro, label=path, roots=allowed), \
                    contextlib.redirect_stderr(printed):
                text = XacroDoc.from_string(text, subargs=dict(args or {}), resolve_packages=False,
                                            rootdir=folder).to_urdf_string()
            _relay_xacro_messages(path, printed.getvalue())
        finally:
            os.chdir(cwd)
            # xacrodoc keeps package folders in a process-wide finder: without this a later read
            # (another file, or no --package) would still find them
            xpackages.reset()
    except InputError:
        raise
    except Exception as e:  # xacro raises many types; all mean a bad file for us
        raise InputError(f"{path}: xacro failed: {_xacro_message(e)}") from None
    refuse_entities(text, path)
    return text


def _xacro_message(e: Exception) -> str:
    msg = str(e).splitlines()[0] if str(e) else type(e).__name__
    if msg.startswith("<class"):  # xacrodoc: "<class ...>: M M" repeats its message
        msg = msg.split(">:", 1)[-1].strip()
        if len(msg) % 2 == 1 and msg[: len(msg) // 2] == msg[len(msg) // 2 + 1:]:
            msg = msg[: len(msg) // 2]
    m = re.search(r"Package not found: (\S+)", msg)
    if m:
        msg += (f" (looked for with --package, the model's own package, ROS_PACKAGE_PATH and AMENT_PREFIX_PATH); "
                f"pass --package {m.group(1)}=DIR")
    return msg
