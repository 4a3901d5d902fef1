"""The subcommands: each reads its inputs, calls the library, and writes its outputs (importing only what it needs)."""

from __future__ import annotations

import os
import sys
import warnings

from poe2dh.cli import batch
from poe2dh.cli.parser import PROG, announce_trust, packages_of
from poe2dh.textio.escape import visible
from poe2dh.textio.files import check_distinct, check_output, write_output, write_stdout


def _load(args):
    from poe2dh.io import load

    src = load(args.input, types=args.types, unit=args.unit, base=getattr(args, "base", None),
               tip=getattr(args, "tip", None), packages=packages_of(getattr(args, "package", None)),
               trust_xacro=announce_trust(args, args.input), **_sources(args))
    batch.note(joints=src.model.n, types="".join(src.model.types))
    return src


def _sources(args) -> dict:
    """load's keywords for where a model's files come from and how it reads: --root, xacro arguments, --input-format,
    --model."""
    return dict(roots=tuple(getattr(args, "root", None) or ()), args=getattr(args, "xacro_args", None) or None,
                input_format=getattr(args, "input_format", None), model=getattr(args, "model", None))


def cmd_convert(args) -> int:
    from poe2dh.io import REGISTRY, chain_limits, convert, export

    src = orig = _load(args)
    if args.max_pitch is not None:  # a pitch bound only means something for the nearest R/P model
        args.as_revolute = True
    if args.as_revolute or args.unit_scale:
        src = _nearest(src, args)
    hayati = args.convention == "hayati"
    if hayati and args.like:
        from poe2dh.errors import InputError

        raise InputError("--like matches signs of a standard or modified D-H table; drop it with --convention hayati")
    # a table read in is written out as it is, not re-derived; the hayati table comes from the POE model
    conv = convert(src, warn=not hayati)
    table = None
    if hayati:
        from poe2dh.io import hayati_source

        table = hayati_source(src)
    if args.verify:
        from poe2dh.checks.verify import verify_source

        with batch.progress(args, args.samples, "verify", "sample") as bar:
            report = verify_source(src, conv, samples=args.samples, seed=args.seed, tolerance=args.tolerance,
                                   hayati=table, progress=bar.update)
        batch.note(error=report.dh.max_position_relative)
        if not report.ok:
            sys.stderr.write(f"{PROG}: verification failed: {visible(args.input)}: {report.summary()}\n")
            return 1
    dh = conv.dh
    if args.like:
        from poe2dh.core.poe import length_scale
        from poe2dh.conversion.signs import like
        from poe2dh.io import read_table

        dh = like(dh, read_table(args.like), length_scale(src.model), where=f"--like {args.like}", seed=args.seed)
    if args.length_unit:
        from poe2dh.core.units import length_factor, scale_dh

        k = length_factor(dh.length_unit, args.length_unit, args.input)
        if k != 1.0:
            sys.stderr.write(f"{PROG}: note: lengths converted from {dh.length_unit} to {args.length_unit} "
                             f"(x {k:.12g})\n")
        dh = scale_dh(dh, k, args.length_unit)
        if table is not None:  # the hayati table is the one written: its lengths too
            table = scale_dh(table, k, args.length_unit)
    limits = None
    if REGISTRY[args.format].limits and getattr(orig, "chain", None) is not None:
        limits = chain_limits(orig.chain)  # keep the source's joint limits in the D-H URDF or MJCF
    text = export(table if hayati else dh, args.format, args.convention, args.angles, args.precision, limits)
    write_output(args.output, text, inputs=(args.input,), force=args.force, within=batch.output_folder(args))
    return 0


