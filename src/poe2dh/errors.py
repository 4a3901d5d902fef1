"""The package's exception and warning types.

Every error a user can cause by feeding us a file or an option is a
:class:`Poe2dhError`; the CLI turns it into one line on stderr and exit 2.
"""

from __future__ import annotations


class Poe2dhError(Exception):
    """Base class of every error poe2dh raises on purpose."""


class InputError(Poe2dhError, ValueError):
    """A model, file or option is malformed; the message says where."""


class ModelError(InputError):
    """A kinematic model is inconsistent (zero twist, wrong type, bad shape)."""


class MissingDependency(InputError):
    """An optional package a feature needs is not installed; the message names the extra that installs it."""


#: Optional packages: the top-level module poe2dh imports -> (its distribution, the poe2dh extra installing it).
OPTIONAL = {
    "matplotlib": ("matplotlib", "plot"),
    "mpl_toolkits": ("matplotlib", "plot"),
    "yaml": ("PyYAML", "yaml"),
    "pandas": ("pandas", "pandas"),
    "xacrodoc": ("xacrodoc", "xacro"),
    "mujoco": ("mujoco", "mjcf"),
    "pydrake": ("drake", "sdf"),
}


def missing_dependency(module: str, purpose: str) -> MissingDependency:
    """The error for a feature (purpose: 'poe2dh plot', 'reading YAML') whose optional module is not installed."""
    top = module.split(".")[0]
    dist, extra = OPTIONAL.get(top, (top, None))
    how = f"pip install 'poe2dh[{extra}]'" if extra else f"pip install {dist}"
    return MissingDependency(f"{purpose} needs {dist}, which is not installed: {how}")


def dependency_error(e: ImportError, purpose: str = "this command") -> MissingDependency | None:
    """A MissingDependency for an ImportError of a package outside poe2dh (None for our own modules: a bug)."""
    name = getattr(e, "name", None) or ""
    if not name or name.split(".")[0] == "poe2dh":
        return None
    return missing_dependency(name, purpose)


class VerificationError(Poe2dhError):
    """A converted model does not reproduce its source's forward kinematics."""


class ConditioningWarning(UserWarning):
    """A near-parallel axis pair costs more FK accuracy than the target."""


class InputNote(UserWarning):
    """Something in the input was accepted but changed (e.g. a non-unit axis normalised) or noted by its tool."""


def expect(value, kinds, what: str):
    """value if it is one of kinds (a type or tuple of types), else InputError naming what was passed."""
    if not isinstance(value, kinds):
        names = " or ".join(k.__name__ for k in (kinds if isinstance(kinds, tuple) else (kinds,)))
        raise InputError(f"{what}: expected a {names}, got {type(value).__name__}")
    return value
