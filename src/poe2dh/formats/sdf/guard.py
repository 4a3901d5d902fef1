"""The guard pass in front of Drake: the SDFormat model and every file it includes, read by us before Drake reads them.

Each file passes the roots check (the model's folder, its own package, the --package and --root folders,
after symlinks), the size bounds, the entity guard and a number guard (every number an ASCII decimal and
finite: Drake stops the process on some non-finite values instead of raising, and SDFormat reads C's
number syntax, 0x10 for 16, which no other reader shares).  ``<include>`` URIs resolve as SDFormat
resolves them -- relative to the including file, ``file://``, ``model://NAME`` and ``package://NAME`` (a
model folder's ``model.config`` picks its file, the highest version, else ``model.sdf``) -- through
--package, the root folders (NAME inside one), the model's own package and the ROS paths; network URIs
are never fetched.  Each include is renamed in the text to the key of its checked copy.
"""

from __future__ import annotations

import math
import os
import re
import warnings

from poe2dh.errors import InputError, InputNote

__all__ = ['INCLUDES', 'MAX_ELEMENTS', 'MAX_INCLUDES', 'MAX_INCLUDE_DEPTH', 'TABLE_COMMENT', 'gather', 'is_sdf']

#: Nested include depth and number of distinct files a model may pull in.
MAX_INCLUDE_DEPTH = 16
MAX_INCLUDES = 256

#: Elements the model may have once its includes are expanded (each include counted as often as it is used):
#: a robot has hundreds to a few thousand; a file including another ten times, ten levels deep, has 10^10.
#: Drake reads about 1000 included models a second (measured: 10^4 models, 44 000 elements, 12 s).
MAX_ELEMENTS = 20_000

#: The package Drake finds the checked copies of the includes in (its folder holds them and nothing else).
INCLUDES = "poe2dh_includes"

#: The XML comment the sdf export carries its D-H table in (n, base, rows, tool[, pitches]; metres, radians).
TABLE_COMMENT = "poe2dh_dh_table:"


def is_sdf(text: str) -> bool:
    """True when the XML's root element is <sdf> (content sniffing)."""
    head = text.lstrip("\ufeff \t\r\n")
    while head.startswith("<?") or head.startswith("<!--"):
        end = head.find("?>") + 2 if head.startswith("<?") else head.find("-->") + 3
        if end < 3:
            return False
        head = head[end:].lstrip()
    return re.match(r"<sdf(?![\w.:-])", head) is not None


def _excerpt(s: str, limit: int = 60) -> str:
    return repr(s if len(s) <= limit else s[:limit] + "...")


def _parse(text: str, where: str):
    """lxml's tree of the text, entities never expanded; a DOCTYPE with declarations or external ids refused."""
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)
    try:
        root = etree.fromstring(text.encode("utf-8"), parser)
    except etree.XMLSyntaxError as e:
        raise InputError(f"{where}: not well-formed XML: {_excerpt(str(e), 120)}") from None
    info = root.getroottree().docinfo
    dtd = info.internalDTD
    declares = dtd is not None and (list(dtd.iterentities()) or list(dtd.iterelements()))
    if info.system_url or info.public_id or declares:
        raise InputError(f"{where}: DOCTYPE with entity declarations or external references is refused "
                         "(a robot model never needs them)")
    return root


#: Attributes and element texts that are names, not numbers (the number guard leaves them alone).
_NAMED = {"name", "relative_to", "attached_to", "expressed_in", "canonical_link", "placement_frame", "version",
          "type", "filename", "parent", "child", "uri", "rotation_format", "degrees", "merge", "static",
          "element_id", "action", "frame"}

#: A token C's strtod (SDFormat's and Drake's number reader) reads whole as a number: decimal, hex, nan, inf.
_NUMERIC = re.compile(r"[+-]?(\d+\.?\d*(e[+-]?\d+)?|\.\d+(e[+-]?\d+)?|0x[0-9a-f]*\.?[0-9a-f]*(p[+-]?\d+)?|nan(\(\w*\))?"
                      r"|inf(inity)?)", re.I)


def _numbers(el, where: str) -> None:
    """Every number of the element (its text when a leaf, its attributes) an ASCII decimal and finite.

    Drake reads some non-finite values (a NaN joint limit, a NaN controller gain) into a failed
    condition that ends the process, and SDFormat reads C's number syntax (0x10 is 16), which no
    other reader of the file shares.  A value whose tokens are all numbers by C's reading is checked.
    """
    from poe2dh.textio.files import is_number

    def check(value, what):
        toks = value.split()
        if toks and all(_NUMERIC.fullmatch(t) for t in toks):
            for t in toks:
                if not is_number(t) or not math.isfinite(float(t)):
                    named = f" {el.get('name')!r}" if el.get("name") else ""
                    raise InputError(f"{where}: <{_tag(el)}>{named}{what}: not a finite decimal number: "
                                     f"{_excerpt(t)} (in {_excerpt(' '.join(toks))})")

    for key, value in el.attrib.items():
        if _local(key) not in _NAMED:
            check(value, f" attribute {_local(key)}")
    if len(el) == 0 and el.text and _local(el.tag) not in _NAMED:
        check(el.text, "")