def _nearest(src, args):
    """The source with its model replaced by the nearest R/P or unit-scale model; the FK change on stderr.

    The changed model is no longer the file's robot, so --verify then checks the table against it (through
    Pinocchio built from its twists), not against the file.
    """
    from dataclasses import replace

    from poe2dh.core.poe import sample_configurations
    from poe2dh.conversion.nearest import as_revolute, fk_change, unit_scale

    old = src.model
    new = as_revolute(old, args.max_pitch, args.input) if args.as_revolute else old
    new = unit_scale(new) if args.unit_scale else new
    import numpy as np

    Q = sample_configurations(old, args.samples, np.random.default_rng(args.seed), *src.limits)
    what = " and ".join(w for w, on in (("--as-revolute", args.as_revolute), ("--unit-scale", args.unit_scale)) if on)
    sys.stderr.write(f"{PROG}: note: {visible(args.input)}: {what} changes FK by {fk_change(old, new, Q).text()}\n")
    return replace(src, model=new, dh=None, hayati=None, chain=None, kind=src.kind + "+nearest") \
        if src.chain is not None else replace(src, model=new, dh=None, hayati=None)


def cmd_dh2poe(args) -> int:
    from poe2dh.errors import InputError
    from poe2dh.io import load
    from poe2dh.formats.poe_matrix import matrix_text
    from poe2dh.formats.poe_json import poe_json_text

    src = load(args.input, args=getattr(args, "xacro_args", None) or None)
    if not src.kind.startswith("dh-"):
        raise InputError(f"{args.input}: expected a D-H table (JSON, CSV or YAML), got a {src.kind} model; "
                         "use 'poe2dh show' for any model's POE forms")
    model = src.model
    if args.format == "json":
        out = poe_json_text(model, args.form)
    elif args.format == "txt":
        if args.form == "local":
            raise InputError("--format txt holds base or tool form only (the local form needs a frame per joint)")
        out = matrix_text(model, args.form)
    else:
        from poe2dh.views.text import poe_text

        out = poe_text(model, args.form)
    write_output(args.output, out, inputs=(args.input,), force=args.force)
    return 0


def cmd_verify(args) -> int:
    from poe2dh.conversion.standard import poe_conversion
    from poe2dh.checks.verify import verify_source

    src = _load(args)
    conv = poe_conversion(src.model)
    with batch.progress(args, args.samples, "verify", "sample") as bar:
        report = verify_source(src, conv, samples=args.samples, seed=args.seed, tolerance=args.tolerance,
                               progress=bar.update)
    batch.note(error=report.dh.max_position_relative)
    write_output(args.output, report.to_json() if args.format == "json" else report.to_text(), inputs=(args.input,),
                 force=args.force, within=batch.output_folder(args))
    return 0 if report.ok else 1


def cmd_compare(args) -> int:
    from poe2dh.checks.compare import compare_sources
    from poe2dh.io import load

    from poe2dh.errors import InputError

    packages = packages_of(args.package)
    # A chain file (URDF, xacro, MJCF, SDF) holds a tree the chain is chosen from; a table or POE file is one chain.
    tree = [os.path.splitext(p)[1].lower() in (".urdf", ".xacro", ".xml", ".sdf") or p == "-"
            or args.input_format in ("urdf", "xacro", "mjcf", "sdf") for p in (args.a, args.b)]
    if (args.base or args.tip) and not any(tree):
        raise InputError("--base/--tip apply to URDF, MJCF and SDFormat input only, and neither A nor B is one")
    if (args.base_b or args.tip_b) and not tree[1]:
        raise InputError(f"--base-b/--tip-b apply to a URDF, MJCF or SDFormat B only; {args.b} is not one")
    # --model names a model of an SDFormat file: it goes to the SDF side(s) only
    sdf = [os.path.splitext(p)[1].lower() == ".sdf" or args.input_format == "sdf" for p in (args.a, args.b)]
    if args.model is not None and not any(sdf):
        raise InputError("--model applies to SDFormat input only, and neither A nor B is one")
    chain_a = dict(base=args.base, tip=args.tip, packages=packages) if tree[0] else {}
    chain_b = dict(base=args.base_b or args.base, tip=args.tip_b or args.tip, packages=packages) if tree[1] else {}
    trust = announce_trust(args, args.a, args.b)
    model_a, model_b = (dict(_sources(args), model=args.model if on else None) for on in sdf)
    sa = load(args.a, unit=args.unit_a, trust_xacro=trust, **chain_a, **model_a)
    sb = load(args.b, unit=args.unit_b, trust_xacro=trust, **chain_b, **model_b)
    res = compare_sources(sa, sb, free_base=args.free_base, free_tool=args.free_tool, samples=args.samples,
                          seed=args.seed, tolerance=args.tolerance)
    if args.format == "json":
        import json

        write_stdout(json.dumps(res.to_dict(), indent=2) + "\n")
    else:
        write_stdout(res.to_text())
    return 0 if res.same else 1


