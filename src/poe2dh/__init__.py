"""poe2dh: exact conversion between POE and general D-H robot models, verified against Pinocchio.

The model core (:mod:`poe2dh.core`) is plain data; conversions (:mod:`poe2dh.conversion`), file
formats (:mod:`poe2dh.formats`), checks, calibration and views are free functions over it.
"""

# The names below are imported on first use: the command line installs its signal handlers before
# numpy and the rest load (an interrupt during start-up is then one line, not a traceback).
_FACE = {
    "poe2dh.conversion": ("Conversion", "convert", "dh_to_poe", "error_bound", "poe_to_dh"),
    "poe2dh.core.dh": ("DHModel", "ModifiedDHModel", "to_modified", "to_standard"),
    "poe2dh.core.poe": ("LocalPOE", "POEModel", "ToolPOE", "from_local", "from_tool", "to_local", "to_tool"),
    "poe2dh.errors": ("ConditioningWarning", "InputError", "ModelError", "Poe2dhError", "VerificationError"),
    "poe2dh.formats": ("export", "load"),
}
_WHERE = {name: mod for mod, names in _FACE.items() for name in names}

__all__ = sorted(_WHERE)
__version__ = "0.1.0"


def __getattr__(name):
    mod = _WHERE.get(name)
    if mod is None:
        raise AttributeError(f"module 'poe2dh' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_WHERE))
