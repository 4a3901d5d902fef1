#!/usr/bin/env python
"""Conversion cost against Pinocchio FK, and start-up cost by component (run on demand, not collected by pytest).

    python tests/benchmarks/bench_speed.py [--repeat K]

1. ``poe2dh.convert(model, warn=False)`` on random R/P/H chains of n = 6, 100
   and 1000 joints (bench_core's chains), against ``pin.forwardKinematics`` on
   the Pinocchio model of the same chain (``verify.pinocchio_from_poe``), both
   timed in this process as CPU time (time.process_time), best of K (at n = 1000 the yardstick is 10 FK calls
   of the 100-joint chain: Pinocchio's Data for 1000 joints takes gigabytes).  Reported: time per joint, the conversion
   in FK calls (targets: <= 300 at n = 6), and t(1000) / t(100) (target < 12).
2. ``python -X importtime -c "import poe2dh.cli"`` in a subprocess: the
   cumulative import time of each module one level below poe2dh.cli (and below
   the poe2dh package), poe2dh's own (self) share, and
   the whole-process wall time of ``poe2dh convert robots/ur5e.urdf`` (median
   of K runs) against ``python -c pass`` measured alongside (the interpreter's
   own start-up).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_core import best_of, random_chain  # noqa: E402

import poe2dh  # noqa: E402
from poe2dh.checks.verify import pinocchio_from_poe

ROOT = Path(__file__).resolve().parents[2]


#: Both sides are single-threaded: CPU time of this process, so other load on the machine (preempting a
#: 50 ms repeat more often than a 1 ms one) does not skew the ratios.
CLOCK = time.process_time


def bench_convert(repeat: int, rng) -> list[dict]:
    import pinocchio as pin

    rows = []
    for n in (6, 100, 1000):
        model = random_chain(n, rng)
        tc = best_of(lambda: poe2dh.convert(model, warn=False), repeat, 0.05, CLOCK)["best"]
        if n <= 100:
            pm, _ = pinocchio_from_poe(model)
            data, q = pm.createData(), pin.neutral(pm)
            tp = best_of(lambda: pin.forwardKinematics(pm, data, q), repeat, 0.05, CLOCK)["best"]
            fk_n = n
        else:  # a 1000-joint pin.Data takes gigabytes (n x n blocks): FK of the 100-joint chain, x n/100
            tp = rows[-1]["pin_fk_s"] * n / fk_n
        rows.append({"n": n, "convert_s": tc, "per_joint_s": tc / n, "pin_fk_s": tp, "fk_calls": tc / tp,
                     "fk_extrapolated": n > 100})
    return rows


def importtime() -> tuple[list, float, float]:
    """``import poe2dh.cli`` by component: [(name, cumulative s, poe2dh's?)] one level below poe2dh.cli (and below
    the poe2dh package it pulls in first), poe2dh's own self time, and the statement's total."""
    err = subprocess.run([sys.executable, "-X", "importtime", "-c", "import poe2dh.cli"], capture_output=True,
                         text=True, env=os.environ, check=True).stderr
    rows, own = [], 0.0
    for line in err.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        self_us, cum_us, name = line[len("import time:"):].split("|")
        name = name[1:].rstrip()  # importtime indents a nested import by two spaces per level
        depth, mod = (len(name) - len(name.lstrip())) // 2, name.strip()
        if mod.startswith("poe2dh"):
            own += int(self_us) / 1e6
        rows.append((depth, mod, int(cum_us) / 1e6))
    # importtime lists a module after its imports: a module's parent is the first shallower row after it.
    total = next(c for d, m, c in rows if d == 0 and m == "poe2dh.cli")
    i_cli = max(i for i, (d, m, c) in enumerate(rows) if d == 0 and m == "poe2dh.cli")
    comps, i = [], i_cli - 1
    while i >= 0 and rows[i][0] >= 1:
        d, m, c = rows[i]
        parent = _parent(rows, i)
        if (d == 1 and m != "poe2dh") or (d == 2 and parent == "poe2dh"):
            comps.append((m, c))  # one level below poe2dh.cli (the poe2dh package being its first import)
        elif not m.startswith("poe2dh") and parent.startswith("poe2dh") and d > 2:
            comps.append((m + " (imported by " + parent + ")", c))  # a third-party package poe2dh pulls in
        i -= 1
    return comps, own, total


def _parent(rows, i) -> str:
    d = rows[i][0]
    return next((m for dd, m, _ in rows[i + 1:] if dd < d), "")


def process_time(repeat: int) -> dict:
    out = Path(tempfile.mkdtemp()) / "ur5e.json"
    cmds = {"python -c pass": [sys.executable, "-c", "pass"],
            "poe2dh convert ur5e": [sys.executable, "-c", "import sys; from poe2dh.cli import main; sys.exit(main())",
                                    "convert", str(ROOT / "robots" / "ur5e.urdf"), "-o", str(out), "--force"]}
    res = {k: [] for k in cmds}
    for _ in range(repeat):  # interleaved, so load changes hit both alike
        for k, c in cmds.items():
            t0 = time.perf_counter()
            subprocess.run(c, check=True, capture_output=True, env=os.environ)
            res[k].append(time.perf_counter() - t0)
    return {k: statistics.median(v) for k, v in res.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    rows = bench_convert(args.repeat, np.random.default_rng(20240601))
    print("1. convert vs pin.forwardKinematics of the same chain (best of %d)" % args.repeat)
    print(f"   {'n':>5} {'convert':>11} {'per joint':>11} {'pin FK':>9} {'= FK calls':>11}")
    for r in rows:
        print(f"   {r['n']:>5} {r['convert_s'] * 1e3:>8.3f} ms {r['per_joint_s'] * 1e6:>8.1f} us "
              f"{r['pin_fk_s'] * 1e6:>6.2f} us {r['fk_calls']:>11.0f}"
              + ("  (FK: 100-joint chain x 10)" if r["fk_extrapolated"] else ""))
    by = {r["n"]: r["convert_s"] for r in rows}
    print(f"   t(1000)/t(100) = {by[1000] / by[100]:.2f} (target < 12); n = 6 in {rows[0]['fk_calls']:.0f} FK calls "
          "(target <= 300)")
    comps, own, total = importtime()
    print("\n2. python -X importtime -c 'import poe2dh.cli': cumulative time of each import one level below it")
    for k, v in sorted(comps, key=lambda kv: -kv[1])[:10]:
        print(f"   {k:<28} {v * 1e3:8.1f} ms  {100 * v / total:5.1f}%")
    print(f"   poe2dh's own modules (self time): {own * 1e3:.1f} ms of {total * 1e3:.1f} ms for poe2dh.cli")
    pt = process_time(args.repeat)
    base = pt["python -c pass"]
    for k, v in pt.items():
        print(f"   {k:<24} {v * 1e3:8.1f} ms  ({v / base:.1f}x the bare interpreter; median of {args.repeat})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