def cmd_show(args) -> int:
    from poe2dh.views.show import show_text

    src = _load(args)
    write_stdout(show_text(src, args.convention, args.angles, 6 if args.precision is None else args.precision))
    return 0


def cmd_plot(args) -> int:
    from poe2dh.views.plot import parse_q

    src = _load(args)
    q = parse_q(args.q, src.model.n) if args.q else None
    report = None
    if args.verify:
        from poe2dh.checks.verify import verify_source
        from poe2dh.io import convert

        with batch.progress(args, 1000, "verify", "sample") as bar:
            report = verify_source(src, convert(src), progress=bar.update)
    failed = report is not None and not report.ok
    if failed:
        sys.stderr.write(f"{PROG}: verification failed: {args.input}: {report.summary()}\n")
    if args.output.lower().endswith((".html", ".htm")):
        from poe2dh.views.page import robot_page

        # the page is written either way: it shows verify's figures, a failure included
        page = robot_page(src, args.convention, args.angles, q, packages_of(args.package), report,
                          meshes=not args.no_meshes)
        write_output(args.output, page, inputs=(args.input,), force=args.force)
        return 1 if failed else 0
    if failed:  # an image cannot show the figures: nothing is written, as convert --verify
        return 1
    from poe2dh.views.plot import render

    if q is not None and args.angles == "deg":
        q = _radians(q, src.model.types)
    if args.convention == "hayati":
        from poe2dh.io import hayati_source

        table = hayati_source(src)
    else:
        from poe2dh.conversion.standard import poe_conversion

        table = poe_conversion(src.model).dh
    image = render(table, args.output, q, args.convention, view=args.view, dpi=args.dpi)
    write_output(args.output, image, inputs=(args.input,), force=args.force)
    return 0


def _radians(q, types):
    """q given in degrees for revolute and helical joints (prismatic ones keep their length) -> radians."""
    import numpy as np

    return np.array([x if t == "P" else np.deg2rad(x) for x, t in zip(q, types)])


def cmd_identifiability(args) -> int:
    from poe2dh.calibration.identifiability import identifiability

    src = _load(args)
    lower, upper = src.limits
    with batch.progress(args, None, "identifiability", "rank") as bar:
        report = identifiability(src.model, samples=args.samples, seed=args.seed, lower=lower, upper=upper,
                                 input_name=args.input, progress=bar.update)
    write_output(args.output, report.to_json() if args.format == "json" else report.to_text(), inputs=(args.input,),
                 force=args.force, within=batch.output_folder(args))
    return 0


def _to_stdout(path) -> bool:
    return path is None or path == "-"


