#!/usr/bin/env python
"""Conversion cost against Pinocchio FK, and start-up cost by component (run on demand, not collected by pytest).

    python tests/benchmarks/bench_speed.py [--repeat K]

1. ``poe2dh.convert(model, warn=False)`` on random R/P/H chains of n = 6, 100
   and 1000 joints (bench_core's chains), against ``pin.forwardKinematics`` on
   the Pinocchio model of the same chain (``verify.pinocchio_from_poe``), both
   timed in this process, best of K (at n = 1000 the yardstick is 10 FK calls
   of the 100-joint chain: Pinocchio's Data for 1000 joints takes gigabytes).  Reported: time per joint, the conversion
   in FK calls (targets: <= 300 at n = 6), and t(1000) / t(100) (target < 12).
2. ``python -X importtime -c "import poe2dh.cli"`` in a subprocess: the
   cumulative import time of each top-level module, poe2dh's own share, and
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


def bench_convert(repeat: int, rng) -> list[dict]:
    import pinocchio as pin

    rows = []
    for n in (6, 100, 1000):
        model = random_chain(n, rng)
        tc = best_of(lambda: poe2dh.convert(model, warn=False), repeat, 0.05)["best"]
        if n <= 100:
            pm, _ = pinocchio_from_poe(model)
            data, q = pm.createData(), pin.neutral(pm)
            tp = best_of(lambda: pin.forwardKinematics(pm, data, q), repeat, 0.05)["best"]
            fk_n = n
        else:  # a 1000-joint pin.Data takes gigabytes (n x n blocks): FK of the 100-joint chain, x n/100
            tp = rows[-1]["pin_fk_s"] * n / fk_n
        rows.append({"n": n, "convert_s": tc, "per_joint_s": tc / n, "pin_fk_s": tp, "fk_calls": tc / tp,
                     "fk_extrapolated": n > 100})
    return rows


def importtime() -> tuple[dict, float]:
    """{top-level module: cumulative import s} of ``import poe2dh.cli``, and poe2dh's own (self) time."""
    err = subprocess.run([sys.executable, "-X", "importtime", "-c", "import poe2dh.cli"], capture_output=True,
                         text=True, env=os.environ, check=True).stderr
    top, own = {}, 0.0
    for line in err.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        self_us, cum_us, name = line[len("import time:"):].split("|")
        name = name[1:].rstrip()  # importtime indents a nested import by two spaces per level
        if name.strip().startswith("poe2dh"):
            own += int(self_us) / 1e6
        if not name.startswith(" "):  # depth 0: a module imported directly by the statement's closure
            top[name] = top.get(name, 0.0) + int(cum_us) / 1e6
    return top, own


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
    top, own = importtime()
    total = sum(top.values())
    print("\n2. python -X importtime -c 'import poe2dh.cli': cumulative time per top-level import")
    for k, v in sorted(top.items(), key=lambda kv: -kv[1])[:8]:
        print(f"   {k:<24} {v * 1e3:8.1f} ms  {100 * v / total:5.1f}%")
    print(f"   poe2dh's own modules (self time): {own * 1e3:.1f} ms of {total * 1e3:.1f} ms")
    pt = process_time(args.repeat)
    base = pt["python -c pass"]
    for k, v in pt.items():
        print(f"   {k:<24} {v * 1e3:8.1f} ms  ({v / base:.1f}x the bare interpreter; median of {args.repeat})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