def _local(tag) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _tag(el) -> str:
    """The element's tag as written (its prefix kept): drake:joint, not {http://drake.mit.edu}joint."""
    return f"{el.prefix}:{_local(el.tag)}" if el.prefix else _local(el.tag)


def _version(text: str | None):
    """An SDFormat version string -> tuple of ints for ordering (unparseable: ())."""
    try:
        return tuple(int(x) for x in (text or "").strip().split("."))
    except ValueError:
        return ()


class _Sources:
    """Where a model's includes come from: its folder, its own package, --package and --root, the ROS paths."""

    def __init__(self, path: str, roots, packages):
        from poe2dh.textio.roots import folder_of, roots_of

        self.path, self.packages = path, dict(packages or {})
        self.folder = folder_of(path)
        self.roots = list(roots_of(path, roots, packages))
        self.found = {}

    def package(self, name: str, scheme: str, where: str, uri: str) -> str:
        """The folder model://NAME or package://NAME names: --package, a root folder holding NAME (the model's
        own first, then --root), the model's own package, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH."""
        if name in self.found:
            return self.found[name]
        from poe2dh.formats.xacro import find_package

        hit = self.packages.get(name)
        how = "--package"
        if hit is None:
            hit = next((os.path.join(r, name) for r in self.roots if os.path.isdir(os.path.join(r, name))), None)
            how = "a root folder"
        if hit is None:
            found = find_package(name, None, self.folder)
            if found is not None:
                hit, how = found
                if how == "the model's own package":  # its files are the model's: allowed like its folder
                    self.roots.append(os.path.realpath(hit))
                else:
                    warnings.warn(f"{self.path}: {scheme}://{name} is {hit} (found through {how})", InputNote,
                                  stacklevel=5)
        if hit is None:
            raise InputError(f"{where}: <include> {uri!r}: no folder for {scheme}://{name} (looked for with "
                             "--package, in the model's folder and the --root folders, the model's own package, "
                             f"ROS_PACKAGE_PATH and AMENT_PREFIX_PATH); pass --package {name}=DIR or --root DIR")
        self.found[name] = hit
        return hit

    def resolve(self, uri: str, folder: str, where: str) -> tuple[str, str]:
        """(the file an <include> URI names, as SDFormat resolves it, and how: '' or the model.config's choice)."""
        m = re.match(r"([A-Za-z][A-Za-z0-9+.-]*)://(.*)", uri, re.S)
        if m is None:
            target = os.path.join(folder, uri)
        else:
            scheme, rest = m.group(1).lower(), m.group(2)
            if scheme == "file":
                target = rest
            elif scheme in ("model", "package"):
                name, _, sub = rest.partition("/")
                if not name:
                    raise InputError(f"{where}: <include> {uri!r}: no package or model name after {scheme}://")
                target = os.path.join(self.package(name, scheme, where, uri), sub)
            else:
                raise InputError(f"{where}: <include> {uri!r}: {scheme}:// URIs are never fetched (poe2dh reads "
                                 "local files only); download the model and include it by path, model:// or "
                                 "package://, with --root or --package for its folder")
        target = os.path.normpath(os.path.join(folder, target))
        return self._model_file(target, where, uri) if os.path.isdir(target) else (target, "")

    def _model_file(self, folder: str, where: str, uri: str) -> tuple[str, str]:
        """A model folder's file: the model.config <sdf> of the highest version, else model.sdf (SDFormat's rule)."""
        from poe2dh.textio.roots import read_included

        config = os.path.join(folder, "model.config")
        if not os.path.lexists(config):
            if os.path.lexists(os.path.join(folder, "model.sdf")):
                return os.path.join(folder, "model.sdf"), ""
            raise InputError(f"{where}: <include> {uri!r}: the folder {folder} has neither a model.config nor a "
                             "model.sdf")
        text = read_included(config, self.roots, where, f"<include> {uri!r}: model.config")
        root = _parse(text, config)
        sdfs = [el for el in root.findall("sdf") if (el.text or "").strip()]
        if root.tag != "model" or not sdfs:
            raise InputError(f"{config}: expected <model> with an <sdf> element naming the model's file")
        best = max(sdfs, key=lambda el: _version(el.get("version"))) if any(
            _version(el.get("version")) for el in sdfs) else sdfs[0]
        return os.path.join(folder, best.text.strip()), f" (its model.config names {best.text.strip()!r})"


