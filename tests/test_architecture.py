"""The package's layering: each layer imports only from the layers below it, no import cycle, no
god module, no god package, no god function, and no private name used outside the module that owns it.
Function-level imports count too: a lazy import is still a dependency.

Layers, bottom up: errors -> core, textio -> conversion, sandbox -> formats -> io -> checks, views;
calibration (on conversion, core and textio alone) -> cli; the package face over all but cli.
``python tests/test_architecture.py`` prints each layer's lines, share and imports as the code has them.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "poe2dh"

#: What each layer may import from (besides itself and errors).
ALLOWED = {
    "errors": set(),
    "core": set(),
    "textio": set(),
    "sandbox": {"textio"},
    "conversion": {"core"},
    "formats": {"core", "conversion", "textio", "sandbox"},
    "io": {"core", "conversion", "textio", "formats"},
    "checks": {"core", "conversion", "textio", "formats", "io"},
    "calibration": {"core", "conversion", "textio"},
    "views": {"core", "conversion", "textio", "formats", "io"},
    "cli": {"core", "conversion", "textio", "formats", "io", "checks", "calibration", "views"},
    "__main__": {"cli"},
    "__init__": {"core", "conversion", "textio", "formats", "io", "checks", "calibration", "views"},
}
#: About 500 lines: past that a module holds more than one idea.
MAX_LINES = 520
#: A function longer than this is several steps: name them.
MAX_FUNCTION_LINES = 120
#: No package holds more than this share of the source lines: past it a folder is several kinds of thing.
MAX_PACKAGE_SHARE = 1 / 3


def modules():
    for p in sorted(SRC.rglob("*.py")):
        parts = list(p.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(["poe2dh", *parts]), p


def imported_module(node: ast.ImportFrom, pkg: str) -> str:
    """The module a from-import names, a relative one resolved against the importing module's package."""
    if not node.level:
        return node.module or ""
    base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def imports_of(name: str, path: Path) -> set[str]:
    """Every poe2dh module this one imports (absolute or relative, at any depth of the code)."""
    tree = ast.parse(path.read_text())
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == "poe2dh")
        elif isinstance(node, ast.ImportFrom):
            mod = imported_module(node, pkg)
            if mod.split(".")[0] != "poe2dh":
                continue
            out.add(mod)
            for a in node.names:  # `from poe2dh.core import lie` imports the module poe2dh.core.lie
                sub = SRC.joinpath(*mod.split(".")[1:], a.name)
                if sub.with_suffix(".py").exists() or (sub / "__init__.py").exists():
                    out.add(f"{mod}.{a.name}")
    out.discard(name)
    return out


GRAPH = {name: imports_of(name, path) for name, path in modules()}


def layer(mod: str) -> str:
    parts = mod.split(".")
    return "__init__" if len(parts) == 1 else parts[1]


@pytest.mark.parametrize("mod", sorted(GRAPH))
def test_imports_follow_the_layers(mod):
    mine = layer(mod)
    bad = sorted(m for m in GRAPH[mod] if m != "poe2dh" and layer(m) not in ALLOWED[mine] | {mine, "errors"})
    assert not bad, f"{mod} ({mine}) imports {bad}; {mine} may import only {sorted(ALLOWED[mine])}"


def cycle(graph) -> list[str] | None:
    """The first import cycle a depth-first walk meets, or None."""
    state, stack = {}, []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n in graph and n not in state:
                found = visit(n)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_no_import_cycle():
    # A package's face imports its own modules; a module importing its package face is no cycle of code.
    graph = {m: {n for n in deps if not (m.startswith(n + ".") or n == "poe2dh")} for m, deps in GRAPH.items()}
    found = cycle(graph)
    assert found is None, "import cycle: " + " -> ".join(found)


def test_the_checks_can_fail():
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b"}, "b": set()}) is None
    assert "formats" not in ALLOWED["core"] and layer("poe2dh.formats.urdf.reader") == "formats"
    assert not ALLOWED["textio"] and "core" not in ALLOWED["sandbox"]  # neither knows a robot


def test_no_module_is_a_god_module():
    size = {n: len(p.read_text().splitlines()) for n, p in modules()}
    over = {n: k for n, k in size.items() if k > MAX_LINES}
    assert not over, f"modules over {MAX_LINES} lines: {over}"


def is_private(name: str) -> bool:
    """_name, but not __dunder__."""
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _is_module(mod: str) -> bool:
    sub = SRC.joinpath(*mod.split(".")[1:])
    return sub.with_suffix(".py").exists() or (sub / "__init__.py").exists()


