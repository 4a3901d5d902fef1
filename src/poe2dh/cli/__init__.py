"""Command-line shell over the library: ``poe2dh convert | dh2poe | verify | compare | show | plot |
identifiability | simulate | calibrate``.

Exit status: 0 success, 1 verification failed, compared models differ or a calibrated model does not
explain its measurements, 2 bad input (one line on stderr, never a traceback, never a partial output
file; a missing optional package too, naming its extra), 70 a bug.  Warnings are one
line each on stderr.  Each command imports only what it needs.  ``convert``, ``verify`` and
``identifiability`` also run batches (several inputs, or folders): see :mod:`poe2dh.cli.batch`.
"""

import os
import signal
import sys
import warnings

from poe2dh.cli.parser import PROG, build_parser, check_options

__all__ = ["main", "build_parser", "COMMANDS", "PROG"]


def one_line(e: BaseException, limit: int = 400) -> str:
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


#: The signals that end a run (exit status 128 + signal), and what stderr says.  SIGHUP is a dropped
#: terminal or ssh session, SIGQUIT Ctrl-\, SIGUSR1 and SIGALRM what job controllers and timeouts send.
_SIGNALS = {sig: word for sig, word in (
    (signal.SIGINT, "interrupted"), (signal.SIGTERM, "terminated"), (getattr(signal, "SIGHUP", None), "hung up"),
    (getattr(signal, "SIGQUIT", None), "quit"), (getattr(signal, "SIGUSR1", None), "stopped by SIGUSR1"),
    (getattr(signal, "SIGALRM", None), "stopped by SIGALRM")) if sig is not None}


def _on_signal(signum, frame):
    """A signal of _SIGNALS: remove our temporary files, one line on stderr, exit 128 + signal at once.

    Exiting here (not by raising KeyboardInterrupt) means no library's except clause can swallow
    the interrupt and no traceback is printed, whenever it arrives: during the imports too, when
    poe2dh.textio.files may be in sys.modules half initialised (no remove_temporaries yet: then it
    has made no temporary file either)."""
    try:
        try:
            remove = getattr(sys.modules.get("poe2dh.textio.files"), "remove_temporaries", None)
            if remove is not None:
                remove()
        except BaseException:  # noqa: BLE001 (nothing may stop the exit below)
            pass
        os.write(2, f"{PROG}: {_SIGNALS.get(signum, 'stopped')}\n".encode())
    finally:
        os._exit(128 + int(signum))


def internal_error(e: Exception, where: str = "") -> int:
    """A bug: one line naming it (re-raised with POE2DH_DEBUG set, for the traceback); exit 70."""
    if os.environ.get("POE2DH_DEBUG"):
        raise e
    sys.stderr.write(f"{PROG}: internal error: {where}{type(e).__name__}: {one_line(e)} "
                     "(please report it; POE2DH_DEBUG=1 shows the traceback)\n")
    return 70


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
    parser = build_parser()
    if not argv:  # no command: what each one does, to choose from
        sys.stderr.write(parser.format_help())
        return 2
    args = parser.parse_args(argv)
    args.xacro_args = xargs

    def show_warning(message, category, filename, lineno, file=None, line=None):
        # Only our own warnings reach the user; a library's RuntimeWarning on a
        # degenerate input is followed by our error, which says what is wrong.
        if category.__module__.startswith("poe2dh"):
            sys.stderr.write(f"{PROG}: warning: {one_line(message)}\n")

    warnings.showwarning = show_warning
    from poe2dh.errors import Poe2dhError

    try:
        check_options(args)
        from poe2dh.cli.batch import dispatch

        return dispatch(COMMANDS[args.command], args)
    except Poe2dhError as e:
        sys.stderr.write(f"{PROG}: error: {one_line(e)}\n")
        return 2
    except (MemoryError, RecursionError) as e:
        sys.stderr.write(f"{PROG}: error: input too large or too deeply nested ({type(e).__name__})\n")
        return 2
    except ImportError as e:  # an optional package that is not installed: say which extra installs it
        from poe2dh.errors import dependency_error

        missing = dependency_error(e, f"{PROG} {args.command}")
        if missing is None or os.environ.get("POE2DH_DEBUG"):
            return internal_error(e)
        sys.stderr.write(f"{PROG}: error: {missing}\n")
        return 2
    except BrokenPipeError:  # the reader of stdout went away (| head): not an error of ours
        from poe2dh.textio.files import silence_stdout

        silence_stdout()  # so the interpreter's final flush does not fail again
        return 0
    except Exception as e:  # a bug: one line, not a traceback, unless asked for
        return internal_error(e)
    except KeyboardInterrupt:
        sys.stderr.write(f"{PROG}: interrupted\n")
        return 130

