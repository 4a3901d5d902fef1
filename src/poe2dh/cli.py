"""Command-line shell over the library: ``poe2dh convert | dh2poe | verify | compare | show | plot |
identifiability | simulate | calibrate``.

Exit status: 0 success, 1 verification failed or compared models differ, 2 bad input (one line on
stderr, never a traceback, never a partial output file).  Warnings are one
line each on stderr.  Each command imports only what it needs.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

from poe2dh.formats._io import _stdout, check_distinct, check_output, write_output


PROG = "poe2dh"


#: ``convert --format`` choices (poe2dh.exporters.FORMATS; listed here so the parser imports nothing).
CONVERT_FORMATS = ["text", "json", "csv", "yaml", "markdown", "latex", "matlab", "rtb", "urdf"]


#: Largest --samples accepted: a million configurations verify in minutes and fit in memory.
MAX_SAMPLES = 1_000_000


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse's default prints usage too)
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


def _packages(items):
    from poe2dh.errors import InputError

    out = {}
    for it in items or []:
        if "=" not in it:
            raise InputError(f"--package expects NAME=DIR, got {it!r}")
        k, v = it.split("=", 1)
        out[k] = v
    return out


def _add_input(p, urdf=True):
    p.add_argument("input", help="URDF/xacro, POE matrix (.txt/.csv), POE JSON or D-H JSON table")
    p.add_argument("--types", help="joint types of a POE matrix, e.g. RRPRRH (default: inferred from the twists)")
    p.add_argument("--unit", help="length unit label of a POE matrix file, e.g. mm (URDF: m)")
    if urdf:
        p.add_argument("--base", help="URDF: base link of the chain (default: the root link)")
        p.add_argument("--tip", help="URDF: tip link (default: end of the longest chain of movable joints)")
        p.add_argument("--package", action="append", metavar="NAME=DIR",
                       help="xacro/URDF: resolve package://NAME to DIR (repeatable)")
        _add_trust(p)


def _add_trust(p):
    p.add_argument("--trust-xacro", action="store_true",
                   help="xacro: evaluate expressions as Python, with $(env) and files anywhere (only for "
                        "files you trust; by default arithmetic, math and properties only)")


def _trust(args, *paths) -> bool:
    """--trust-xacro given: say so once on stderr when a xacro input is about to be evaluated."""
    if getattr(args, "trust_xacro", False) and any(p and p.lower().endswith(".xacro") for p in paths):
        sys.stderr.write(f"{PROG}: warning: --trust-xacro: xacro expressions run as Python with full "
                         "access to files and the environment\n")
        return True
    return False


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description="Exact POE <-> general D-H conversion, verified against Pinocchio.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    c = sub.add_parser("convert", help="model -> general D-H table")
    _add_input(c)
    c.add_argument("--format", choices=CONVERT_FORMATS, default="text",
                   help="text, json (SPEC section 6), csv, yaml, markdown, latex, matlab (Robotics System "
                        "Toolbox script), rtb (Robotics Toolbox for Python script), urdf (D-H frames as links)")
    c.add_argument("--convention", choices=["standard", "modified"], default="standard")
    c.add_argument("--angles", choices=["rad", "deg"], default="rad")
    c.add_argument("--precision", type=int, default=None,
                   help="significant digits (default: 6 in text/markdown/latex, full precision otherwise)")
    c.add_argument("--verify", action="store_true", help="check FK against Pinocchio first; exit 1 if it fails")
    c.add_argument("--samples", type=int, default=1000, help="configurations for --verify (default 1000)")
    c.add_argument("--tolerance", type=float, default=None, help="relative tolerance for --verify (default 1e-9)")
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--as-revolute", action="store_true",
                   help="the nearest model without helical joints: each helical joint's pitch dropped (its axis "
                        "and scale kept); the FK change is reported on stderr")
    c.add_argument("--max-pitch", type=float, default=None, metavar="P",
                   help="implies --as-revolute: refuse (exit 2) when some |pitch| exceeds P (length unit per rad)")
    c.add_argument("--unit-scale", action="store_true",
                   help="set every joint scale to 1 (axes and pitches kept); the FK change is reported on stderr")
    c.add_argument("--like", metavar="TABLE",
                   help="pick each row's sign choices (x-axis flips; base/tool split) closest to this D-H table of "
                        "the same robot (JSON, CSV or YAML, e.g. the vendor's); FK is unchanged")
    c.add_argument("-o", "--output", help="output file (default: stdout); written atomically")
    c.add_argument("--force", action="store_true", help="replace an existing output file")

    d = sub.add_parser("dh2poe", help="D-H table (JSON, CSV or YAML) -> POE model")
    d.add_argument("input", help="D-H table: JSON (poe2dh/general-dh/v1), CSV or YAML")
    d.add_argument("--form", choices=["base", "tool", "local"], default="base")
    d.add_argument("--format", choices=["text", "json", "txt"], default="text",
                   help="text: readable; json: poe2dh/poe/v1; txt: the seed's 6 x (n+1) matrix")
    d.add_argument("-o", "--output", help="output file (default: stdout); written atomically")
    d.add_argument("--force", action="store_true", help="replace an existing output file")

    v = sub.add_parser("verify", help="FK of the converted D-H table (and POE model) vs Pinocchio")
    _add_input(v)
    v.add_argument("--samples", type=int, default=1000)
    v.add_argument("--seed", type=int, default=0)
    v.add_argument("--tolerance", type=float, default=None, help="max position error relative to reach (default 1e-9)")
    v.add_argument("--format", choices=["text", "json"], default="text")

    m = sub.add_parser("compare", help="are two models the same robot? FK of A vs B; exit 1 when they differ")
    m.add_argument("a", help="model A: URDF, POE (matrix/JSON/YAML) or D-H table (JSON/CSV/YAML)")
    m.add_argument("b", help="model B, the same kinds; joints are matched in chain order")
    m.add_argument("--free-base", action="store_true", help="factor out a constant base transform (reported)")
    m.add_argument("--free-tool", action="store_true", help="factor out a constant tool transform (reported)")
    m.add_argument("--base", help="URDF: base link of the chain, for both inputs (default: the root link)")
    m.add_argument("--tip", help="URDF: tip link, for both inputs (default: end of the longest chain of movable joints)")
    m.add_argument("--base-b", help="URDF: base link of B's chain where it differs from --base")
    m.add_argument("--tip-b", help="URDF: tip link of B's chain where it differs from --tip")
    m.add_argument("--package", action="append", metavar="NAME=DIR",
                   help="xacro/URDF: resolve package://NAME to DIR (repeatable)")
    m.add_argument("--unit-a", help="length unit of A when its file does not say (e.g. mm)")
    m.add_argument("--unit-b", help="length unit of B when its file does not say")
    m.add_argument("--samples", type=int, default=1000)
    m.add_argument("--seed", type=int, default=0)
    m.add_argument("--tolerance", type=float, default=None,
                   help="max position difference relative to A's reach, and rotation in rad (default 1e-9)")
    m.add_argument("--format", choices=["text", "json"], default="text")
    _add_trust(m)

    s = sub.add_parser("show", help="the three POE forms and the D-H table, side by side per joint")
    _add_input(s)
    s.add_argument("--convention", choices=["standard", "modified"], default="standard")
    s.add_argument("--angles", choices=["rad", "deg"], default="rad")
    s.add_argument("--precision", type=int, default=None, help="significant digits (default 6)")

    g = sub.add_parser("plot", help="picture of the D-H frames (png/svg/pdf; needs matplotlib)")
    _add_input(g)
    g.add_argument("-o", "--output", required=True, help="image file: .png, .svg or .pdf; written atomically")
    g.add_argument("--q", nargs="+", metavar="Q", help="configuration, one value per joint (default 0)")
    g.add_argument("--convention", choices=["standard", "modified"], default="standard",
                   help="which D-H frames get triads (default standard)")
    g.add_argument("--force", action="store_true", help="replace an existing output file")

    i = sub.add_parser("identifiability", help="ranks of the POE and D-H identification Jacobians vs 5h+4r+2t+n+6")
    _add_input(i)
    i.add_argument("--samples", type=int, default=100, help="random configurations (default 100)")
    i.add_argument("--seed", type=int, default=0)
    i.add_argument("--format", choices=["text", "json"], default="text")

    sm = sub.add_parser("simulate", help="perturb a nominal model at random and write measured poses (CSV)")
    _add_input(sm)
    sm.add_argument("--perturb", type=float, required=True, metavar="SIGMA",
                    help="std of each POE chart coordinate: rad, SIGMA x length scale for lengths, SIGMA for scales")
    sm.add_argument("--noise", type=float, required=True, metavar="SIGMA",
                    help="position noise std per axis, in the model's length unit")
    sm.add_argument("--rotation-noise", type=float, default=None, metavar="RAD",
                    help="rotation noise std per axis in rad (default: noise / length scale)")
    sm.add_argument("--samples", type=int, default=100, help="measured poses (default 100)")
    sm.add_argument("--position-only", action="store_true", help="write positions only (no quaternion columns)")
    sm.add_argument("--seed", type=int, default=0)
    sm.add_argument("-o", "--output", help="measurements CSV (default: stdout); written atomically")
    sm.add_argument("--truth", help="also write the perturbed robot as a D-H JSON table (SPEC section 6)")
    sm.add_argument("--force", action="store_true", help="replace existing output files")

    cb = sub.add_parser("calibrate", help="identify the actual POE model from measured poses; write its D-H table")
    _add_input(cb)
    cb.add_argument("--measurements", required=True,
                    help="CSV: q1..qn, x, y, z[, qw, qx, qy, qz]; - reads standard input")
    cb.add_argument("--position-only", action="store_true", help="fit positions only (ignore quaternion columns)")
    cb.add_argument("--helical", action="store_true",
                    help="identify a pitch for every revolute joint (treat it as helical: the general POE model)")
    cb.add_argument("--fix-scale", action="store_true",
                    help="hold every joint scale at exactly 1 (default: fit one per joint); URDF, MATLAB and "
                         "Robotics Toolbox outputs need it")
    cb.add_argument("--loss", choices=["linear", "soft_l1", "huber"], default="linear",
                    help="linear: least squares (default); soft_l1, huber: robust to outliers (listed in the report)")
    cb.add_argument("--holdout", type=float, default=0.0, metavar="FRACTION",
                    help="keep this fraction of the poses (random, --seed) out of the fit; report their residuals")
    cb.add_argument("--seed", type=int, default=0, help="random choice of the --holdout poses (default 0)")
    cb.add_argument("--urdf-output", metavar="URDF",
                    help="URDF input: also write it with the chain's joint origins calibrated (needs --fix-scale, "
                         "no helical joint)")
    cb.add_argument("--rotation-weight", type=float, default=None, metavar="LENGTH_PER_RAD",
                    help="weight of rotation residuals (default: the model's length scale)")
    cb.add_argument("-o", "--output", required=True,
                    help="actual robot as a D-H JSON table; written atomically (-: stdout, the report to stderr)")
    cb.add_argument("--poe-output", help="also write the actual POE model (.json: poe2dh/poe/v1; .txt: 6 x (n+1) matrix)")
    cb.add_argument("--convention", choices=["standard", "modified"], default="standard")
    cb.add_argument("--angles", choices=["rad", "deg"], default="rad")
    cb.add_argument("--format", choices=["text", "json"], default="text", help="format of the report on stdout")
    cb.add_argument("--force", action="store_true", help="replace existing output files")
    return p


def _load(args):
    from poe2dh.formats.registry import load

    return load(args.input, types=args.types, unit=args.unit, base=getattr(args, "base", None),
                tip=getattr(args, "tip", None), packages=_packages(getattr(args, "package", None)),
                trust_xacro=_trust(args, args.input))


def cmd_convert(args) -> int:
    from poe2dh.formats.registry import export
    from poe2dh.formats.urdf.writer import urdf_limits
    from poe2dh.formats.registry import conversion

    src = orig = _load(args)
    if args.max_pitch is not None:  # a pitch bound only means something for the nearest R/P model
        args.as_revolute = True
    if args.as_revolute or args.unit_scale:
        src = _nearest(src, args)
    conv = conversion(src)  # a D-H table read in is written out as it is, not re-derived
    if args.verify:
        from poe2dh.checks.verify import verify_source

        report = verify_source(src, conv, samples=args.samples, seed=args.seed, tolerance=args.tolerance)
        if not report.ok:
            sys.stderr.write(f"{PROG}: verification failed: {report.summary()}\n")
            return 1
    dh = conv.dh
    if args.like:
        from poe2dh.core.poe import length_scale
        from poe2dh.conversion.signs import like
        from poe2dh.formats.registry import read_table

        dh = like(dh, read_table(args.like), length_scale(src.model), where=f"--like {args.like}", seed=args.seed)
    limits = None
    if args.format == "urdf" and getattr(orig, "chain", None) is not None:
        limits = urdf_limits(orig.chain.urdf_text)  # keep the source's joint limits in the D-H URDF
    text = export(dh, args.format, args.convention, args.angles, args.precision, limits)
    write_output(args.output, text, inputs=(args.input,), force=args.force)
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
    sys.stderr.write(f"{PROG}: note: {args.input}: {what} changes FK by {fk_change(old, new, Q).text()}\n")
    return replace(src, model=new, dh=None, chain=None, kind=src.kind + "+nearest") if src.chain is not None else \
        replace(src, model=new, dh=None)


def cmd_dh2poe(args) -> int:
    from poe2dh.errors import InputError
    from poe2dh.formats.registry import load
    from poe2dh.formats.poe_matrix import matrix_text
    from poe2dh.formats.poe_json import poe_json_text

    src = load(args.input)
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
    from poe2dh.conversion.standard import convert
    from poe2dh.checks.verify import verify_source

    src = _load(args)
    conv = convert(src.model)
    report = verify_source(src, conv, samples=args.samples, seed=args.seed, tolerance=args.tolerance)
    _stdout(report.to_json() if args.format == "json" else report.to_text())
    return 0 if report.ok else 1


def _check_options(args) -> None:
    """Numeric options are checked up front, whether or not the command would use them."""
    import math

    from poe2dh.errors import InputError

    for opt in ("samples", "precision"):
        val = getattr(args, opt, None)
        if val is not None and val < 1:
            raise InputError(f"--{opt} must be a positive integer, got {val}")
    samples = getattr(args, "samples", None)
    if samples is not None and samples > MAX_SAMPLES:  # numpy cannot even shape 1e20 rows; 1e7 would swap
        raise InputError(f"--samples must be at most {MAX_SAMPLES}, got {samples}")
    seed = getattr(args, "seed", None)
    if seed is not None and seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {seed}")
    tol = getattr(args, "tolerance", None)
    if tol is not None and not (math.isfinite(tol) and tol > 0):
        raise InputError(f"--tolerance must be a positive number, got {tol}")


def _one_line(e: BaseException, limit: int = 400) -> str:
    """The message's first line, control characters escaped, at most limit characters."""
    text = str(e).strip()
    line = text.splitlines()[0] if text else type(e).__name__
    line = "".join(c if c.isprintable() else repr(c)[1:-1] for c in line)
    return line if len(line) <= limit else line[:limit] + "..."


