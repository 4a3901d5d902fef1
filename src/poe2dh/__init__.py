"""poe2dh: exact conversion between POE and general D-H robot models, verified against Pinocchio.

The model core (:mod:`poe2dh.core`) is plain data; conversions (:mod:`poe2dh.conversion`), file
formats (:mod:`poe2dh.formats`), checks, calibration and views are free functions over it.

In a notebook, four functions cover the command line's work::

    src = poe2dh.load("robots/ur5e.urdf")      # any model file -> Source (src.model: the POE model)
    conv = poe2dh.convert(src)                 # -> Conversion (conv.dh: the D-H table); print(conv)
    text = poe2dh.export(conv, "json")         # any export format, as text
    report = poe2dh.verify("robots/ur5e.urdf") # FK against Pinocchio; report.ok

Models print as their aligned table, show as a table in Jupyter, and ``model.to_dataframe()``
gives the table as a pandas DataFrame (``pip install "poe2dh[pandas]"``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the annotations' names, for type checkers only: at run time they load on first use
    from poe2dh.conversion import Conversion
    from poe2dh.core.dh import DHModel
    from poe2dh.formats import Source

# The names below are imported on first use: the command line installs its signal handlers before
# numpy and the rest load (an interrupt during start-up is then one line, not a traceback).
_FACE = {
    "poe2dh.conversion": ("Conversion", "dh_to_poe", "error_bound", "poe_to_dh"),
    "poe2dh.core.dh": ("DHModel", "ModifiedDHModel", "to_modified", "to_standard"),
    "poe2dh.core.hayati": ("HayatiModel",),
    "poe2dh.core.poe": ("LocalPOE", "POEModel", "ToolPOE", "from_local", "from_tool", "to_local", "to_tool"),
    "poe2dh.errors": ("ConditioningWarning", "InputError", "ModelError", "Poe2dhError", "VerificationError"),
    "poe2dh.formats": ("Source",),
}
_WHERE = {name: mod for mod, names in _FACE.items() for name in names}

__all__ = sorted([*_WHERE, "__version__", "convert", "export", "load", "loads", "verify"])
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


def _input_error(message):
    from poe2dh.errors import InputError

    return InputError(message)


def load(path, base: str | None = None, tip: str | None = None, types: str | None = None,
         unit: str | None = None, *, packages: dict | None = None, trust_xacro: bool = False, roots=(),
         args: dict | None = None, input_format: str | None = None, model: str | None = None) -> Source:
    """Any model file (URDF, xacro, MJCF, SDFormat, POE matrix/JSON/YAML, D-H JSON/CSV/YAML) -> Source.

    ``src.model`` is the base-form POEModel, ``src.dh`` the D-H table as read (table input),
    ``src.limits`` the joint limits (URDF); base/tip select a URDF chain, types and unit describe a
    POE matrix file.  trust_xacro lets xacro run its Python (only for files you trust); roots are
    folders besides the model's own its includes may come from; args are xacro arguments
    ({name: value}); input_format (urdf, xacro, mjcf, sdf, json, yaml, csv, txt) overrides the extension;
    model names the model of an SDFormat world.  The model's text itself goes to :func:`loads`.
    """
    import os

    from poe2dh.formats import load as _load_file

    if not isinstance(path, (str, os.PathLike)):
        raise _input_error(f"load: expected a file path (str or os.PathLike), got {type(path).__name__}")

    return _load_file(os.fspath(path), types=types, unit=unit, base=base, tip=tip, packages=packages,
                      trust_xacro=trust_xacro, roots=roots, args=args, input_format=input_format, model=model)


def loads(text: str, format: str | None = None, *, base: str | None = None, tip: str | None = None,
          types: str | None = None, unit: str | None = None, packages: dict | None = None,
          trust_xacro: bool = False, roots=(), args: dict | None = None, model: str | None = None) -> Source:
    """A model's text -> Source, as :func:`load` reads a file; format as load's input_format (default: from the
    content: <robot> URDF or xacro, <mujoco> MJCF, <sdf> SDFormat, JSON, YAML, a D-H CSV, else a POE matrix).

    Relative includes (xacro, MJCF) are looked for from the current folder.
    """
    from poe2dh.formats.registry import loads as _loads

    return _loads(text, format, types=types, unit=unit, base=base, tip=tip, packages=packages,
                  trust_xacro=trust_xacro, roots=roots, args=args, model=model)


def convert(model, target: float | None = None, warn: bool = True) -> Conversion:
    """POEModel or Source -> Conversion (``.dh`` the standard D-H table, with its diagnostics).

    A Source read from a D-H table keeps the table as read (its diagnostics are still computed);
    target is :func:`poe2dh.conversion.convert`'s warning threshold (relative to the length scale);
    warn=False silences the near-parallel ConditioningWarning (``conv.warnings()`` keeps them).
    """
    from poe2dh.conversion import convert as _convert_model
    from poe2dh.core.dh import DHModel, ModifiedDHModel
    from poe2dh.core.poe import POEModel
    from poe2dh.formats import Source
    from poe2dh.formats.registry import convert_source

    if isinstance(model, Source):
        return convert_source(model, warn=warn, target=target)
    if isinstance(model, POEModel):
        return _convert_model(model, **({} if target is None else {"target": target}), warn=warn)
    if isinstance(model, (DHModel, ModifiedDHModel)):
        raise _input_error(f"convert takes a POE model or a loaded Source, got a {type(model).__name__} "
                         "(already a D-H table: export it, or dh_to_poe() for its POE model)")
    raise _input_error(f"convert takes a POE model or a loaded Source, got {type(model).__name__}")


def _table(table) -> tuple[DHModel, dict | None]:
    """The standard D-H table of whatever export() was given, and the joint limits of its URDF or MJCF chain."""
    from poe2dh.formats import Source
    from poe2dh.formats.registry import chain_limits, standard_table

    # the table has the positions; effort and velocity come from the file
    limits = chain_limits(table.chain) if isinstance(table, Source) and table.chain is not None else None
    return standard_table(table, "export takes"), limits


class _NotGiven:
    """export()'s angle_unit when the caller gives none (None is a value, refused as any other non-unit)."""

    def __repr__(self):
        return "(not given)"


