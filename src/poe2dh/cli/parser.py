"""The command line's parser: every subcommand, its options and their help, and the up-front option checks."""

from __future__ import annotations

import argparse
import re
import sys

PROG = "poe2dh"


#: ``convert --format`` choices (poe2dh.exporters.FORMATS; listed here so the parser imports nothing).
CONVERT_FORMATS = ["text", "json", "csv", "yaml", "markdown", "latex", "matlab", "rtb", "urdf", "mjcf", "sdf"]


#: Largest --samples accepted: a million configurations verify in minutes and fit in memory.
MAX_SAMPLES = 1_000_000


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse's default prints usage too)
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


def decimal(text: str) -> float:
    """An option's number: ASCII only, no digit grouping (float() would also take '1_000' or '１');
    nan and inf pass, for the option's own range check to name."""
    if not text.isascii() or "_" in text:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}")
    return float(text)


def integer(text: str) -> int:
    """An option's integer: ASCII digits only (a longer one than any option allows is left to its bound check)."""
    digits = text[1:] if text[:1] in "+-" else text
    if not (digits.isascii() and digits.isdigit()) or len(digits) > 300:
        raise argparse.ArgumentTypeError(f"not an integer: {text if len(text) <= 40 else text[:40] + '...'!r}")
    return int(text)


def packages_of(items):
    from poe2dh.errors import InputError

    out = {}
    for it in items or []:
        if "=" not in it:
            raise InputError(f"--package expects NAME=DIR, got {it!r}")
        k, v = it.split("=", 1)
        out[k] = v
    return out


def _add_input(p, urdf=True, many=False):
    if many:
        p.add_argument("input", nargs="+",
                       help="URDF/xacro, MJCF (.xml), SDFormat (.sdf), POE matrix (.txt/.csv), POE JSON or D-H JSON "
                            "table (- reads "
                            "standard input; NAME:=VALUE anywhere is a xacro argument); several files or folders run "
                            "as a batch (one line per failure, a summary table, the worst exit status)")
        p.add_argument("--glob", metavar="PATTERN", default=None,
                       help="which files of a folder input are read (default: *.urdf)")
        _add_quiet(p)
    else:
        p.add_argument("input", help="URDF/xacro, MJCF (.xml), SDFormat (.sdf), POE matrix (.txt/.csv), POE JSON or "
                                     "D-H JSON table (- reads standard input; NAME:=VALUE anywhere is a xacro "
                                     "argument)")
    p.add_argument("--types", help="joint types of a POE matrix, e.g. RRPRRH (default: inferred from the twists)")
    p.add_argument("--unit", help="length unit label of a POE matrix file, e.g. mm (URDF: m)")
    if urdf:
        p.add_argument("--base", help="URDF: base link of the chain (default: the root link); MJCF: base body "
                                         "(default: the worldbody's only child when it is fixed or floating, "
                                         "else world); SDFormat: link or frame (default: the model's root link, "
                                         "or world when it moves on a joint to the world)")
        p.add_argument("--tip", help="URDF: tip link, MJCF: tip body, SDFormat: link or frame (default: end of the "
                                     "longest chain of movable joints)")
        _add_model_option(p)
        _add_model_sources(p)
    _add_input_format(p, "the input")


def _add_model_option(p, what: str = "the input"):
    p.add_argument("--model", metavar="NAME", default=None,
                   help=f"SDFormat: the model of {what} the chain is read from (a world with several; "
                        "default: the file's only model)")


#: --input-format values (poe2dh.io.sniff.INPUT_FORMATS, which checks them; listed here so the parser
#: imports nothing).
INPUT_FORMATS = ["urdf", "xacro", "mjcf", "sdf", "json", "yaml", "csv", "txt"]


def _add_input_format(p, what: str):
    # A free value, not argparse choices: the registry names the kinds when refusing one, and the option's
    # value depends on the input (every kind with every input would be a product of meaningless cases).
    p.add_argument("--input-format", metavar="KIND", default=None,
                   help=f"read {what} as KIND whatever the name: {', '.join(INPUT_FORMATS)} (txt: a POE matrix; "
                        "default: by the extension; for - by the content)")


#: An xacro argument on the command line, as xacro itself takes it: NAME:=VALUE.
_XACRO_ARG = re.compile(r"[A-Za-z_][\w.-]*:=")


def xacro_args(argv: list[str]) -> tuple[list[str], dict]:
    """(argv without its xacro arguments, {name: value} of every NAME:=VALUE token), as xacro splits them."""
    rest, args = [], {}
    for a in argv:
        if _XACRO_ARG.match(a):
            k, v = a.split(":=", 1)
            args[k] = v
        else:
            rest.append(a)
    return rest, args


