"""Batches: several inputs (or folders of them) in one process, one output per input, a summary, a progress bar.

A command whose parser takes ``input`` with ``nargs="+"`` runs through :func:`dispatch`. One file runs
the command as it always ran. Several files, or a folder (its files matching ``--glob``), run the
command once per file: a failure is one line naming the file and the others go on; the exit status is
the worst one (an internal error 70 > bad input 2 > verification failed 1 > 0); a summary table ends the run.
"""

from __future__ import annotations

import argparse
import contextlib
import glob
import os
import sys
import time
import warnings
from dataclasses import dataclass

from poe2dh.cli.parser import PROG

#: Which files of a folder input are read, unless --glob says otherwise.
DEFAULT_GLOB = "*.urdf"

#: Extension of each report a command writes into an -o folder (convert's follow its --format).
REPORT_EXTENSIONS = {"text": ".txt", "json": ".json"}


@dataclass
class Row:
    """One input of a batch, as the summary shows it."""

    input: str
    status: int = 0
    joints: int | None = None
    types: str = ""
    warnings: int = 0
    error: float | None = None  # D-H max position error / reach, when the command verified
    seconds: float = 0.0
    message: str = ""  # the error line of a refused input


_current: Row | None = None  # the batch row being filled, None outside batches


def note(**fields) -> None:
    """Record facts about the input being run (joints, verify error) for the batch summary; no-op outside a batch."""
    if _current is not None:
        for k, v in fields.items():
            setattr(_current, k, v)


def in_batch() -> bool:
    return _current is not None


def output_folder(args) -> str | None:
    """The -o FOLDER a batch writes this input's output into (None outside batches): writes stay inside it."""
    return getattr(args, "batch_folder", None)


# -- progress ---------------------------------------------------------------------------------------


class _NoBar:
    def update(self, n=1):
        pass

    def set_postfix_str(self, s):
        pass


def _bar_wanted(args) -> bool:
    if getattr(args, "quiet", False):
        return False
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


@contextlib.contextmanager
def progress(args, total: int | None, desc: str, unit: str = "it", delay: float = 0.5):
    """A tqdm bar on stderr (only on a terminal, without --quiet, not inside a batch's own bar).

    ``delay``: a run shorter than this never shows a bar (a single verify of 1000 samples is instant).
    """
    if in_batch() or not _bar_wanted(args):
        yield _NoBar()
        return
    from tqdm import tqdm  # imported only when a bar is shown: start-up time matters in batches

    real = sys.stderr
    with tqdm(total=total, desc=desc, unit=unit, file=real, leave=False, delay=delay) as bar:
        sys.stderr = _BarSafe(real)  # other writes to stderr (warnings, errors) clear the bar first
        try:
            yield bar
        finally:
            sys.stderr = real


