"""Command-line shell over the library: ``poe2dh convert | dh2poe | verify | compare | show | plot |
identifiability | simulate | calibrate``.

Exit status: 0 success, 1 verification failed or compared models differ, 2 bad input (one line on
stderr, never a traceback, never a partial output file).  Warnings are one
line each on stderr.  Each command imports only what it needs.  ``convert``, ``verify`` and
``identifiability`` also run batches (several inputs, or folders): see :mod:`poe2dh.cli.batch`.
"""

import os
import signal
import sys
import warnings

from poe2dh.cli.parser import PROG, _check_options, build_parser

__all__ = ["main", "build_parser", "COMMANDS", "PROG"]


def _one_line(e: BaseException, limit: int = 400) -> str:
    """The message's first line, control characters escaped, at most limit characters."""
    text = str(e).strip()
    line = text.splitlines()[0] if text else type(e).__name__
    line = "".join(c if c.isprintable() else repr(c)[1:-1] for c in line)
    return line if len(line) <= limit else line[:limit] + "..."


def __getattr__(name):
    if name == "COMMANDS":  # imported on use: main installs its signal handlers first
        from poe2dh.cli.commands import COMMANDS

        return COMMANDS
    raise AttributeError(f"module 'poe2dh.cli' has no attribute {name!r}")


_SIGNALS = {signal.SIGINT: ("interrupted", 130), signal.SIGTERM: ("terminated", 143)}


def _on_signal(signum, frame):
    """SIGINT/SIGTERM: remove our temporary files, one line on stderr, exit 128 + signal at once.

    Exiting here (not by raising KeyboardInterrupt) means no library's except clause can swallow
    the interrupt and no traceback is printed, whenever it arrives (during the imports too)."""
    remove = getattr(sys.modules.get("poe2dh.formats._io"), "remove_temporaries", None)  # None: still importing
    if remove is not None:
        remove()
    word, code = _SIGNALS.get(signum, ("stopped", 128 + signum))
    try:
        os.write(2, f"{PROG}: {word}\n".encode())
    finally:
        os._exit(code)


def main(argv=None) -> int:
    old = {}
    for sig in _SIGNALS:
        if signal.getsignal(sig) == signal.SIG_IGN:  # nohup, or a background job: stay ignored
            continue
        try:
            old[sig] = signal.signal(sig, _on_signal)
        except ValueError:  # not the main thread (a library caller's worker): leave its handlers
            pass
    try:
        return _main(argv)
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


def _main(argv) -> int:
    from poe2dh.cli.commands import COMMANDS
    from poe2dh.cli.parser import xacro_args

    argv, xargs = xacro_args(sys.argv[1:] if argv is None else [str(a) for a in argv])
    args = build_parser().parse_args(argv)
    args.xacro_args = xargs

    def show_warning(message, category, filename, lineno, file=None, line=None):
        # Only our own warnings reach the user; a library's RuntimeWarning on a
        # degenerate input is followed by our error, which says what is wrong.
        if category.__module__.startswith("poe2dh"):
            sys.stderr.write(f"{PROG}: warning: {_one_line(message)}\n")

    warnings.showwarning = show_warning
    from poe2dh.errors import Poe2dhError

    try:
        _check_options(args)
        from poe2dh.cli.batch import dispatch

        return dispatch(COMMANDS[args.command], args)
    except Poe2dhError as e:
        sys.stderr.write(f"{PROG}: error: {_one_line(e)}\n")
        return 2
    except (MemoryError, RecursionError) as e:
        sys.stderr.write(f"{PROG}: error: input too large or too deeply nested ({type(e).__name__})\n")
        return 2
    except BrokenPipeError:  # the reader of stdout went away (| head): not an error of ours
        from poe2dh.formats._io import silence_stdout

        silence_stdout()  # so the interpreter's final flush does not fail again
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