def _add_model_sources(p):
    """--package, --root and --trust-xacro: where a model's includes and packages may come from."""
    p.add_argument("--package", action="append", metavar="NAME=DIR",
                   help="xacro: resolve $(find NAME) and package://NAME to DIR, SDFormat: package://NAME and "
                        "model://NAME, and allow its files (repeatable; default: the model's own package, then "
                        "ROS_PACKAGE_PATH and AMENT_PREFIX_PATH)")
    p.add_argument("--root", action="append", metavar="DIR",
                   help="allow includes (MJCF, xacro, SDFormat) and packages inside DIR besides the model's own "
                        "folder; SDFormat's model://NAME is looked for as DIR/NAME (repeatable)")
    _add_trust(p)


def _add_quiet(p):
    p.add_argument("-q", "--quiet", action="store_true",
                   help="no progress bar (one is shown on stderr only when it is a terminal)")


def _add_report_output(p):
    p.add_argument("-o", "--output", help="report file (default: stdout); written atomically; with several inputs "
                   "a folder (an existing one, or a new name ending in /): one report per input, its name's stem + "
                   ".txt or .json")
    p.add_argument("--force", action="store_true", help="replace an existing output file")


def _add_trust(p):
    p.add_argument("--trust-xacro", action="store_true",
                   help="xacro: evaluate expressions as Python, with $(env) and files anywhere (only for "
                        "files you trust; by default arithmetic, math and properties only)")


def announce_trust(args, *paths) -> bool:
    """--trust-xacro given: say so once on stderr when a xacro input is about to be evaluated."""
    if getattr(args, "trust_xacro", False) and any(p and p.lower().endswith(".xacro") for p in paths):
        sys.stderr.write(f"{PROG}: warning: --trust-xacro: xacro expressions run as Python with full "
                         "access to files and the environment\n")
        return True
    return False


CONVENTION_HELP = "D-H convention of the table: standard (Rz Tz Rx Tx per row) or modified (Craig: Rx Tx Rz Tz)"
ANGLES_HELP = "angle unit of the table: rad (default) or deg"
REPORT_HELP = "report as text (default) or json"
FILE_REPORT_HELP = "report as text or json (default: from -o's extension, .txt or .json, else text)"


