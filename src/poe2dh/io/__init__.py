"""The front door: a model file in, a table out, as ``poe2dh.load``, ``loads``, ``convert`` and ``export``.

:func:`load` reads any model file (URDF, xacro, MJCF, POE matrix or JSON, D-H JSON/CSV/YAML; :func:`loads` its
text) into a :class:`~poe2dh.io.registry.Source`; :func:`convert` gives its D-H table with the diagnostics;
:func:`export` writes a table in any format of :data:`~poe2dh.io.registry.REGISTRY`.  Which reader a file
gets and which writer a format name is: :mod:`poe2dh.io.registry` (the content of text input:
:mod:`poe2dh.io.sniff`).  Every read and write below goes through :mod:`poe2dh.textio`.
"""

from __future__ import annotations

import os
from dataclasses import replace

from poe2dh.errors import InputError
from poe2dh.io import sniff
from poe2dh.io.registry import (EXTENSIONS, FORMATS, REGISTRY, Format, Source, chain_limits, hayati_source, read_source,
                                read_table, with_chain_limits)
from poe2dh.textio import files

__all__ = ["EXTENSIONS", "FORMATS", "Format", "REGISTRY", "Source", "chain_limits", "convert", "export",
           "hayati_source", "load", "loads", "read_table", "standard_table"]