def cmd_simulate(args) -> int:
    """The CSV goes to -o FILE or stdout; the one-line report always goes to stderr, so stdout pipes cleanly."""
    import numpy as np

    from poe2dh.calibration.measurements import measurements_csv, perturb, simulate
    from poe2dh.errors import InputError
    from poe2dh.core.poe import sample_configurations
    from poe2dh.core.poe import fk

    from poe2dh.cli.outputs import TABLES, output_format

    if args.truth is not None and _to_stdout(args.truth):
        raise InputError("--truth needs a file name (stdout carries the measurements)")
    truth_format = args.truth and output_format(args.truth, TABLES, "json", "--truth", "simulate")
    check_distinct([None if _to_stdout(args.output) else args.output, args.truth])  # before anything is read
    for path in filter(None, (args.output, args.truth)):
        if not _to_stdout(path):
            check_output(path, (args.input,), args.force)
    src = _load(args)
    rng = np.random.default_rng(args.seed)
    nominal = src.model
    if args.helical:  # a pitch coordinate for every revolute joint, perturbed like the others
        from dataclasses import replace

        nominal = replace(nominal, types=tuple("H" if t == "R" else t for t in nominal.types))
    truth = perturb(nominal, args.perturb, rng, scale=not args.fix_scale)
    q = sample_configurations(src.model, args.samples, rng, *src.limits)
    meas = simulate(truth, q, args.noise, args.rotation_noise, rng, args.position_only)
    outputs = [(args.output, measurements_csv(meas, f"poe2dh simulate {visible(args.input)} --perturb {args.perturb:g} "
                                                    f"--noise {args.noise:g} --seed {args.seed}"))]
    if args.truth:
        from poe2dh.conversion.standard import poe_to_dh
        from poe2dh.io import export

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            table = export(poe_to_dh(truth), truth_format)
        for wmsg in caught:  # the truth's conditioning notes name the file they describe
            warnings.warn_explicit(f"{args.truth}: {wmsg.message}", wmsg.category, wmsg.filename, wmsg.lineno)
        outputs.append((args.truth, table))
    for path, _ in outputs:
        if not _to_stdout(path):
            check_output(path, (args.input,), args.force)
    for path, text in outputs:
        write_output(path, text, inputs=(args.input,), force=args.force)
    moved = np.linalg.norm(fk(truth, q)[:, :3, 3] - fk(src.model, q)[:, :3, 3], axis=-1).max()
    unit = f" {src.model.length_unit}" if src.model.length_unit else ""
    sys.stderr.write(f"{PROG}: simulated {len(q)} poses of the perturbed {visible(src.model.robot or 'robot')} "
                     f"(its tool is up to {moved:.3g}{unit} from the nominal's at these poses) -> "
                     f"{'stdout' if _to_stdout(args.output) else visible(args.output)}\n")
    return 0


def _table_output_format(path: str) -> str:
    """json, csv or yaml from -o's extension (json for stdout or another name); an export's extension is refused."""
    from poe2dh.errors import InputError
    from poe2dh.io import EXTENSIONS

    from poe2dh.cli.outputs import TABLES  # the machine table formats: they read back whatever the joint scales

    ext = os.path.splitext(path)[1].lower() if not _to_stdout(path) else ""
    if ext in TABLES:
        return TABLES[ext]
    if ext in set(EXTENSIONS.values()) | {".xml", ".xacro"}:
        stem = os.path.splitext(path)[0]
        raise InputError(f"{path}: calibrate -o writes the actual table as .json, .csv or .yaml; write -o "
                         f"{stem}.json, then 'poe2dh convert {stem}.json --format FORMAT' (for URDF, MATLAB or rtb, "
                         "calibrate with --fix-scale), or --urdf-output for the input URDF with calibrated origins")
    return "json"


