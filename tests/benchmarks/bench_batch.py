#!/usr/bin/env python
"""Batch throughput: robots per second for convert and convert --verify (run on demand, not collected by pytest).

    python tests/benchmarks/bench_batch.py [--count 100] [--repeat 3] [--json FILE]

The inputs are the bundled robots (robots/*.urdf) copied round-robin into a temporary folder
until there are --count of them (each copy named after its place, so no two share a stem).

1. In-process: ``cli.main(["convert", FOLDER, "-o", OUT, "--quiet"])`` once to warm up (imports,
   the first parse), then best of --repeat timed runs; the same with ``--verify`` (1000 samples
   per robot, Pinocchio's own parse of each URDF as the oracle).  Reported as robots/s and as the
   time per robot against the yardstick below.
2. End to end: ``python -m poe2dh convert FOLDER -o OUT --quiet`` in a fresh interpreter (median
   of --repeat), start-up included; the target is under 5 s for 100 URDFs.  Reported against a cold
   ``python -c "import numpy"`` measured alongside.

Yardsticks, both measured in this run: 1000 Pinocchio ``framesForwardKinematics`` calls on the
UR5e (in process); one cold ``python -c "import numpy"`` (a fresh interpreter).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "src"))

from poe2dh import cli  # noqa: E402


def make_fleet(folder: Path, count: int) -> list[Path]:
    robots = sorted((ROOT / "robots").glob("*.urdf"))
    out = []
    for i in range(count):
        src = robots[i % len(robots)]
        dst = folder / f"r{i:03d}_{src.name}"
        shutil.copy(src, dst)
        out.append(dst)
    return out


def run_main(argv) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main([str(a) for a in argv])
    if rc != 0:
        sys.exit(f"bench: {' '.join(map(str, argv))} exited {rc}: {err.getvalue()[:2000]}")
    return rc, out.getvalue()


def timed_batch(fleet: Path, work: Path, extra: list[str], repeat: int) -> float:
    best = float("inf")
    for k in range(repeat + 1):  # k = 0 warms up
        out = work / f"out{len(extra)}_{k}"
        t0 = time.perf_counter()
        run_main(["convert", fleet, "-o", out, "--quiet", *extra])
        dt = time.perf_counter() - t0
        if k:
            best = min(best, dt)
        shutil.rmtree(out)
    return best


def pinocchio_yardstick(calls: int, repeat: int) -> float:
    """Seconds for `calls` framesForwardKinematics calls on the UR5e (best of repeat)."""
    import numpy as np
    import pinocchio as pin

    pm = pin.buildModelFromUrdf(str(ROOT / "robots" / "ur5e.urdf"))
    data = pm.createData()
    qs = [pin.randomConfiguration(pm) for _ in range(calls)]
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for q in qs:
            pin.framesForwardKinematics(pm, data, q)
        best = min(best, time.perf_counter() - t0)
    np.asarray(data.oMf[-1].homogeneous)
    return best


def wall(cmd: list[str], env=None) -> float:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"bench: {' '.join(cmd)} exited {r.returncode}: {r.stderr[:2000]}")
    return dt


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--fk-calls", type=int, default=1000)
    ap.add_argument("--json", help="also write the figures as JSON")
    a = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        fleet, work = Path(tmp) / "fleet", Path(tmp) / "work"
        fleet.mkdir()
        work.mkdir()
        make_fleet(fleet, a.count)
        n = a.count
        fk = pinocchio_yardstick(a.fk_calls, a.repeat)
        t_conv = timed_batch(fleet, work, [], a.repeat)
        t_ver = timed_batch(fleet, work, ["--verify"], a.repeat)
        env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
        cold_np = statistics.median(wall([sys.executable, "-c", "import numpy"], env) for _ in range(a.repeat))
        e2e = []
        for k in range(a.repeat):
            e2e.append(wall([sys.executable, "-m", "poe2dh", "convert", str(fleet), "-o", str(work / f"e2e{k}"),
                             "--quiet"], env))
        t_e2e = statistics.median(e2e)

    fig = {
        "count": n, "fk_calls": a.fk_calls, "pin_fk_yardstick_s": fk, "cold_import_numpy_s": cold_np,
        "convert": {"s": t_conv, "robots_per_s": n / t_conv, "per_robot_in_fk_yardsticks": t_conv / n / fk},
        "convert_verify": {"s": t_ver, "robots_per_s": n / t_ver, "per_robot_in_fk_yardsticks": t_ver / n / fk},
        "end_to_end": {"s": t_e2e, "runs": e2e, "in_cold_numpy_imports": t_e2e / cold_np, "target_s": 5.0},
    }
    print(f"batch of {n} URDFs (robots/*.urdf round-robin), {sys.version.split()[0]}, "
          f"load {os.getloadavg()[0]:.2f}")
    print(f"yardsticks: {a.fk_calls} Pinocchio FK calls (UR5e) {fk * 1e3:.2f} ms; "
          f"cold 'python -c \"import numpy\"' {cold_np * 1e3:.0f} ms")
    print(f"{'run':<28}{'total':>10}{'robots/s':>11}{'per robot':>12}{'/ FK yardstick':>16}")
    for label, key in (("convert (in process)", "convert"), ("convert --verify (in proc.)", "convert_verify")):
        r = fig[key]
        print(f"{label:<28}{r['s']:>9.3f}s{r['robots_per_s']:>11.1f}{r['s'] / n * 1e3:>10.2f}ms"
              f"{r['per_robot_in_fk_yardsticks']:>16.2f}")
    e = fig["end_to_end"]
    verdict = "within" if e["s"] < e["target_s"] else "OVER"
    print(f"end to end 'python -m poe2dh convert FOLDER -o OUT' ({n} URDFs): {e['s']:.2f} s "
          f"(= {e['in_cold_numpy_imports']:.1f} cold numpy imports; {verdict} the {e['target_s']:g} s target)")
    if a.json:
        Path(a.json).write_text(json.dumps(fig, indent=2) + "\n")
    return 0 if e["s"] < e["target_s"] else 1


if __name__ == "__main__":
    sys.exit(main())