def cmd_compare(args) -> int:
    from poe2dh.checks.compare import compare_sources
    from poe2dh.formats.registry import load

    from poe2dh.errors import InputError

    packages = _packages(args.package)
    urdf = [os.path.splitext(p)[1].lower() in (".urdf", ".xacro") for p in (args.a, args.b)]
    if (args.base or args.tip) and not any(urdf):
        raise InputError("--base/--tip apply to URDF input only, and neither A nor B is a URDF")
    if (args.base_b or args.tip_b) and not urdf[1]:
        raise InputError(f"--base-b/--tip-b apply to a URDF B only; {args.b} is not one")
    # The chain options go to whichever inputs are URDFs; a table or POE file carries its own chain.
    chain_a = dict(base=args.base, tip=args.tip, packages=packages) if urdf[0] else {}
    chain_b = dict(base=args.base_b or args.base, tip=args.tip_b or args.tip, packages=packages) if urdf[1] else {}
    trust = _trust(args, args.a, args.b)
    sa = load(args.a, unit=args.unit_a, trust_xacro=trust, **chain_a)
    sb = load(args.b, unit=args.unit_b, trust_xacro=trust, **chain_b)
    res = compare_sources(sa, sb, free_base=args.free_base, free_tool=args.free_tool, samples=args.samples,
                          seed=args.seed, tolerance=args.tolerance)
    if args.format == "json":
        import json

        _stdout(json.dumps(res.to_dict(), indent=2) + "\n")
    else:
        _stdout(res.to_text())
    return 0 if res.same else 1


