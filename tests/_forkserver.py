"""A warmed-up poe2dh for the hostile corpora: every case still runs in a process of its own.

A fresh interpreter spends ~0.3 s importing numpy, yourdfpy, Pinocchio and scipy before poe2dh
reads a byte; the corpora run a few hundred cases.  This server imports them once, then forks one
child per case: the child gets its own working directory, address-space limit, stdin (/dev/null),
stdout and stderr (files named by the caller), runs ``cli.main(argv)`` as the console script does,
and exits with its status.  A crash, a signal or a timeout kills only the child, and the caller sees
the same exit status a subprocess would give (negative: killed by that signal).

Protocol (test_hostile.forked_cli): one JSON request per line on stdin, {"args", "cwd", "stdout",
"stderr", "timeout", "memory_mib"}; one JSON reply per line on stdout, {"rc", "seconds"} (rc null
after a timeout).
"""

from __future__ import annotations

import json
import os
import resource
import signal
import sys
import time


def _child(job: dict, reply_fd: int) -> None:
    os.close(reply_fd)
    try:
        devnull = os.open(os.devnull, os.O_RDONLY)
        os.dup2(devnull, 0)
        for fd, path in ((1, job["stdout"]), (2, job["stderr"])):
            f = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(f, fd)
            os.close(f)
        if job.get("cwd"):
            os.chdir(job["cwd"])
        if job.get("memory_mib"):
            limit = int(job["memory_mib"]) << 20
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        from poe2dh import cli

        try:
            rc = cli.main(job["args"])
        except SystemExit as e:
            rc = e.code if isinstance(e.code, int) else 0 if e.code is None else 1
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except Exception:  # a closed or full stdout is the case under test: its status is rc
                pass
    except BaseException:  # what an interpreter would print and exit 1 with
        import traceback

        traceback.print_exc()
        rc = 1
    os._exit(rc if isinstance(rc, int) else 1)


def main() -> None:
    # What the corpus commands import lazily (convert, verify, calibrate on URDF, MJCF, xacro, tables).
    import poe2dh.calibration.fit  # noqa: F401
    import poe2dh.checks.verify  # noqa: F401
    import poe2dh.cli.batch  # noqa: F401
    import poe2dh.cli.commands  # noqa: F401
    import poe2dh.formats.mjcf.reader  # noqa: F401
    import poe2dh.io.registry  # noqa: F401
    import poe2dh.formats.urdf.reader  # noqa: F401
    import pinocchio  # noqa: F401
    import scipy.optimize  # noqa: F401
    import yaml  # noqa: F401
    import yourdfpy  # noqa: F401

    reply_fd = os.dup(1)
    reply = os.fdopen(reply_fd, "w")
    for line in sys.stdin:
        job = json.loads(line)
        t0 = time.perf_counter()
        reply.flush()
        pid = os.fork()
        if pid == 0:
            _child(job, reply_fd)
        deadline = t0 + float(job.get("timeout", 60))
        status = None
        while True:
            done, st = os.waitpid(pid, os.WNOHANG)
            if done:
                status = st
                break
            if time.perf_counter() > deadline:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                break
            time.sleep(0.001)
        rc = None if status is None else os.waitstatus_to_exitcode(status)
        reply.write(json.dumps({"rc": rc, "seconds": time.perf_counter() - t0}) + "\n")
        reply.flush()


if __name__ == "__main__":
    main()