def load(path, base: str | None = None, tip: str | None = None, types: str | None = None,
         unit: str | None = None, *, packages: dict | None = None, trust_xacro: bool = False, roots=(),
         args: dict | None = None, input_format: str | None = None, model: str | None = None) -> Source:
    """Read a model file: URDF, xacro, MJCF, SDFormat, POE matrix, POE JSON or YAML, D-H JSON, CSV or YAML.

    Parameters
    ----------
    path : str or os.PathLike
        The file; ``"-"`` reads standard input (its format from ``input_format``, else from the content).
        A model's text goes to :func:`loads` instead.
    base : str, optional
        URDF, MJCF or SDFormat: the link (body, frame) the chain starts at (default: the root).
    tip : str, optional
        URDF, MJCF or SDFormat: the link the chain ends at (default: the end of the longest chain of movable
        joints).
    types : str, optional
        POE matrix only: the joint types, one letter each (``"RRPH"``: revolute, prismatic, helical).
    unit : str, optional
        The length unit of a file that declares none (``"m"``, ``"mm"``, ...).
    packages : dict of str to str, optional
        ``{ROS package name: folder}`` for ``package://`` and ``$(find ...)`` (xacro).
    trust_xacro : bool, default False
        Let xacro evaluate its expressions as Python, with the environment and files anywhere (only for
        files you trust); by default the sandbox evaluates arithmetic, math and properties only.
    roots : sequence of str, optional
        Folders besides the model's own that its includes and packages may be read from.
    args : dict of str to str, optional
        xacro arguments (``{name: value}``).
    input_format : {"urdf", "xacro", "mjcf", "sdf", "json", "yaml", "csv", "txt"}, optional
        Read the file as this format, whatever its extension.
    model : str, optional
        SDFormat: the model of a world file to read (default: its only model).

    Returns
    -------
    Source
        ``src.model`` the base-form :class:`~poe2dh.core.poe.POEModel` (n joints), ``src.kind`` the file's
        kind, ``src.dh`` / ``src.hayati`` the table as read (table input), ``src.chain`` the URDF or MJCF
        chain (joint limits, the text for the oracle).

    Raises
    ------
    poe2dh.errors.InputError
        Naming the file (and the joint, link or row) when the file cannot be read as a robot.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"load: expected a file path (str or os.PathLike), got {type(path).__name__}")
    path = os.fspath(path)
    if not isinstance(path, str):
        raise InputError("load: expected a file path as text")
    _check_options(types, unit, base, tip, packages, trust_xacro, "load", model)
    if sniff.looks_like_text(path):
        raise InputError(f"load: expected a file path, got model text ({sniff.excerpt(path)}); "
                         "read text with poe2dh.loads(text)")
    text = sniff.read_stdin() if path == "-" else None
    label = sniff.STDIN if path == "-" else path
    return _named(label, lambda: read_source(label, types, unit, base, tip, packages, trust_xacro, roots, args,
                                             sniff.kind(label, input_format, text), text, model))


def loads(text: str, format: str | None = None, *, base: str | None = None, tip: str | None = None,
          types: str | None = None, unit: str | None = None, packages: dict | None = None,
          trust_xacro: bool = False, roots=(), args: dict | None = None, name: str = "<string>",
          model: str | None = None) -> Source:
    """Read a model from its text, as :func:`load` reads a file.

    Parameters
    ----------
    text : str
        The model's text.
    format : {"urdf", "xacro", "mjcf", "sdf", "json", "yaml", "csv", "txt"}, optional
        Its format; default from the content: ``<robot>`` URDF or xacro, ``<mujoco>`` MJCF, ``<sdf>``
        SDFormat, JSON, YAML (a
        ``schema:`` line), a D-H CSV (its header), else a POE matrix.
    base : str, optional
        As for :func:`load`.
    tip : str, optional
        As for :func:`load`.
    types : str, optional
        As for :func:`load`.
    unit : str, optional
        As for :func:`load`.
    packages : dict of str to str, optional
        As for :func:`load`; relative includes (xacro, MJCF) and packages are looked for from the
        current folder.
    trust_xacro : bool, default False
        As for :func:`load`.
    roots : sequence of str, optional
        As for :func:`load`.
    args : dict of str to str, optional
        As for :func:`load`.
    name : str, default "<string>"
        What messages call the text.
    model : str, optional
        As for :func:`load`.

    Returns
    -------
    Source
        As :func:`load` returns it.
    """
    if not isinstance(text, str):
        raise InputError(f"loads: expected the model's text as str, got {type(text).__name__}")
    _check_options(types, unit, base, tip, packages, trust_xacro, "loads", model)
    text = files.decode_text(text.encode("utf-8", "surrogatepass"), name)
    return _named(name, lambda: read_source(name, types, unit, base, tip, packages, trust_xacro, roots, args,
                                            sniff.kind(name, format, text), text, model))


def _check_options(types, unit, base, tip, packages, trust_xacro, where: str, model=None) -> None:
    """load's and loads's options of the wrong type -> InputError naming the option (not numpy's error later)."""
    for name, value in (("types", types), ("unit", unit), ("base", base), ("tip", tip), ("model", model)):
        if value is not None and not isinstance(value, str):
            raise InputError(f"{where}: {name} must be a string or None, got {type(value).__name__}")
    if packages is not None and not (isinstance(packages, dict) and all(
            isinstance(k, str) and isinstance(v, (str, os.PathLike)) for k, v in packages.items())):
        raise InputError(f"{where}: packages must be a dict of package names to folders")
    if not isinstance(trust_xacro, bool):
        raise InputError(f"{where}: trust_xacro must be True or False, got {type(trust_xacro).__name__}")


def _named(label: str, read) -> Source:
    try:
        return read()
    except InputError as e:  # a model's own check (ModelError) does not know the file: name it
        if str(e).startswith(label):
            raise
        raise type(e)(f"{label}: {e}") from None


def convert(model, target: float | None = None, warn: bool = True):
    """The standard D-H table of a POE model or a loaded source, with the diagnostics of each step.

    Parameters
    ----------
    model : POEModel or Source
        A base-form POE model, or what :func:`load` returned.  A source read from a D-H table keeps the
        table as read (re-deriving it through its POE model would change its last digits); its POE model
        is still converted, for the diagnostics and the error bound.
    target : float, optional
        The warning threshold, relative to the model's length scale (dimensionless; default
        :data:`poe2dh.conversion.standard.DEFAULT_TARGET`, 1e-14): a step whose estimated FK cost
        exceeds ``target * length_scale`` warns.
    warn : bool, default True
        Emit a :class:`~poe2dh.errors.ConditioningWarning` per such step (``conv.warnings()`` keeps them
        either way).

    Returns
    -------
    Conversion
        ``conv.dh`` the standard :class:`~poe2dh.core.dh.DHModel` (n joints; with the source's joint
        limits), ``conv.steps`` the diagnostics of its n + 1 steps, ``conv.length_scale`` (length unit).
    """
    from poe2dh.conversion.standard import poe_conversion
    from poe2dh.core.dh import DHModel, ModifiedDHModel
    from poe2dh.core.poe import POEModel

    options = {} if target is None else {"target": target}
    if isinstance(model, Source):
        conv = poe_conversion(model.model, **options, warn=warn and model.dh is None)
        if model.dh is not None:
            return replace(conv, dh=model.dh)
        return replace(conv, dh=with_chain_limits(conv.dh, model)) if model.chain is not None else conv
    if isinstance(model, POEModel):
        return poe_conversion(model, **options, warn=warn)
    if isinstance(model, (DHModel, ModifiedDHModel)):
        raise InputError(f"convert takes a POE model or a loaded Source, got a {type(model).__name__} "
                         "(already a D-H table: export it, or dh_to_poe() for its POE model)")
    raise InputError(f"convert takes a POE model or a loaded Source, got {type(model).__name__}")


def standard_table(table, what: str, warn: bool = True):
    """The standard D-H table of a table, a conversion, a POE model or a source.

    Parameters
    ----------
    table : DHModel, ModifiedDHModel, Conversion, POEModel or Source
        A POE model or a source is converted (:func:`convert`, with ``warn``).
    what : str
        How a refusal begins: ``"<what> a D-H table, a Conversion, a POE model or a Source, got ..."``.

    Returns
    -------
    DHModel
    """
    from poe2dh.conversion.standard import Conversion
    from poe2dh.core.dh import DHModel, ModifiedDHModel, to_standard
    from poe2dh.core.poe import POEModel

    if isinstance(table, (Source, POEModel)):
        table = convert(table, warn=warn)
    if isinstance(table, Conversion):
        table = table.dh
    if isinstance(table, ModifiedDHModel):
        table = to_standard(table)
    if not isinstance(table, DHModel):
        raise InputError(f"{what} a D-H table, a Conversion, a POE model or a Source, got {type(table).__name__}")
    return table


class _NotGiven:
    """export()'s angle_unit when the caller gives none (None is a value, refused as any other non-unit)."""

    def __repr__(self):
        return "(not given)"


_NOT_GIVEN = _NotGiven()


def export(table, format: str = "text", convention: str = "standard", angles: str | None = None,
           precision: int | None = None, limits: dict | None = None, *, length_unit: str | None = None,
           angle_unit=_NOT_GIVEN) -> str:
    """A table as the text of a format, in a convention and units: what ``poe2dh convert -o`` writes.

    Parameters
    ----------
    table : DHModel, ModifiedDHModel, HayatiModel, Conversion, POEModel or Source
        A POE model or a source is converted first (:func:`convert`).  A HayatiModel is the parallel-safe
        table, written as it is in convention ``"hayati"``.
    format : str, default "text"
        One of :data:`~poe2dh.io.registry.FORMATS`: text, json, csv, yaml, markdown, latex, matlab, rtb,
        urdf, mjcf.
    convention : {"standard", "modified", "hayati"}, default "standard"
        The table's form: standard D-H, modified (Craig) D-H, or the parallel-safe table (D-H and Hayati
        steps; a D-H table is first turned into the canonical one of the same robot, exactly).
    angles : {"rad", "deg"}, optional
        The angle unit of the table (default rad); ``angle_unit`` is the same option's older name.
    precision : int, optional
        Significant digits, 1 to 17 (default 6 for text, markdown and latex, full precision otherwise).
    limits : dict, optional
        ``{joint name: (lower, upper[, effort, velocity])}`` (rad or the length unit) for the writers that
        keep limits (URDF, MJCF, the tables); default: a URDF or MJCF source's own.
    length_unit : str, optional
        Write the lengths in this unit (``"mm"``): d, a, pitches and prismatic limits are converted.

    Returns
    -------
    str
        The file's text.
    """
    from poe2dh.core.hayati import HayatiModel

    if angles is not None and angle_unit is not _NOT_GIVEN and angles != angle_unit:
        raise InputError(f"export: angles={angles!r} and angle_unit={angle_unit!r} are one option; give one")
    unit = angles if angles is not None else "rad" if angle_unit is _NOT_GIVEN else angle_unit
    if limits is not None and not isinstance(limits, dict):
        raise InputError(f"export: limits must be a dict of joint names to (lower, upper, ...), "
                         f"got {type(limits).__name__}")
    if limits is None and isinstance(table, Source) and table.chain is not None:
        limits = chain_limits(table.chain)  # the table has the positions; effort and velocity come from the file
    model = table if isinstance(table, HayatiModel) else standard_table(table, "export takes")
    if length_unit is not None:
        from poe2dh.core.units import length_factor, scale_dh

        if not isinstance(length_unit, str):
            raise InputError(f"export: length_unit must be a string, got {type(length_unit).__name__}")
        model = scale_dh(model, length_factor(model.length_unit, length_unit, "export"), length_unit)
    return _written(model, format, convention, unit, precision, limits)


def _written(model, fmt, convention: str, angle_unit: str, precision, limits) -> str:
    """The registry's writer of fmt, called on the table in the convention it asks for."""
    from poe2dh.core.hayati import HayatiModel
    from poe2dh.formats.table import TABLE_CONVENTIONS

    f = REGISTRY.get(fmt) if isinstance(fmt, str) else None
    if f is None:
        raise InputError(f"unknown format {fmt!r} (expected one of {', '.join(FORMATS)})")
    if convention not in TABLE_CONVENTIONS:
        raise InputError(f"unknown convention {convention!r} (expected standard, modified or hayati)")
    if convention == "hayati" and not f.hayati:
        raise InputError(f"the {fmt} export writes standard or modified D-H tables only; pass --convention standard "
                         "(the robot is the same, only the table's form differs)")
    if convention == "hayati" and not isinstance(model, HayatiModel):
        from poe2dh.conversion.hayati import hayati_from_dh

        model = hayati_from_dh(model)
    elif convention != "hayati" and isinstance(model, HayatiModel):
        from poe2dh.conversion.hayati import hayati_to_dh

        model = hayati_to_dh(model)
    if precision is not None and (not isinstance(precision, int) or isinstance(precision, bool)
                                  or not 1 <= precision <= 17):
        raise InputError(f"--precision must be between 1 and 17 significant digits, got {precision}")
    if f.readable and precision is None:
        precision = 6
    if f.limits:
        return f.writer()(model, convention, angle_unit, precision, limits)
    return f.writer()(model, convention, angle_unit, precision)
