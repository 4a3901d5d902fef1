#!/usr/bin/env python
"""Cold start of each reader against the import of its own parser (run on demand, not collected by pytest).

    python tests/benchmarks/bench_startup.py [--repeat K]

Each command runs in a fresh interpreter, K times, interleaved with its yardstick (so load changes hit
both alike); the figure is the median of the K paired ratios of CPU time (user + system of the child,
from the kernel's accounting: a loaded machine's waiting is not counted), and of wall time beside it.

* ``poe2dh convert robots/ur5e.urdf`` against ``python -c "import yourdfpy, numpy"``: a URDF is read by
  yourdfpy, whose import (trimesh, scipy, networkx) is most of the start-up; target <= 1.3.
* ``poe2dh convert tests/data/mjcf/ur5e.xml`` against ``python -c "import mujoco, numpy"`` (MJCF by MuJoCo).
* ``poe2dh convert`` of a D-H JSON table against ``python -c "import numpy"`` (no parser to load).

Exit status 1 when the URDF ratio misses its target.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TARGET = 1.3


def _timed(cmd: list[str]) -> tuple[float, float]:
    """(CPU seconds, wall seconds) of one child process run to completion."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=os.environ)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), wall


def pair(cmd: list[str], yardstick: list[str], repeat: int) -> dict:
    """Median paired ratios cmd / yardstick of CPU and wall time, after one warm-up of each."""
    _timed(cmd), _timed(yardstick)
    cpu, wall, base = [], [], []
    for _ in range(repeat):
        a, b = _timed(cmd), _timed(yardstick)
        cpu.append(a[0] / b[0])
        wall.append(a[1] / b[1])
        base.append(b[0])
    return {"cpu": statistics.median(cpu), "wall": statistics.median(wall), "cpu_min": min(cpu), "cpu_max": max(cpu),
            "yardstick_cpu_s": statistics.median(base)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args(argv)
    out = Path(tempfile.mkdtemp()) / "table.json"
    poe2dh = [sys.executable, "-c", "import sys; from poe2dh.cli import main; sys.exit(main())", "convert"]
    table = Path(tempfile.mkdtemp()) / "ur5e_dh.json"
    subprocess.run(poe2dh + [str(ROOT / "robots" / "ur5e.urdf"), "--format", "json", "-o", str(table)], check=True)
    rows = [("URDF", ROOT / "robots" / "ur5e.urdf", "import yourdfpy, numpy", TARGET)]
    try:
        import mujoco  # noqa: F401
        rows.append(("MJCF", ROOT / "tests" / "data" / "mjcf" / "ur5e.xml", "import mujoco, numpy", None))
    except ImportError:
        pass
    rows.append(("D-H table", table, "import numpy", None))
    missed = False
    print(f"cold start, median of {args.repeat} paired runs (CPU = user + system time of the process)")
    for label, path, yard, target in rows:
        r = pair(poe2dh + [str(path), "-o", str(out), "--force"], [sys.executable, "-c", yard], args.repeat)
        verdict = "" if target is None else f"  target <= {target}: {'OK' if r['cpu'] <= target else 'MISSED'}"
        missed |= target is not None and r["cpu"] > target
        print(f"  {label:<10} convert / python -c {yard!r:<26} CPU {r['cpu']:.2f} (min {r['cpu_min']:.2f}, max "
              f"{r['cpu_max']:.2f}), wall {r['wall']:.2f}; yardstick {r['yardstick_cpu_s'] * 1e3:.0f} ms CPU{verdict}")
    return 1 if missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