def cmd_show(args) -> int:
    from poe2dh.views.show import show_text

    src = _load(args)
    _stdout(show_text(src, args.convention, args.angles, 6 if args.precision is None else args.precision))
    return 0


def cmd_plot(args) -> int:
    from poe2dh.conversion.standard import convert
    from poe2dh.views.plot import parse_q, render

    src = _load(args)
    dh = convert(src.model).dh
    q = parse_q(args.q, dh.n) if args.q else None
    image = render(dh, args.output, q, args.convention)
    write_output(args.output, image, inputs=(args.input,), force=args.force)
    return 0


def cmd_identifiability(args) -> int:
    from poe2dh.calibration.identifiability import identifiability

    src = _load(args)
    lower, upper = src.limits
    report = identifiability(src.model, samples=args.samples, seed=args.seed, lower=lower, upper=upper,
                             input_name=args.input)
    _stdout(report.to_json() if args.format == "json" else report.to_text())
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

    if args.truth is not None and _to_stdout(args.truth):
        raise InputError("--truth needs a file name (stdout carries the measurements)")
    check_distinct([None if _to_stdout(args.output) else args.output, args.truth])  # before anything is read
    for path in filter(None, (args.output, args.truth)):
        if not _to_stdout(path):
            check_output(path, (args.input,), args.force)
    src = _load(args)
    rng = np.random.default_rng(args.seed)
    truth = perturb(src.model, args.perturb, rng)
    q = sample_configurations(src.model, args.samples, rng, *src.limits)
    meas = simulate(truth, q, args.noise, args.rotation_noise, rng, args.position_only)
    outputs = [(args.output, measurements_csv(meas, f"poe2dh simulate {args.input} --perturb {args.perturb:g} "
                                                    f"--noise {args.noise:g} --seed {args.seed}"))]
    if args.truth:
        from poe2dh.conversion.standard import poe_to_dh
        from poe2dh.formats.dh_json import dumps_table

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            table = dumps_table(poe_to_dh(truth))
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
    sys.stderr.write(f"{PROG}: simulated {len(q)} poses of the perturbed {src.model.robot or 'robot'} "
                     f"(its tool is up to {moved:.3g}{unit} from the nominal's at these poses) -> "
                     f"{'stdout' if _to_stdout(args.output) else args.output}\n")
    return 0