class _BarSafe:
    """stderr while a bar is shown: each write clears the bars, writes, and redraws them."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, s):
        from tqdm import tqdm

        with tqdm.external_write_mode(file=self._stream):
            return self._stream.write(s)

    def __getattr__(self, name):
        return getattr(self._stream, name)


# -- inputs and outputs ------------------------------------------------------------------------------


def expand(items: list[str], pattern: str) -> tuple[list[str], list[str]]:
    """(files in order: each folder's matches sorted, files as given; folders with no match)."""
    files, empty = [], []
    for item in items:
        if os.path.isdir(item):
            found = sorted(p for p in glob.glob(os.path.join(glob.escape(item), pattern)) if os.path.isfile(p))
            files += found
            if not found:
                empty.append(item)
        else:
            files.append(item)
    return files, empty


def output_extension(args) -> str:
    """The extension of one output of this command in an -o folder."""
    if args.command == "convert":
        from poe2dh.io import EXTENSIONS

        return EXTENSIONS.get(args.format, "." + args.format)
    return REPORT_EXTENSIONS.get(getattr(args, "format", "text"), ".txt")


def output_names(files: list[str], folder: str, ext: str) -> dict[str, str]:
    """input -> folder/stem+ext; InputError naming both inputs when two would write the same file."""
    from poe2dh.errors import InputError

    out, seen = {}, {}
    for f in files:
        stem = os.path.splitext(os.path.basename(f))[0]
        target = os.path.join(folder, stem + ext)
        key = os.path.normcase(target).casefold()  # case-insensitive file systems would merge them too
        if key in seen:
            raise InputError(f"{seen[key]} and {f} would both write {target}; rename one, or run them apart")
        seen[key] = f
        out[f] = target
    return out


# -- running ------------------------------------------------------------------------------------------


def dispatch(cmd, args) -> int:
    """Run cmd on args: as before for one file, as a batch for several files or a folder."""
    from poe2dh.cli.outputs import FORMAT_OF, check_files, resolve_format

    items = getattr(args, "input", None)
    if not isinstance(items, list) or (len(items) == 1 and not os.path.isdir(items[0])):
        check_files(args)
        resolve_format(args)
        if isinstance(items, list):
            args.input = items[0]
        return cmd(args)
    if getattr(args, "format", "") is None:  # one output per input: the format is --format's (or the default)
        args.format = FORMAT_OF[args.command][1]
    files, empty = expand(items, getattr(args, "glob", None) or DEFAULT_GLOB)
    return run_batch(cmd, args, files, empty)


def _prepare_folder(args, files: list[str]) -> dict[str, str]:
    """Check every output of the batch before any input is read; create the -o folder."""
    from poe2dh.errors import InputError
    from poe2dh.textio.files import check_output

    folder = args.output
    targets = output_names(files, folder, output_extension(args))
    made = not os.path.isdir(folder)
    os.makedirs(folder, exist_ok=True)
    try:
        for f, t in targets.items():
            check_output(t, (f,), getattr(args, "force", False), within=folder)
    except InputError:
        if made:
            os.rmdir(folder)
        raise
    return targets


def _run_one(cmd, args, path: str, output: str | None, row: Row) -> int:
    from poe2dh.cli import internal_error, one_line
    from poe2dh.textio.escape import visible
    from poe2dh.errors import Poe2dhError

    global _current
    sub = argparse.Namespace(**vars(args))
    sub.input = path
    if hasattr(sub, "output"):
        sub.output = output
        sub.batch_folder = args.output if output is not None else None
    shown = warnings.showwarning

    def counting(message, category, *a, **kw):
        if category.__module__.startswith("poe2dh"):
            row.warnings += 1
        shown(message, category, *a, **kw)

    _current = row
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")  # the same note on two robots is two notes
            warnings.showwarning = counting
            return cmd(sub)
    except Poe2dhError as e:
        msg, shown = one_line(e), visible(path)
        return _refused(row, msg if msg.startswith(shown) else f"{shown}: {msg}")
    except (MemoryError, RecursionError) as e:
        return _refused(row, f"{visible(path)}: input too large or too deeply nested ({type(e).__name__})")
    except (BrokenPipeError, KeyboardInterrupt):
        raise
    except ImportError as e:
        from poe2dh.errors import dependency_error

        missing = dependency_error(e, f"{PROG} {args.command}")
        if missing is None or os.environ.get("POE2DH_DEBUG"):
            return internal_error(e, f"{visible(path)}: ")
        return _refused(row, f"{visible(path)}: {missing}")
    except Exception as e:
        return internal_error(e, f"{visible(path)}: ")
    finally:
        row.seconds = time.perf_counter() - t0
        _current = None


def _refused(row: Row, message: str) -> int:
    row.message = message
    sys.stderr.write(f"{PROG}: error: {message}\n")
    return 2


def _json_line(cmd, args, path: str, row: Row) -> int:
    """Run one input with its JSON output captured; write it as one JSON Lines record on stdout:
    {"input": path, "status": exit status, "result": the command's JSON (null if it wrote none), "error": line}."""
    import io
    import json

    from poe2dh.textio.files import write_stdout

    captured = io.StringIO()
    with contextlib.redirect_stdout(captured):
        row.status = _run_one(cmd, args, path, None, row)
    text = captured.getvalue().strip()
    record = {"input": path, "status": row.status, "result": json.loads(text) if text else None}
    if row.message:
        record["error"] = row.message
    write_stdout(json.dumps(record) + "\n")
    return row.status


def run_batch(cmd, args, files: list[str], empty: list[str]) -> int:
    """Each file in turn; the summary on stdout when the outputs went to files, else on stderr.

    To stdout, text outputs follow a header line each (``==> INPUT <==``); JSON ones are JSON Lines, one
    record per input (:func:`_json_line`), so the stream parses line by line."""
    from poe2dh.errors import InputError
    from poe2dh.textio.escape import terminal

    to_files = getattr(args, "output", None) not in (None, "-")
    json_lines = not to_files and getattr(args, "format", None) == "json"
    if not files:
        raise InputError(f"no input: {', '.join(empty)} has no file matching --glob {args.glob or DEFAULT_GLOB!r}")
    if to_files:
        from poe2dh.cli.outputs import check_folder

        check_folder(args.output)
    targets = _prepare_folder(args, files) if to_files else {}
    rows, t0 = [], time.perf_counter()
    for folder in empty:
        sys.stderr.write(terminal(f"{PROG}: error: {folder}: no file matches --glob {args.glob or DEFAULT_GLOB!r}")
                         + "\n")
    with progress(args, len(files), args.command, unit="robot", delay=0.0) as bar:
        for f in files:
            bar.set_postfix_str(terminal(os.path.basename(f)))
            row = Row(f)
            rows.append(row)
            if json_lines:
                _json_line(cmd, args, f, row)
            else:
                if not to_files:
                    sys.stdout.write(terminal(f"==> {f} <==\n"))
                row.status = _run_one(cmd, args, f, targets.get(f), row)
                if not to_files:
                    sys.stdout.write("\n")
            bar.update(1)
    total = time.perf_counter() - t0
    worst = max([r.status for r in rows] + [2 if empty else 0])
    out = sys.stdout if to_files else sys.stderr
    out.write(terminal(summary(rows, total, len(empty))))
    return worst


def summary(rows: list[Row], seconds: float, empty_folders: int = 0) -> str:
    """The batch's table: one line per input, then the totals."""
    status = {0: "ok", 1: "FAILED", 2: "error"}
    width = max([len(r.input) for r in rows] + [5])
    lines = [f"{'robot':<{width}}  {'joints':<12}{'warnings':>9}  {'verify err/reach':>16}  {'time':>9}  status"]
    for r in rows:
        joints = "-" if r.joints is None else f"{r.joints} {r.types}"
        err = "-" if r.error is None else f"{r.error:.3g}"
        lines.append(f"{r.input:<{width}}  {joints:<12}{r.warnings:>9}  {err:>16}  {r.seconds * 1e3:>6.1f} ms  "
                     f"{status.get(r.status, 'internal error')}")
    ok = sum(r.status == 0 for r in rows)
    rate = len(rows) / seconds if seconds > 0 else float("inf")
    tail = f"; {empty_folders} folder{'s' if empty_folders != 1 else ''} without a match" if empty_folders else ""
    # The first input also pays for the imports it needs (URDF parser, Pinocchio): the rest is the steady rate.
    rest = sum(r.seconds for r in rows[1:])
    steady = f", {(len(rows) - 1) / rest:.1f} per second after the first" if len(rows) > 1 and rest > 0 else ""
    lines.append(f"{len(rows)} input{'s' if len(rows) != 1 else ''}: {ok} ok, {len(rows) - ok} failed{tail}; "
                 f"{seconds:.2f} s ({rate:.1f} per second{steady})")
    return "\n".join(lines) + "\n"
