#!/usr/bin/env python
"""Benchmark of POE calibration: analytic identification Jacobian vs finite differences.

Run on demand (pytest does not collect this file: its name is not test_*.py)::

    python tests/benchmarks/bench_calibration.py                  # table on stdout
    python tests/benchmarks/bench_calibration.py --json out.json  # and the figures as JSON

The problem: the 7-joint Panda (``robots/panda.urdf``, metres) as the nominal
model; the truth is the nominal moved by a random chart step of size SIGMA
(``poe2dh.calibration.measurements.perturb``: SIGMA rad for angles, SIGMA x length scale for
lengths, SIGMA for scales), for SIGMA = 1e-3 and 1e-2; 200 poses uniform within
the joint limits, measured with noise 1e-5 x length scale per axis (about
10 um; rotation noise 1e-5 rad).  ``poe2dh.calibration.fit.calibrate`` is timed
end to end (rank check, least squares, covariance, D-H conversion and its
diagnostics) and, separately, the least-squares loop alone, best and median of
``--repeat`` runs, with

* ``analytic``: the Jacobian of ``poe2dh.calibration.jacobians.poe_fk_jacobian``;
* ``finite-difference``: forward differences of the same residual
  (``jacobian="finite-difference"``, step sqrt(eps) (1 + |z|) in the
  unit-free coordinates), one residual evaluation per parameter per iteration.

Both are scipy's MINPACK Levenberg-Marquardt with the same tolerances, so
iterations (Jacobian evaluations) compare directly.  Each run is checked:
converged, and the calibrated model's FK within 2 x noise of the truth on 200
held-out configurations (the exit status is 1 otherwise).  The goal is
end-to-end analytic time <= 1 s.

Timings are time.perf_counter wall time in this process, after a warm-up run
(scipy's import is not counted).  OpenBLAS threads matter: on a busy machine a
threaded 1200 x 41 SVD can take hundreds of times longer than a single-threaded
one; the header shows OPENBLAS_NUM_THREADS, and OPENBLAS_NUM_THREADS=1 is the
setting to compare runs with.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from poe2dh.core import lie, poe
from poe2dh.calibration.fit import calibrate
from poe2dh.calibration.measurements import perturb, simulate
from poe2dh.core.poe import sample_configurations
from poe2dh.formats.urdf.reader import load_chain

ROOT = Path(__file__).resolve().parents[2]
ROBOT = ROOT / "robots" / "panda.urdf"
SIGMAS = (1e-3, 1e-2)
GOAL_SECONDS = 1.0


def problem(sigma: float, samples: int, seed: int):
    """(nominal, truth, measurements, held-out configurations, noise) for one perturbation size."""
    chain = load_chain(str(ROBOT))
    g = np.random.default_rng(seed)
    truth = perturb(chain.model, sigma, g)
    L = poe.length_scale(chain.model)
    noise = 1e-5 * L
    q = sample_configurations(chain.model, samples, g, chain.lower, chain.upper)
    meas = simulate(truth, q, noise, rotation_noise=1e-5, rng=g)
    held = sample_configurations(chain.model, 200, g, chain.lower, chain.upper)
    return chain.model, truth, meas, held, noise


def run(nominal, truth, meas, held, noise, jacobian: str, repeat: int) -> dict:
    calibrate(nominal, meas, jacobian=jacobian)  # warm-up: imports, caches
    total, loop = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        cal = calibrate(nominal, meas, jacobian=jacobian)
        total.append(time.perf_counter() - t0)
        loop.append(cal.seconds)
    Ta, Tt = poe.fk(cal.actual, held), poe.fk(truth, held)
    dp = np.linalg.norm(Ta[:, :3, 3] - Tt[:, :3, 3], axis=1)
    dr = np.linalg.norm(lie.log3(np.swapaxes(Tt[:, :3, :3], 1, 2) @ Ta[:, :3, :3]), axis=1)
    ok = cal.converged and dp.max() <= 2 * noise
    return {"jacobian": jacobian, "total_best": min(total), "total_median": statistics.median(total),
            "lsq_best": min(loop), "lsq_median": statistics.median(loop), "iterations": cal.iterations,
            "evaluations": cal.evaluations, "converged": cal.converged, "message": cal.message,
            "parameters": len(cal.names) - len(cal.held), "residual_before": cal.before.position_rms,
            "residual_after": cal.after.position_rms, "heldout_max_position": float(dp.max()),
            "heldout_max_rotation": float(dr.max()), "noise": noise, "ok": bool(ok)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="also write the figures to this file")
    args = ap.parse_args(argv)

    import scipy

    header = {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
              "cpu": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
              "loadavg": os.getloadavg() if hasattr(os, "getloadavg") else None,
              "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS", "(unset)"),
              "robot": ROBOT.name, "samples": args.samples, "repeat": args.repeat, "seed": args.seed}
    print("# " + ", ".join(f"{k} {v}" for k, v in header.items()))
    print(f"{'sigma':>7} {'jacobian':<18}{'total best':>11}{'median':>9}{'lsq best':>10}{'iter':>6}{'evals':>7}"
          f"{'resid before':>14}{'resid after':>13}{'held-out max':>14}  ok")
    results, good = [], True
    for sigma in SIGMAS:
        prob = problem(sigma, args.samples, args.seed)
        rows = [run(*prob, jacobian=j, repeat=args.repeat) for j in ("analytic", "finite-difference")]
        for r in rows:
            r["sigma"] = sigma
            good &= r["ok"]
            print(f"{sigma:>7g} {r['jacobian']:<18}{r['total_best']:>10.3f}s{r['total_median']:>8.3f}s"
                  f"{r['lsq_best']:>9.3f}s{r['iterations']:>6}{r['evaluations']:>7}"
                  f"{r['residual_before']:>12.3g} m{r['residual_after']:>11.3g} m"
                  f"{r['heldout_max_position']:>12.3g} m  {'yes' if r['ok'] else 'NO'}")
        a, f = rows
        print(f"{'':>7} finite-difference / analytic: total {f['total_best'] / a['total_best']:.1f}x, "
              f"least squares {f['lsq_best'] / a['lsq_best']:.1f}x; goal (analytic total <= {GOAL_SECONDS:g} s): "
              f"{'met' if a['total_best'] <= GOAL_SECONDS else 'MISSED'}")
        results += rows
    if args.json:
        Path(args.json).write_text(json.dumps({"header": header, "results": results}, indent=2) + "\n")
    return 0 if good else 1


if __name__ == "__main__":
    sys.exit(main())
