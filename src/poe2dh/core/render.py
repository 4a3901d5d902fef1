"""How a model shows itself: print, repr, Jupyter, pandas -- a hook that the views layer fills in.

A model's ``__str__`` is its aligned text table and ``_repr_markdown_`` the Markdown table writer's
output, but those writers live in :mod:`poe2dh.formats`, above the core, and the core may not import
them (not even inside a function: that would still be a dependency on a higher layer).  So the core
keeps only this table of renderers, keyed by (class name, kind), and :mod:`poe2dh.views.display`
registers its writers in it.  The package face imports it with the first name it hands out
(``poe2dh.load``, ``poe2dh.POEModel``, ...), and so does ``import poe2dh.views``; a model printed
without a renderer (code that imports ``poe2dh.core`` alone) falls back to its short repr.
The one-line repr needs no writer and is made here.
"""

from __future__ import annotations

from poe2dh.errors import InputError, missing_dependency

#: (class name, kind) -> function(obj) -> str (kinds "text", "markdown", "html") or list of row dicts ("rows").
_RENDERERS: dict = {}

KINDS = ("text", "markdown", "html", "rows")


def register(cls_name: str, kind: str, fn) -> None:
    """Let ``fn(obj)`` render objects of the class named cls_name as kind (one of KINDS)."""
    if kind not in KINDS:
        raise ValueError(f"unknown rendering {kind!r} (expected one of {', '.join(KINDS)})")
    _RENDERERS[(cls_name, kind)] = fn


def render(obj, kind: str):
    """obj rendered as kind by its registered renderer, or None when none is registered."""
    fn = _RENDERERS.get((type(obj).__name__, kind))
    return None if fn is None else fn(obj)


def _printable(s) -> str:
    # A name from a file may hold a newline or a terminal escape: the repr stays one visible line.
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(s))


def short_repr(obj) -> str:
    """'<DHModel ur5e: base_link -> tool0, 6 joints (RRRRRR), m>': what it is, never its arrays."""
    m = getattr(obj, "dh", obj)  # a Conversion describes its table
    unit = f", {_printable(m.length_unit)}" if getattr(m, "length_unit", "") else ""
    robot = f" {_printable(m.robot)}" if m.robot else ""
    n = len(m.types)
    return (f"<{type(obj).__name__}{robot}: {_printable(m.base_link)} -> {_printable(m.tip_link)}, "
            f"{n} joint{'s' if n != 1 else ''} ({''.join(m.types)}){unit}>")


class Shown:
    """Mixin of the model classes: str is the aligned table, repr one line, Jupyter gets Markdown and HTML.

    The dataclasses using it pass ``repr=False`` so that their generated repr (which dumps every
    array) does not replace :func:`short_repr`.
    """

    def __repr__(self) -> str:
        return short_repr(self)

    def __str__(self) -> str:
        text = render(self, "text")
        return short_repr(self) if text is None else text.rstrip("\n")

    def _repr_markdown_(self):
        return render(self, "markdown")

    def _repr_html_(self):
        return render(self, "html")

    def to_dataframe(self):
        """The table as a pandas DataFrame, one row per step, columns as in the JSON document."""
        try:
            import pandas
        except ImportError:
            raise missing_dependency("pandas", "to_dataframe") from None
        rows = render(self, "rows")
        if rows is None:
            raise InputError(f"no table rows for a {type(self).__name__} (import poe2dh to register them)")
        return pandas.DataFrame(rows).set_index("row")
