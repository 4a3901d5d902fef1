"""poe2dh: exact conversion between POE and general D-H robot models, verified against Pinocchio.

The model core (:mod:`poe2dh.core`) is plain data; conversions (:mod:`poe2dh.conversion`), file
formats (:mod:`poe2dh.formats`) behind the front door (:mod:`poe2dh.io`), checks, calibration and
views are free functions over it.

In a notebook, four functions cover the command line's work::

    src = poe2dh.load("robots/ur5e.urdf")      # any model file -> Source (src.model: the POE model)
    conv = poe2dh.convert(src)                 # -> Conversion (conv.dh: the D-H table); print(conv)
    text = poe2dh.export(conv, "json")         # any export format, as text
    report = poe2dh.verify("robots/ur5e.urdf") # FK against Pinocchio; report.ok

Models print as their aligned table, show as a table in Jupyter, and ``model.to_dataframe()``
gives the table as a pandas DataFrame (``pip install "poe2dh[pandas]"``).

Every name here is the one of the module that defines it (``poe2dh.load is poe2dh.io.load``),
imported on first use.
"""

from __future__ import annotations

# The names below are imported on first use: the command line installs its signal handlers before
# numpy and the rest load (an interrupt during start-up is then one line, not a traceback).
_FACE = {
    "poe2dh.checks.verify": ("verify",),
    "poe2dh.conversion": ("Conversion", "dh_to_poe", "error_bound", "poe_to_dh"),
    "poe2dh.core.dh": ("DHModel", "ModifiedDHModel", "to_modified", "to_standard"),
    "poe2dh.core.hayati": ("HayatiModel",),
    "poe2dh.core.poe": ("LocalPOE", "POEModel", "ToolPOE", "from_local", "from_tool", "to_local", "to_tool"),
    "poe2dh.errors": ("ConditioningWarning", "InputError", "ModelError", "Poe2dhError", "VerificationError"),
    "poe2dh.io": ("Source", "convert", "export", "load", "loads"),
}
_WHERE = {name: mod for mod, names in _FACE.items() for name in names}

__all__ = sorted([*_WHERE, "__version__"])
__version__ = "0.1.0"


def __getattr__(name):
    mod = _WHERE.get(name)
    if mod is None:
        raise AttributeError(f"module 'poe2dh' has no attribute {name!r}")
    import importlib

    if mod != "poe2dh.errors":  # a model or a function that makes one: print(model) shows the table
        import poe2dh.views.display  # noqa: F401  (fills the core's renderer table)

    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_WHERE))