def cmd_calibrate(args) -> int:
    """Tables to -o (and --poe-output); the report to stdout, or to stderr when a table goes to stdout (-o -)."""
    from poe2dh.calibration.fit import calibrate
    from poe2dh.calibration.measurements import read_measurements
    from poe2dh.errors import InputError

    if args.output == "-" and args.poe_output == "-":
        raise InputError("-o - and --poe-output - cannot both go to stdout")
    # "-" is standard input (a pipe from 'poe2dh simulate'), not a file an output could overwrite.
    inputs = (args.input,) if args.measurements == "-" else (args.input, args.measurements)
    from poe2dh.cli.outputs import POE_OUTPUTS, output_format

    outputs = [p for p in (args.output, args.poe_output, args.urdf_output, args.report) if p and not _to_stdout(p)]
    if args.report is not None and _to_stdout(args.report):
        raise InputError("--report needs a file name (an HTML page), not stdout")
    check_distinct(outputs)
    table_format = _table_output_format(args.output)
    poe_format = args.poe_output and output_format(args.poe_output, POE_OUTPUTS, "json", "--poe-output", "calibrate")
    for path in outputs:  # refuse before minutes of fitting, not after
        check_output(path, inputs, args.force)
    src = _load(args)
    if args.urdf_output:
        from poe2dh.formats.urdf.calibrated import check_urdf_output

        check_urdf_output(src, args.fix_scale, args.helical)
    meas = read_measurements(args.measurements, src.model.n)
    if args.rotation_noise is not None and args.noise is None:
        raise InputError("--rotation-noise needs --noise (the position noise it goes with)")
    import numpy as np

    bounds = src.joint_limits()  # the limits the source states (not the samplers' defaults), for the diagnosis
    lower, upper = (np.array([bounds.get(nm, (np.nan, np.nan))[k] for nm in src.model.names], dtype=float)
                    for k in (0, 1))
    with batch.progress(args, None, "calibrate", "evaluation") as bar:
        res = calibrate(src.model, meas, position_only=args.position_only, rotation_weight=args.rotation_weight,
                        helical=args.helical, fix_scale=args.fix_scale, loss=args.loss, holdout=args.holdout,
                        seed=args.seed, progress=bar.update, noise=args.noise, rotation_noise=args.rotation_noise,
                        lower=lower, upper=upper, angles=args.angles)
    if not res.converged:
        sys.stderr.write(f"{PROG}: calibration did not converge after {res.iterations} iterations: {res.message}\n")
        return 1
    urdf_text = None
    if args.urdf_output:  # built (and checked) before any file is written
        from poe2dh.formats.urdf.calibrated import calibrated_urdf

        urdf_text = calibrated_urdf(src.chain, res.actual)
    page = None
    if args.report:  # built before any file is written, as the URDF
        from poe2dh.views.report import report_page

        from poe2dh.calibration.measurements import in_unit

        # the residuals per pose in the nominal model's unit, as the fit saw them
        page = report_page(res, in_unit(meas, src.model.length_unit, src.model.types)[0], args.convention,
                           args.angles, limits=src.joint_limits())
    from poe2dh.formats.table import with_limits
    from poe2dh.io import export

    limits = src.joint_limits()  # calibration moves the axes, not the joint readings: the nominal's limits hold
    table = res.hayati if args.convention == "hayati" else res.dh
    table_text = export(with_limits(table, limits), table_format, args.convention, args.angles)
    write_output(args.output, table_text, inputs=inputs, force=args.force)
    if args.poe_output:
        from poe2dh.formats.poe_matrix import matrix_text
        from poe2dh.formats.poe_json import poe_json_text

        text = matrix_text(res.actual) if poe_format == "txt" else poe_json_text(res.actual)
        write_output(args.poe_output, text, inputs=inputs, force=args.force)
    if urdf_text is not None:
        write_output(args.urdf_output, urdf_text, inputs=inputs, force=args.force)
    if page is not None:
        write_output(args.report, page, inputs=inputs, force=args.force)
    from poe2dh.textio.escape import terminal

    report = sys.stderr if "-" in (args.output, args.poe_output) else sys.stdout
    report.write(terminal(res.to_json() if args.format == "json" else res.to_text(args.angles)))
    if not res.ok:  # the outputs are written (nothing is lost), and the report says the fit failed
        sys.stderr.write(terminal(f"{PROG}: calibration failed: {args.input}: the fitted model does not explain "
                                  f"the measurements; likely cause: {'; '.join(res.verdict.causes)}\n"))
        return 1
    return 0


COMMANDS = {"convert": cmd_convert, "dh2poe": cmd_dh2poe, "verify": cmd_verify, "compare": cmd_compare,
            "show": cmd_show, "plot": cmd_plot, "identifiability": cmd_identifiability,
            "simulate": cmd_simulate, "calibrate": cmd_calibrate}