def gather(path: str, text: str, roots=(), packages=None) -> tuple[str, dict, dict, tuple | None, set]:
    """(model text for Drake, {key: bytes}, {key: the URI as written}, the carried D-H table or None, the names of
    the joints that mimic another: SDFormat's <mimic> or Drake's <drake:mimic>, in any of the files).

    Each file an <include> names is read here through the guards and renamed in the text to a key Drake
    finds beside the model in its folder, so Drake opens no file of its own.
    """
    from lxml import etree

    from poe2dh.textio.files import MAX_BYTES
    from poe2dh.textio.roots import read_included

    src = _Sources(path, roots, packages)
    files, names, keys, trees, mimics = {}, {}, {}, {}, set()
    budget = {"bytes": len(text)}

    def visit(text, where, folder, stack):
        root = _parse(text, where)
        changed = False
        for el in root.iter():
            if not isinstance(el.tag, str):
                continue
            _numbers(el, where)
            if _local(el.tag) == "mimic" and el.getparent() is not None:
                joint = el.getparent() if _local(el.getparent().tag) == "joint" else el.getparent().getparent()
                if joint is not None and joint.get("name"):
                    mimics.add(joint.get("name"))
            if el.tag != "include":
                continue
            uri_el = el.find("uri")
            uri = (uri_el.text or "").strip() if uri_el is not None else ""
            if not uri:
                raise InputError(f"{where}: <include> without a <uri>")
            if len(stack) > MAX_INCLUDE_DEPTH:
                raise InputError(f"{where}: includes nested deeper than {MAX_INCLUDE_DEPTH}")
            full, via = src.resolve(uri, folder, where)
            real = os.path.realpath(full)
            if real in stack:
                raise InputError(f"{where}: <include> {uri!r} includes itself (loop)")
            key = keys.get(real)
            if key is None:
                if len(keys) >= MAX_INCLUDES:
                    raise InputError(f"{path}: more than {MAX_INCLUDES} included files")
                sub = read_included(full, src.roots, where, f"<include> {uri!r}{via}",
                                    hint="pass --root DIR or --package NAME=DIR to allow files inside DIR")
                budget["bytes"] += len(sub)
                if budget["bytes"] > MAX_BYTES:
                    raise InputError(f"{path}: the model and its includes are over the {MAX_BYTES} byte limit")
                ext = os.path.splitext(real)[1].lower()
                key = keys[real] = f"poe2dh{len(keys)}{ext if ext in ('.sdf', '.urdf', '.xml') else '.sdf'}"
                sub_text, trees[key] = visit(sub, full, os.path.dirname(real), stack + [real])
                files[key], names[key] = sub_text.encode("utf-8"), uri
            uri_el.text = f"package://{INCLUDES}/{key}"
            changed = True
        return (etree.tostring(root, encoding="unicode") if changed else text), root

    try:
        text, root = visit(text, path, src.folder, [os.path.realpath(path)] if not path.startswith("<") else [])
    except InputError as e:  # an included file's error names the model it was included into, too
        if str(e).startswith(path):
            raise
        raise InputError(f"{path}: {e}") from None
    if root.tag != "sdf":
        other = {"robot": "a URDF: name it .urdf", "mujoco": "MuJoCo MJCF: name it .xml"}.get(root.tag)
        raise InputError(f"{path}: root element is <{_tag(root)}>, expected <sdf>"
                         + (f" (this is {other}, or pass --input-format)" if other else ""))
    if not root.get("version"):
        raise InputError(f"{path}: <sdf> has no version attribute (SDFormat needs one, e.g. version=\"1.9\")")
    _bound_size(path, root, trees)
    return text, files, names, _carried_table(root), mimics


def _bound_size(path: str, root, trees: dict) -> None:
    """Refuse a model whose includes would expand it beyond MAX_ELEMENTS (an include counted each time it is used)."""
    memo = {}

    def size(el) -> int:
        if not isinstance(el.tag, str):
            return 0
        if el.tag == "include":
            key = (el.findtext("uri") or "").strip().rpartition("/")[2]
            if key not in memo:
                memo[key] = 0  # a loop was refused before; count a file once while it is being counted
                memo[key] = size(trees[key]) if key in trees else 0
            return 1 + memo[key]
        return 1 + sum(size(c) for c in el)

    total = size(root)
    if total > MAX_ELEMENTS:
        raise InputError(f"{path}: the model expands to {total} elements with its includes (at most {MAX_ELEMENTS})")


def _carried_table(root) -> tuple | None:
    """The numbers of a TABLE_COMMENT comment directly inside the model (the sdf export's), or None."""
    from lxml import etree

    for model in [root, *root.findall("model"), *root.findall("world/model")]:
        for node in model:
            if isinstance(node, etree._Comment) and node.text.strip().startswith(TABLE_COMMENT):
                toks = node.text.strip()[len(TABLE_COMMENT):].split()
                from poe2dh.textio.files import is_number

                if toks and all(is_number(t) for t in toks):
                    return tuple(float(t) for t in toks)
                return None
    return None
