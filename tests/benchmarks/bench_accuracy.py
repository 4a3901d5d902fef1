#!/usr/bin/env python
"""Max FK error of convert()'s D-H tables against Pinocchio, to compare builds (run on demand).

    python tests/benchmarks/bench_accuracy.py

* zoo: every chain of every example-robot-data URDF (test_zoo's chains), 50
  configurations within the joint limits each; oracle: Pinocchio's own parse
  of the URDF.  Near-parallel chains are within their documented bound, not
  1e-13 (the zoo test checks the bound); the maximum here is theirs.
* random: 300 random R/P/H chains of 1-12 joints (bench_core's generator),
  20 configurations in [-pi, pi] each; oracle: Pinocchio's model built from the
  POE twists.
Position errors relative to the chain's length scale (reach), rotations in rad.
"""

from __future__ import annotations

import sys
import warnings
import zlib
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE)]

import test_zoo as tz  # noqa: E402
from bench_core import random_chain  # noqa: E402

from poe2dh.checks.verify import _oracle_from_poe, fk_errors  # noqa: E402
from poe2dh.core.dh import fk as dh_fk  # noqa: E402
from poe2dh.core.poe import length_scale  # noqa: E402
from poe2dh.io import convert, load  # noqa: E402


def main() -> int:
    erd = tz.erd_robots_dir()
    wp = wr = 0.0
    for rel, tip, names in tz.CHAINS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            src = load(str(erd / rel), tip=tip)
            conv = convert(src, warn=False)
        ch = src.chain
        rng = np.random.default_rng(zlib.crc32(f"{rel}:{tip}".encode()))
        Q = ch.lower + (ch.upper - ch.lower) * rng.random((50, ch.model.n))
        ep, er = tz._err(dh_fk(conv.dh, Q), tz._source_pin(rel, ch.urdf_text)(ch.base_link, tip, names, Q))
        wp, wr = max(wp, ep / length_scale(ch.model)), max(wr, er)
    print(f"zoo: {len(tz.CHAINS)} chains, max position error {wp:.3g} x reach, max rotation error {wr:.3g} rad")
    rng = np.random.default_rng(7)
    wp = wr = 0.0
    for _ in range(300):
        n = int(rng.integers(1, 13))
        m = random_chain(n, rng)
        Q = rng.uniform(-np.pi, np.pi, (20, n))
        e = fk_errors(dh_fk(convert(m, warn=False).dh, Q), _oracle_from_poe(m, Q), length_scale(m))
        wp, wr = max(wp, e.max_position_relative), max(wr, e.max_rotation)
    print(f"random: 300 chains of 1-12 joints, max position error {wp:.3g} x reach, max rotation error {wr:.3g} rad")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