def cmd_calibrate(args) -> int:
    """Tables to -o (and --poe-output); the report to stdout, or to stderr when a table goes to stdout (-o -)."""
    from poe2dh.calibration.fit import calibrate
    from poe2dh.calibration.measurements import read_measurements
    from poe2dh.errors import InputError
    from poe2dh.formats.dh_json import dumps_table

    if args.output == "-" and args.poe_output == "-":
        raise InputError("-o - and --poe-output - cannot both go to stdout")
    # "-" is standard input (a pipe from 'poe2dh simulate'), not a file an output could overwrite.
    inputs = (args.input,) if args.measurements == "-" else (args.input, args.measurements)
    outputs = [p for p in (args.output, args.poe_output, args.urdf_output) if p and not _to_stdout(p)]
    check_distinct(outputs)
    for path in outputs:  # refuse before minutes of fitting, not after
        check_output(path, inputs, args.force)
    src = _load(args)
    if args.urdf_output:
        from poe2dh.formats.urdf.calibrated import check_urdf_output

        check_urdf_output(src, args.fix_scale, args.helical)
    meas = read_measurements(args.measurements, src.model.n)
    res = calibrate(src.model, meas, position_only=args.position_only, rotation_weight=args.rotation_weight,
                    helical=args.helical, fix_scale=args.fix_scale, loss=args.loss, holdout=args.holdout,
                    seed=args.seed)
    if not res.converged:
        sys.stderr.write(f"{PROG}: calibration did not converge after {res.iterations} iterations: {res.message}\n")
        return 1
    urdf_text = None
    if args.urdf_output:  # built (and checked) before any file is written
        from poe2dh.formats.urdf.calibrated import calibrated_urdf

        urdf_text = calibrated_urdf(src.chain, res.actual)
    write_output(args.output, dumps_table(res.dh, args.convention, args.angles), inputs=inputs, force=args.force)
    if args.poe_output:
        from poe2dh.formats.poe_matrix import matrix_text
        from poe2dh.formats.poe_json import poe_json_text

        text = matrix_text(res.actual) if args.poe_output.lower().endswith(".txt") else poe_json_text(res.actual)
        write_output(args.poe_output, text, inputs=inputs, force=args.force)
    if urdf_text is not None:
        write_output(args.urdf_output, urdf_text, inputs=inputs, force=args.force)
    from poe2dh.formats._escape import terminal

    report = sys.stderr if "-" in (args.output, args.poe_output) else sys.stdout
    report.write(terminal(res.to_json() if args.format == "json" else res.to_text(args.angles)))
    return 0


