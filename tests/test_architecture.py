"""The package's layering: each layer imports only from the layers below it, no import cycle, no
god module.  Function-level imports count too: a lazy import is still a dependency.

Layers, bottom up: errors -> core -> conversion -> formats -> checks, calibration, views -> cli.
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
    "textio": {"core"},
    "sandbox": {"textio"},
    "conversion": {"core"},
    "formats": {"core", "conversion", "textio", "sandbox"},
    "io": {"core", "conversion", "textio", "formats"},
    "checks": {"core", "conversion", "textio", "formats", "io"},
    "calibration": {"core", "conversion", "textio", "formats", "io", "checks"},
    "views": {"core", "conversion", "textio", "formats", "io"},
    "cli": {"core", "conversion", "textio", "formats", "io", "checks", "calibration", "views"},
    "__main__": {"cli"},
    "__init__": {"core", "conversion", "textio", "formats", "io", "checks", "calibration", "views"},
}
#: About 500 lines: past that a module holds more than one idea.
MAX_LINES = 520


def modules():
    for p in sorted(SRC.rglob("*.py")):
        parts = list(p.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(["poe2dh", *parts]), p


def imports_of(name: str, path: Path) -> set[str]:
    """Every poe2dh module this one imports (absolute or relative, at any depth of the code)."""
    tree = ast.parse(path.read_text())
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == "poe2dh")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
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


def test_no_module_is_a_god_module():
    size = {n: len(p.read_text().splitlines()) for n, p in modules()}
    over = {n: k for n, k in size.items() if k > MAX_LINES}
    assert not over, f"modules over {MAX_LINES} lines: {over}"