def _version() -> str:
    """The installed distribution's version; the package's own when it runs from a source tree."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("poe2dh")
    except PackageNotFoundError:
        from poe2dh import __version__

        return __version__


class _Version(argparse.Action):
    """--version, looked up only when asked for (importlib.metadata costs tens of ms of every start-up)."""

    def __call__(self, parser, namespace, values, option_string=None):
        sys.stdout.write(f"{PROG} {_version()}\n")
        parser.exit()


def _add_convert(sub) -> None:
    """poe2dh convert: model -> general D-H table."""
    c = sub.add_parser("convert", help="model -> general D-H table")
    _add_input(c, many=True)
    c.add_argument("--format", choices=CONVERT_FORMATS, default=None,
                   help="text, json (poe2dh/general-dh/v1), csv, yaml, markdown, latex, matlab (Robotics System "
                        "Toolbox script), rtb (Robotics Toolbox for Python script), urdf (D-H frames as links), mjcf "
                        "(MuJoCo model, D-H frames as bodies), sdf (SDFormat 1.9, D-H frames as links); default: from "
                        "-o's extension (.txt .json .csv .yaml .md .tex .m .py .urdf .xml .sdf), else text")
    c.add_argument("--convention", choices=["standard", "modified", "hayati"], default="standard",
                   help="standard or modified D-H, or hayati: the parallel-safe table, a hayati step "
                        "Tx(x) Ty(y) Rx(alpha) Ry(beta) where consecutive axes are nearer parallel than "
                        "perpendicular (exact where standard D-H is ill-conditioned)")
    c.add_argument("--angles", choices=["rad", "deg"], default="rad", help=ANGLES_HELP)
    c.add_argument("--precision", type=integer, default=None,
                   help="significant digits (default: 6 in text/markdown/latex, full precision otherwise)")
    c.add_argument("--length-unit", metavar="UNIT", default=None,
                   help="write the table's lengths (d, a, pitches, prismatic limits) in this unit: m, mm, cm, in, "
                        "... (the model must state its unit; --unit for a POE matrix)")
    c.add_argument("--verify", action="store_true", help="check FK against Pinocchio first; exit 1 if it fails")
    c.add_argument("--samples", type=integer, default=1000, help="configurations for --verify (default 1000)")
    c.add_argument("--tolerance", type=decimal, default=None, help="relative tolerance for --verify (default 1e-9)")
    c.add_argument("--seed", type=integer, default=0, help="random seed of the --verify configurations (default 0)")
    c.add_argument("--as-revolute", action="store_true",
                   help="the nearest model without helical joints: each helical joint's pitch dropped (its axis "
                        "and scale kept); the FK change is reported on stderr")
    c.add_argument("--max-pitch", type=decimal, default=None, metavar="P",
                   help="implies --as-revolute: refuse (exit 2) when some |pitch| exceeds P (length unit per rad)")
    c.add_argument("--unit-scale", action="store_true",
                   help="set every joint scale to 1 (axes and pitches kept); the FK change is reported on stderr")
    c.add_argument("--like", metavar="TABLE",
                   help="pick each row's sign choices (x-axis flips; base/tool split) closest to this D-H table of "
                        "the same robot (JSON, CSV or YAML, e.g. the vendor's); FK is unchanged")
    c.add_argument("-o", "--output", help="output file (default: stdout); written atomically; its extension picks "
                   "the format when --format is not given; with several inputs a folder (an existing one, or a new "
                   "name ending in /): one file per input, its name's stem + the format's extension")
    c.add_argument("--force", action="store_true", help="replace an existing output file")


def _add_dh2poe(sub) -> None:
    """poe2dh dh2poe: D-H table -> POE model."""
    d = sub.add_parser("dh2poe", help="D-H table (JSON, CSV or YAML) -> POE model")
    d.add_argument("input", help="D-H table: JSON (poe2dh/general-dh/v1), CSV or YAML")
    d.add_argument("--form", choices=["base", "tool", "local"], default="base",
                   help="POE form written: base (space) twists, tool (body) twists, or local frames and twists "
                        "(default base)")
    d.add_argument("--format", choices=["text", "json", "txt"], default=None,
                   help="text: readable; json: poe2dh/poe/v1; txt: the 6 x (n+1) POE matrix; default: from -o's "
                        "extension (.json, .txt), else text")
    d.add_argument("-o", "--output", help="output file (default: stdout); written atomically")
    d.add_argument("--force", action="store_true", help="replace an existing output file")


def _add_verify(sub) -> None:
    """poe2dh verify: FK of the table and the POE model vs an oracle."""
    v = sub.add_parser("verify", help="FK of the converted D-H table (and POE model) vs Pinocchio")
    _add_input(v, many=True)
    v.add_argument("--samples", type=integer, default=1000, help="random configurations checked (default 1000)")
    v.add_argument("--seed", type=integer, default=0, help="random seed of the configurations (default 0)")
    v.add_argument("--tolerance", type=decimal, default=None, help="max position error relative to reach (default 1e-9)")
    v.add_argument("--format", choices=["text", "json"], default=None, help=FILE_REPORT_HELP)
    _add_report_output(v)


def _add_compare(sub) -> None:
    """poe2dh compare: are two models the same robot."""
    m = sub.add_parser("compare", help="are two models the same robot? FK of A vs B; exit 1 when they differ")
    m.add_argument("a", help="model A: URDF, MJCF, SDFormat, POE (matrix/JSON/YAML) or D-H table (JSON/CSV/YAML)")
    m.add_argument("b", help="model B, the same kinds; joints are matched in chain order")
    m.add_argument("--free-base", action="store_true", help="factor out a constant base transform (reported)")
    m.add_argument("--free-tool", action="store_true", help="factor out a constant tool transform (reported)")
    m.add_argument("--base", help="URDF/MJCF/SDFormat: base link (body, frame) of the chain, for both inputs "
                                  "(default: the root)")
    m.add_argument("--tip", help="URDF/MJCF/SDFormat: tip link (body, frame), for both inputs (default: end of the "
                                 "longest chain of movable joints)")
    m.add_argument("--base-b", help="URDF/MJCF/SDFormat: base of B's chain where it differs from --base")
    m.add_argument("--tip-b", help="URDF/MJCF/SDFormat: tip of B's chain where it differs from --tip")
    _add_model_option(m, "A and B")
    _add_input_format(m, "A and B")
    m.add_argument("--unit-a", help="length unit of A when its file does not say (e.g. mm)")
    m.add_argument("--unit-b", help="length unit of B when its file does not say")
    m.add_argument("--samples", type=integer, default=1000, help="random configurations compared (default 1000)")
    m.add_argument("--seed", type=integer, default=0, help="random seed of the configurations (default 0)")
    m.add_argument("--tolerance", type=decimal, default=None,
                   help="max position difference relative to A's reach, and rotation in rad (default 1e-9)")
    m.add_argument("--format", choices=["text", "json"], default="text", help=REPORT_HELP)
    _add_model_sources(m)


def _add_show(sub) -> None:
    """poe2dh show: the POE forms and the D-H table side by side."""
    s = sub.add_parser("show", help="the three POE forms and the D-H table, side by side per joint")
    _add_input(s)
    s.add_argument("--convention", choices=["standard", "modified"], default="standard", help=CONVENTION_HELP)
    s.add_argument("--angles", choices=["rad", "deg"], default="rad", help=ANGLES_HELP)
    s.add_argument("--precision", type=integer, default=None, help="significant digits (default 6)")


def _add_plot(sub) -> None:
    """poe2dh plot: an image or an interactive page of the frames."""
    g = sub.add_parser("plot", help="picture of the frames: an image (png/svg/pdf), or an interactive HTML page "
                                    "with joint sliders and the table (needs the plot extra)")
    _add_input(g)
    g.add_argument("-o", "--output", required=True,
                   help="image file (.png, .svg, .pdf) or interactive page (.html: one file that works offline); "
                        "written atomically")
    g.add_argument("--q", nargs="+", metavar="Q", help="configuration, one value per joint (default 0), in the "
                   "table's units (--angles); on a page the joints it opens at")
    g.add_argument("--convention", choices=["standard", "modified", "hayati"], default="standard",
                   help="which frames are drawn: standard or modified D-H, or the hayati table's (default standard)")
    g.add_argument("--angles", choices=["rad", "deg"], default="rad",
                   help="angle unit of --q, and of the page's table and joint sliders (default rad)")
    g.add_argument("--verify", action="store_true",
                   help="check the tables' FK against Pinocchio first; exit 1 if it fails (an image is then not "
                        "written; a page is, with the figures shown on it)")
    g.add_argument("--no-meshes", action="store_true",
                   help=".html: leave out the link meshes of a URDF (a smaller page; the frames are the same)")
    g.add_argument("--view", default="iso", metavar="VIEW",
                   help="camera: iso (default), front (x-z plane), side (y-z plane), top (x-y plane), or "
                        "ELEV,AZIM in degrees, e.g. 30,-45 (a negative elevation: --view=-10,30)")
    g.add_argument("--dpi", type=integer, default=None,
                   help="resolution of a .png in dots per inch (default 110; 1 to 1200)")
    g.add_argument("--force", action="store_true", help="replace an existing output file")


def _add_identifiability(sub) -> None:
    """poe2dh identifiability: ranks of the identification Jacobians."""
    i = sub.add_parser("identifiability", help="ranks of the POE and D-H identification Jacobians vs 5h+4r+2t+n+6")
    _add_input(i, many=True)
    i.add_argument("--samples", type=integer, default=100, help="random configurations (default 100)")
    i.add_argument("--seed", type=integer, default=0, help="random seed of the configurations (default 0)")
    i.add_argument("--format", choices=["text", "json"], default=None, help=FILE_REPORT_HELP)
    _add_report_output(i)


def _add_simulate(sub) -> None:
    """poe2dh simulate: perturbed robot and measured poses."""
    sm = sub.add_parser("simulate", help="perturb a nominal model at random and write measured poses (CSV)")
    _add_input(sm)
    sm.add_argument("--perturb", type=decimal, required=True, metavar="SIGMA",
                    help="std of each POE chart coordinate: rad, SIGMA x length scale for lengths, SIGMA for scales")
    sm.add_argument("--noise", type=decimal, required=True, metavar="SIGMA",
                    help="position noise std per axis, in the model's length unit")
    sm.add_argument("--rotation-noise", type=decimal, default=None, metavar="RAD",
                    help="rotation noise std per axis in rad (default: noise / length scale)")
    sm.add_argument("--fix-scale", action="store_true",
                    help="keep every joint scale at exactly 1 (default: perturb each), the robot calibrate "
                         "--fix-scale fits")
    sm.add_argument("--helical", action="store_true",
                    help="perturb a pitch for every revolute joint too (the truth is helical), the robot calibrate "
                         "--helical fits")
    sm.add_argument("--samples", type=integer, default=100, help="measured poses (default 100)")
    sm.add_argument("--position-only", action="store_true", help="write positions only (no quaternion columns)")
    sm.add_argument("--seed", type=integer, default=0, help="random seed of the perturbation, poses and noise (default 0)")
    sm.add_argument("-o", "--output", help="measurements CSV (default: stdout); written atomically")
    sm.add_argument("--truth", help="also write the perturbed robot as a D-H JSON table (poe2dh/general-dh/v1)")
    sm.add_argument("--force", action="store_true", help="replace existing output files")


def _add_calibrate(sub) -> None:
    """poe2dh calibrate: the actual POE model from measured poses."""
    cb = sub.add_parser("calibrate", help="identify the actual POE model from measured poses; write its D-H table")
    _add_input(cb)
    cb.add_argument("--measurements", required=True,
                    help="CSV: q1..qn, x, y, z[, qw, qx, qy, qz]; - reads standard input (format: docs/calibration.md, 'The measurements file')")
    cb.add_argument("--position-only", action="store_true", help="fit positions only (ignore quaternion columns)")
    cb.add_argument("--helical", action="store_true",
                    help="identify a pitch for every revolute joint (treat it as helical: the general POE model)")
    cb.add_argument("--fix-scale", action="store_true",
                    help="hold every joint scale at exactly 1 (default: fit one per joint); URDF, MATLAB and "
                         "Robotics Toolbox outputs need it")
    cb.add_argument("--noise", type=decimal, default=None, metavar="SIGMA",
                    help="measurement noise, position std per axis in the model's length unit: the residual is "
                         "held to it (chi-square); default: estimated from the residual (docs/calibration.md, "
                         "'The verdict')")
    cb.add_argument("--rotation-noise", type=decimal, default=None, metavar="RAD",
                    help="with --noise: rotation noise std per axis in rad (default: noise / length scale)")
    cb.add_argument("--loss", choices=["linear", "soft_l1", "huber"], default="linear",
                    help="linear: least squares (default); soft_l1, huber: robust to outliers (listed in the report)")
    cb.add_argument("--holdout", type=decimal, default=0.0, metavar="FRACTION",
                    help="keep this fraction of the poses (random, --seed) out of the fit; report their residuals")
    cb.add_argument("--seed", type=integer, default=0, help="random choice of the --holdout poses (default 0)")
    cb.add_argument("--urdf-output", metavar="URDF",
                    help="URDF input: also write it with the chain's joint origins calibrated (needs --fix-scale, "
                         "no helical joint)")
    cb.add_argument("--rotation-weight", type=decimal, default=None, metavar="LENGTH_PER_RAD",
                    help="weight of rotation residuals (default: the model's length scale)")
    cb.add_argument("-o", "--output", required=True,
                    help="actual robot as a table: .json (also any other name), .csv or .yaml; written atomically "
                         "(-: JSON on stdout, the report to stderr)")
    cb.add_argument("--poe-output", help="also write the actual POE model (.json: poe2dh/poe/v1; .txt: 6 x (n+1) matrix)")
    cb.add_argument("--report", metavar="HTML",
                    help="also write the report as an interactive page: residuals per pose, the actual table with "
                         "1-sigma bars, nominal and actual robot overlaid, the verdict (needs the plot extra)")
    cb.add_argument("--convention", choices=["standard", "modified", "hayati"], default="standard",
                    help="table convention of -o (hayati: the parallel-safe table, regular where consecutive "
                         "axes are near-parallel, as on every calibrated arm)")
    cb.add_argument("--angles", choices=["rad", "deg"], default="rad",
                    help="angle unit of the table and the report, and of the measured revolute joint values when "
                         "the measurements do not state theirs ('# angle_unit: deg', or q1 [deg]): rad (default) "
                         "or deg")
    cb.add_argument("--format", choices=["text", "json"], default="text", help="format of the report on stdout")
    cb.add_argument("--force", action="store_true", help="replace existing output files")
    _add_quiet(cb)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description="Exact POE <-> general D-H conversion, verified against Pinocchio.")
    p.add_argument("--version", action=_Version, nargs=0,
                   help="print the installed version and exit")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser,
                           help="what to do (poe2dh COMMAND --help for its options)")
    _add_convert(sub)
    _add_dh2poe(sub)
    _add_verify(sub)
    _add_compare(sub)
    _add_show(sub)
    _add_plot(sub)
    _add_identifiability(sub)
    _add_simulate(sub)
    _add_calibrate(sub)
    return p


def check_options(args) -> None:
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
    from poe2dh.cli.outputs import FILE_OPTIONS

    for opt, flag in FILE_OPTIONS:
        if getattr(args, opt, None) == "":
            raise InputError(f"{flag} '': the file name is empty; name a file")
    tol = getattr(args, "tolerance", None)
    if tol is not None and not (math.isfinite(tol) and tol > 0):
        raise InputError(f"--tolerance must be a positive number, got {tol}")