COMMANDS = {"convert": cmd_convert, "dh2poe": cmd_dh2poe, "verify": cmd_verify, "compare": cmd_compare,
            "show": cmd_show, "plot": cmd_plot, "identifiability": cmd_identifiability,
            "simulate": cmd_simulate, "calibrate": cmd_calibrate}


def _silence_stdout() -> None:
    """After EPIPE, point stdout at devnull so the interpreter's final flush does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # stdout is not a real file (captured in tests)
        pass


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def show_warning(message, category, filename, lineno, file=None, line=None):
        # Only our own warnings reach the user; a library's RuntimeWarning on a
        # degenerate input is followed by our error, which says what is wrong.
        if category.__module__.startswith("poe2dh"):
            sys.stderr.write(f"{PROG}: warning: {_one_line(message)}\n")

    warnings.showwarning = show_warning
    from poe2dh.errors import Poe2dhError

    try:
        _check_options(args)
        return COMMANDS[args.command](args)
    except Poe2dhError as e:
        sys.stderr.write(f"{PROG}: error: {_one_line(e)}\n")
        return 2
    except (MemoryError, RecursionError) as e:
        sys.stderr.write(f"{PROG}: error: input too large or too deeply nested ({type(e).__name__})\n")
        return 2
    except BrokenPipeError:  # the reader of stdout went away (| head): not an error of ours
        _silence_stdout()
        return 0
    except Exception as e:  # a bug: one line, not a traceback, unless asked for
        if os.environ.get("POE2DH_DEBUG"):
            raise
        sys.stderr.write(f"{PROG}: internal error: {type(e).__name__}: {_one_line(e)} "
                         "(please report it; POE2DH_DEBUG=1 shows the traceback)\n")
        return 70
    except KeyboardInterrupt:
        sys.stderr.write(f"{PROG}: interrupted\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