_NOT_GIVEN = _NotGiven()


def export(table, format: str = "text", *, convention: str = "standard", angles: str | None = None,
           precision: int | None = None, length_unit: str | None = None, limits: dict | None = None,
           angle_unit=_NOT_GIVEN) -> str:
    """A D-H table (or a Conversion, POE model or Source, converted first) -> text of the format.

    The options are ``poe2dh convert``'s, under the same names: format text, json, csv, yaml, markdown,
    latex, matlab, rtb, urdf, mjcf (``poe2dh.formats.FORMATS``); convention standard, modified or
    hayati; angles rad or deg (``angle_unit`` is the same option's older name); precision in
    significant digits (default 6 for text, markdown and latex, full precision otherwise);
    length_unit converts the lengths (e.g. "mm").  A Source from a URDF or MJCF gives the URDF and
    MJCF writers its joint limits unless limits is given.
    """
    from poe2dh.formats import export as _export_table

    if angles is not None and angle_unit is not _NOT_GIVEN and angles != angle_unit:
        raise _input_error(f"export: angles={angles!r} and angle_unit={angle_unit!r} are one option; give one")
    unit = angles if angles is not None else "rad" if angle_unit is _NOT_GIVEN else angle_unit
    if limits is not None and not isinstance(limits, dict):
        raise _input_error(f"export: limits must be a dict of joint names to (lower, upper, ...), "
                           f"got {type(limits).__name__}")
    dh, own = _table(table)
    if length_unit is not None:
        from poe2dh.core.units import length_factor, scale_dh

        if not isinstance(length_unit, str):
            raise _input_error(f"export: length_unit must be a string, got {type(length_unit).__name__}")
        dh = scale_dh(dh, length_factor(dh.length_unit, length_unit, "export"), length_unit)
    return _export_table(dh, format, convention, unit, precision, own if limits is None else limits)


def verify(path, samples: int = 1000, seed: int = 0, tolerance: float | None = None, **load_options):
    """Load a model file, convert it, and check FK against Pinocchio -> checks.verify.Report.

    ``report.ok``: the POE model within tolerance (default 1e-9 of the reach) of the oracle and the
    D-H table within it or its documented bound; print(report) for the text the CLI prints.
    load_options are those of :func:`load` (base, tip, types, unit, packages, trust_xacro).
    """
    from poe2dh.checks.verify import check_sampling, verify_source  # imports Pinocchio: only when verifying

    from poe2dh.formats import Source

    check_sampling(samples, seed)
    unknown = sorted(set(load_options) - {"base", "tip", "types", "unit", "packages", "trust_xacro"})
    if unknown:
        raise _input_error(f"verify: unknown option {unknown[0]!r} (load options: base, tip, types, unit, "
                           "packages, trust_xacro)")

    src = path if isinstance(path, Source) else load(path, **load_options)
    return verify_source(src, convert(src, warn=False), samples=samples, seed=seed, tolerance=tolerance)