def private_uses(name: str, source: str, is_package: bool = False, is_module=_is_module) -> list[str]:
    """Each private name this module takes from another poe2dh module, and each private module it imports
    from outside the package that owns it.

    ``from m import _x`` and ``m._x`` (m an imported poe2dh module) use a name m keeps to itself; a
    private module (``core/_soa.py``) may be imported by its own package and that package's subpackages.
    """
    tree = ast.parse(source)
    pkg = name if is_package else name.rpartition(".")[0]
    out, aliases = [], {}

    def check_module(mod: str, where: int):
        parts = mod.split(".")
        for i, part in enumerate(parts):
            if is_private(part):
                owner = ".".join(parts[:i])
                if not (pkg == owner or pkg.startswith(owner + ".")):
                    out.append(f"line {where}: private module {mod} (owned by {owner})")
                return

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "poe2dh":
                    check_module(a.name, node.lineno)
                    if a.asname:
                        aliases[a.asname] = a.name
        elif isinstance(node, ast.ImportFrom):
            mod = imported_module(node, pkg)
            if mod.split(".")[0] != "poe2dh":
                continue
            for a in node.names:
                full = f"{mod}.{a.name}"
                if is_module(full):
                    check_module(full, node.lineno)
                    aliases[a.asname or a.name] = full
                else:
                    check_module(mod, node.lineno)
                    if is_private(a.name) and mod != name:
                        out.append(f"line {node.lineno}: private name {a.name} of {mod}")
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                and is_private(node.attr) and aliases[node.value.id] != name):
            out.append(f"line {node.lineno}: private name {node.attr} of {aliases[node.value.id]}")
    return out


@pytest.mark.parametrize("mod", sorted(GRAPH))
def test_no_private_name_crosses_a_module(mod):
    path = dict(modules())[mod]
    found = private_uses(mod, path.read_text(), path.name == "__init__.py")
    assert not found, f"{mod} uses what other modules keep to themselves (make it public where it is owned): {found}"


def test_no_package_holds_a_third_of_the_code():
    size = {n: len(p.read_text().splitlines()) for n, p in modules()}
    total = sum(size.values())
    share = {}
    for n, k in size.items():
        if n.count(".") >= 1:
            share[layer(n)] = share.get(layer(n), 0) + k
    over = {p: f"{k / total:.0%}" for p, k in share.items() if k > MAX_PACKAGE_SHARE * total}
    assert not over, f"packages over {MAX_PACKAGE_SHARE:.0%} of the {total} source lines: {over}"


def long_functions(source: str, limit: int = MAX_FUNCTION_LINES) -> dict:
    """{function name: lines} of the functions (methods, nested functions) longer than limit, def to last line."""
    return {node.name: node.end_lineno - node.lineno + 1 for node in ast.walk(ast.parse(source))
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno - node.lineno >= limit}


def test_no_function_is_a_god_function():
    over = {f"{n}.{f}": k for n, p in modules() for f, k in long_functions(p.read_text()).items()}
    assert not over, f"functions over {MAX_FUNCTION_LINES} lines (split them into named steps): {over}"


def test_the_size_and_privacy_checks_can_fail():
    everything = lambda mod: mod.endswith(("._soa", ".lie", ".io", ".dh"))  # noqa: E731
    assert private_uses("poe2dh.conversion.x", "from poe2dh.core.dh import _validate, fk\n", is_module=everything) \
        == ["line 1: private name _validate of poe2dh.core.dh"]
    assert private_uses("poe2dh.conversion.x", "from poe2dh.core import _soa\n", is_module=everything) \
        == ["line 1: private module poe2dh.core._soa (owned by poe2dh.core)"]
    assert private_uses("poe2dh.core.dh", "from poe2dh.core import _soa\n", is_module=everything) == []
    assert private_uses("poe2dh.cli.x", "from poe2dh.core import dh\ndh._validate(1)\n", is_module=everything) \
        == ["line 2: private name _validate of poe2dh.core.dh"]
    assert private_uses("poe2dh.cli.x", "from poe2dh import __version__\n", is_module=everything) == []
    body = "\n".join(["def f():"] + ["    x = 1"] * MAX_FUNCTION_LINES)
    assert long_functions(body) == {"f": MAX_FUNCTION_LINES + 1}
    assert long_functions("def f():\n    return 1\n") == {}


def layer_arrows() -> dict:
    """{layer: the layers it imports}, from the code (what test_imports_follow_the_layers holds to ALLOWED)."""
    out = {}
    for mod, deps in GRAPH.items():
        mine = layer(mod)
        out.setdefault(mine, set()).update(layer(m) for m in deps if m != "poe2dh" and layer(m) != mine)
    return out


if __name__ == "__main__":  # python tests/test_architecture.py: the layers as the code has them
    size = {n: len(p.read_text().splitlines()) for n, p in modules()}
    total = sum(size.values())
    arrows = layer_arrows()
    for name in ALLOWED:
        lines = sum(k for n, k in size.items() if layer(n) == name)
        print(f"{name:12} {lines:6} lines {lines / total:4.0%}  imports {', '.join(sorted(arrows.get(name, ()))) or '-'}")
