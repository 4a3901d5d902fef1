#!/usr/bin/env python
"""Benchmarks of poe2dh's core: batched FK against Pinocchio, and conversion time vs chain length.

Run on demand (pytest does not collect this file: its name is not test_*.py)::

    python tests/benchmarks/bench_core.py                 # table on stdout
    python tests/benchmarks/bench_core.py --json out.json # and the figures as JSON
    python tests/benchmarks/bench_core.py --profile       # and where the time goes in dh.fk / poe.fk

1. Batched FK.  For UR5e (6 R joints) and Panda (7 R joints), from the bundled
   URDFs via ``poe2dh.formats.urdf.reader.load_chain``: N random configurations (uniform within
   the joint limits) as Q (N, n); best-of-k wall time of ``poe2dh.core.dh.fk(dh, Q)``
   (dh from ``poe2dh.convert``) and ``poe2dh.core.poe.fk(model, Q)``.  The reference
   is Pinocchio (model from ``pinocchio.buildModelFromUrdf``, same file):
   ``forwardKinematics(model, data, q)`` + ``updateFramePlacement(model, data,
   tip_frame)`` in a Python loop over the first ``--n-pin`` of the same
   configurations, best-of-k, scaled per configuration.  ratio =
   pinocchio_per_config / ours_per_config (> 1: poe2dh is faster).  A second
   ratio also charges Pinocchio for copying each pose out
   (``out[k] = data.oMf[fid].homogeneous``), since our call returns all N poses.
   The timed outputs are checked against Pinocchio (max position and rotation
   error) on the first ``--n-check`` configurations; the run fails if they
   exceed 1e-9 x reach, so the timings are of a correct computation.
2. Conversion.  ``poe2dh.convert(model, warn=False)`` for random chains of
   n = 6, 100, 1000 joints (R/P/H with equal odds, unit directions, axis points
   uniform in [-1, 1]^3, pitches in +-[0.01, 0.2] per rad, scale 1, random tool
   pose), best-of-k, time per joint and t(1000)/t(100) (10 for linear time).

Timings are time.perf_counter wall time, single thread, in this process; small
calls are repeated in an inner loop so one repeat lasts at least --min-time s.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import platform
import pstats
import sys
import time
from pathlib import Path

import numpy as np

import poe2dh
from poe2dh.core import dh as dh_mod
from poe2dh.core import poe as poe_mod
from poe2dh.core.poe import POEModel
from poe2dh.formats.urdf.reader import load_chain
from poe2dh.checks.verify import fk_errors

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ROOT / "robots"
FK_ROBOTS = (("UR5e", "ur5e.urdf"), ("Panda", "panda.urdf"))
CONVERT_SIZES = (6, 100, 1000)
CHECK_TOLERANCE = 1e-9  # x reach (position) and rad (rotation), as `poe2dh verify`'s default


# ---------------------------------------------------------------------------------------------- timing


def best_of(fn, repeat: int, min_time: float = 0.0, clock=time.perf_counter) -> dict:
    """Best-of-``repeat`` seconds per call of fn(); each repeat runs fn ``number`` times, >= min_time s.

    ``clock``: wall time by default; ``time.process_time`` counts only this
    process's CPU time, so a loaded machine's preemptions do not count.
    """
    fn()  # warm-up (first-touch allocations, imports, caches)
    number = 1
    if min_time > 0:
        while True:
            t0 = clock()
            for _ in range(number):
                fn()
            dt = clock() - t0
            if dt >= min_time:
                break
            number = max(number * 2, int(number * 1.2 * min_time / max(dt, 1e-9)))
    times = []
    for _ in range(repeat):
        t0 = clock()
        for _ in range(number):
            fn()
        times.append((clock() - t0) / number)
    return {"best": min(times), "median": float(np.median(times)), "repeat": repeat, "number": number,
            "all": times}


# ---------------------------------------------------------------------------------------------- FK


def pinocchio_setup(chain):
    """(pin model, data, tip frame id, base frame id, (idx_q, nq) per joint of ours) from Pinocchio's own URDF parse."""
    import pinocchio as pin

    pm = pin.buildModelFromUrdf(str(chain.path))
    data = pm.createData()
    fid = pm.getFrameId(chain.tip_link)
    fb = pm.getFrameId(chain.base_link)
    slots = []
    for name in chain.model.names:
        jm = pm.joints[pm.getJointId(name)]
        slots.append((jm.idx_q, jm.nq))
    return pm, data, fid, fb, slots


def to_pinocchio_q(pm, slots, Q: np.ndarray) -> list:
    """Our (N, n) configurations -> list of Pinocchio q vectors (nq,) (continuous joints as cos, sin)."""
    import pinocchio as pin

    Qp = np.tile(pin.neutral(pm), (Q.shape[0], 1))
    for j, (iq, nq) in enumerate(slots):
        if nq == 2:
            Qp[:, iq], Qp[:, iq + 1] = np.cos(Q[:, j]), np.sin(Q[:, j])
        else:
            Qp[:, iq] = Q[:, j]
    return [np.ascontiguousarray(q) for q in Qp]


def pinocchio_loop(pm, data, fid, qs) -> None:
    import pinocchio as pin

    fk, upd = pin.forwardKinematics, pin.updateFramePlacement
    for q in qs:
        fk(pm, data, q)
        upd(pm, data, fid)


def pinocchio_loop_copy(pm, data, fid, qs, out) -> None:
    import pinocchio as pin

    fk, upd = pin.forwardKinematics, pin.updateFramePlacement
    oMf = data.oMf
    for k, q in enumerate(qs):
        fk(pm, data, q)
        upd(pm, data, fid)
        out[k] = oMf[fid].homogeneous


def pinocchio_reference(pm, data, fid, fb, qs) -> np.ndarray:
    """Tip pose relative to the base link, (len(qs), 4, 4) (untimed, for the correctness check)."""
    import pinocchio as pin

    out = np.empty((len(qs), 4, 4))
    for k, q in enumerate(qs):
        pin.forwardKinematics(pm, data, q)
        pin.updateFramePlacement(pm, data, fid)
        pin.updateFramePlacement(pm, data, fb)
        out[k] = data.oMf[fb].actInv(data.oMf[fid]).homogeneous
    return out


def bench_fk(label: str, filename: str, args, rng) -> dict:
    chain = load_chain(str(ROBOTS / filename))
    model = chain.model
    dh = poe2dh.poe_to_dh(model, warn=False)
    n = model.n
    N, Np, Nc = args.n_fk, min(args.n_pin, args.n_fk), min(args.n_check, args.n_fk, args.n_pin)
    Q = chain.lower + (chain.upper - chain.lower) * rng.random((N, n))

    out = {"robot": label, "urdf": f"robots/{filename}", "joints": n, "types": "".join(model.types),
           "base_link": chain.base_link, "tip_link": chain.tip_link, "N": N}

    # ours, batched
    res = {}
    for name, fn in (("dh.fk", lambda: dh_mod.fk(dh, Q)), ("poe.fk", lambda: poe_mod.fk(model, Q))):
        t = best_of(fn, args.repeat)
        res[name] = {"total_s": t["best"], "per_config_s": t["best"] / N, "median_total_s": t["median"],
                     "repeat": t["repeat"]}

    # Pinocchio, Python loop over the first Np of the same configurations
    pm, data, fid, fb, slots = pinocchio_setup(chain)
    qs = to_pinocchio_q(pm, slots, Q[:Np])
    t = best_of(lambda: pinocchio_loop(pm, data, fid, qs), args.repeat)
    buf = np.empty((Np, 4, 4))
    tc = best_of(lambda: pinocchio_loop_copy(pm, data, fid, qs, buf), args.repeat)
    pin_pc, pin_copy_pc = t["best"] / Np, tc["best"] / Np
    out["pinocchio"] = {"configs": Np, "total_s": t["best"], "per_config_s": pin_pc, "repeat": t["repeat"],
                        "with_copy_total_s": tc["best"], "with_copy_per_config_s": pin_copy_pc}
    for name, r in res.items():
        r["ratio"] = pin_pc / r["per_config_s"]
        r["ratio_vs_pin_with_copy"] = pin_copy_pc / r["per_config_s"]

    # correctness of what was timed (the same N-batch calls), on the first Nc configurations
    T_ref = pinocchio_reference(pm, data, fid, fb, qs[:Nc])
    reach = poe_mod.length_scale(model)
    for name, T in (("dh.fk", dh_mod.fk(dh, Q)[:Nc]), ("poe.fk", poe_mod.fk(model, Q)[:Nc])):
        e = fk_errors(T, T_ref, reach)
        res[name]["check"] = {"configs": Nc, "max_position_m": e.max_position,
                              "max_position_rel_reach": e.max_position_relative,
                              "max_rotation_rad": e.max_rotation,
                              "ok": bool(e.max_position_relative <= CHECK_TOLERANCE
                                         and e.max_rotation <= CHECK_TOLERANCE)}
    out["reach_m"] = reach
    out["ours"] = res
    return out


# ---------------------------------------------------------------------------------------------- conversion


def random_rotation(rng) -> np.ndarray:
    A, R = np.linalg.qr(rng.normal(size=(3, 3)))
    A = A * np.sign(np.diag(R))
    if np.linalg.det(A) < 0:
        A[:, 0] = -A[:, 0]
    return A


def random_chain(n: int, rng) -> POEModel:
    """Random base-form POE chain: R/P/H, unit directions, axis points in [-1, 1]^3, scale 1."""
    types = tuple(rng.choice(["R", "P", "H"], size=n))
    tw = np.empty((n, 6))
    for i, t in enumerate(types):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        if t == "P":
            tw[i] = np.concatenate([np.zeros(3), u])
            continue
        r = rng.uniform(-1.0, 1.0, 3)
        v = np.cross(r, u)  # -w x r: the twist of a rotation about the line through r
        if t == "H":
            v = v + rng.choice([-1.0, 1.0]) * rng.uniform(0.01, 0.2) * u
        tw[i] = np.concatenate([u, v])
    M = np.eye(4)
    M[:3, :3] = random_rotation(rng)
    M[:3, 3] = rng.uniform(-1.0, 1.0, 3)
    return POEModel(tw, M, types, robot=f"random{n}")


def bench_convert(args, rng) -> dict:
    rows = []
    for n in CONVERT_SIZES:
        model = random_chain(n, rng)
        t = best_of(lambda: poe2dh.convert(model, warn=False), args.repeat, args.min_time)
        rows.append({"n": n, "types": {k: model.types.count(k) for k in "RPH"}, "total_s": t["best"],
                     "per_joint_s": t["best"] / n, "median_total_s": t["median"], "repeat": t["repeat"],
                     "number": t["number"]})
    by_n = {r["n"]: r["total_s"] for r in rows}
    return {"rows": rows, "ratio_1000_over_100": by_n[1000] / by_n[100],
            "ratio_100_over_6": by_n[100] / by_n[6]}


# ---------------------------------------------------------------------------------------------- profile


def profile_fk(args, rng, top: int = 12) -> dict:
    """cProfile of one dh.fk and one poe.fk call (UR5e, N = --n-fk): tottime per function.

    numpy ufuncs (np.cos, +, *) are not profiled as calls: their time is in
    the tottime of the Python function that runs them (e.g. np.cos(theta) in
    dh.fk itself, the arithmetic in _soa.mul_dh).
    """
    chain = load_chain(str(ROBOTS / "ur5e.urdf"))
    model = chain.model
    dh = poe2dh.poe_to_dh(model, warn=False)
    Q = chain.lower + (chain.upper - chain.lower) * rng.random((args.n_fk, model.n))
    result = {}
    for name, fn in (("dh.fk", lambda: dh_mod.fk(dh, Q)), ("poe.fk", lambda: poe_mod.fk(model, Q))):
        fn()
        best = None
        for _ in range(3):  # keep the fastest of 3 profiled runs
            pr = cProfile.Profile()
            pr.enable()
            fn()
            pr.disable()
            st = pstats.Stats(pr)
            if best is None or st.total_tt < best.total_tt:
                best = st
        rows = []
        for (file, line, func), (cc, nc, tt, ct, _) in best.stats.items():
            where = f"{Path(file).name}:{line}({func})" if line else func
            rows.append({"function": where, "ncalls": nc, "tottime_s": tt, "cumtime_s": ct})
        rows.sort(key=lambda r: -r["tottime_s"])
        result[name] = {"total_s": best.total_tt, "functions": rows[:top]}
    return result


# ---------------------------------------------------------------------------------------------- output


def fmt_t(s: float) -> str:
    if s >= 1:
        return f"{s:.3f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.2f} ms"
    if s >= 1e-6:
        return f"{s * 1e6:.2f} us"
    return f"{s * 1e9:.1f} ns"


def environment() -> dict:
    import pinocchio as pin

    return {"python": sys.version.split()[0], "numpy": np.__version__, "pinocchio": pin.__version__,
            "poe2dh": poe2dh.__version__, "platform": platform.platform(), "machine": platform.machine(),
            "processor": _cpu_name(), "cpus": os.cpu_count(),
            "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
            "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS"),
            "loadavg_at_start": _loadavg(), "git": _git(), "time": time.strftime("%Y-%m-%dT%H:%M:%S%z")}


def _loadavg():
    try:
        return list(os.getloadavg())
    except OSError:
        return None


def _git() -> dict | None:
    """Commit and whether src/ has uncommitted changes (read-only git commands), or None outside a checkout."""
    import subprocess

    try:
        run = lambda *a: subprocess.run(["git", "-C", str(ROOT), *a], capture_output=True, text=True,  # noqa: E731
                                        timeout=10, check=True).stdout.strip()
        return {"commit": run("rev-parse", "HEAD"), "src_modified": bool(run("status", "--porcelain", "--", "src"))}
    except (OSError, subprocess.SubprocessError):
        return None


def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def print_report(res: dict, file=sys.stdout) -> None:
    env, a = res["environment"], res["settings"]
    p = lambda *x: print(*x, file=file)  # noqa: E731
    p(f"poe2dh {env['poe2dh']} benchmarks: Python {env['python']}, numpy {env['numpy']}, "
      f"Pinocchio {env['pinocchio']}")
    p(f"{env['processor']} ({env['cpus']} CPUs), {env['platform']}; "
      f"OPENBLAS_CORETYPE={env['OPENBLAS_CORETYPE']}")
    g = env["git"]
    gs = f"; git {g['commit'][:10]}{' + uncommitted src changes' if g['src_modified'] else ''}" if g else ""
    la = env["loadavg_at_start"]
    p(f"best of {a['repeat']} repeats (time.perf_counter); seed {a['seed']}{gs}"
      + (f"; load average {la[0]:.2f}" if la else ""))
    p("")
    p(f"1. Batched FK, N = {a['n_fk']} random configurations in the joint limits; Pinocchio: "
      f"forwardKinematics + updateFramePlacement(tip) in a Python loop over {a['n_pin']} of them")
    p("   ratio = Pinocchio per config / ours per config (> 1: poe2dh faster); "
      "'+copy': Pinocchio loop also copies each pose out")
    hdr = (f"   {'robot':<7}{'n':>3}  {'method':<28}{'total':>11}{'per config':>13}{'ratio':>8}"
           f"{'+copy':>8}  {'max pos err':>12}{'max rot err':>12}")
    p(hdr)
    p("   " + "-" * (len(hdr) - 3))
    for r in res["fk"]:
        pin_r = r["pinocchio"]
        p(f"   {r['robot']:<7}{r['joints']:>3}  {'pinocchio loop (' + str(pin_r['configs']) + ')':<28}"
          f"{fmt_t(pin_r['total_s']):>11}{fmt_t(pin_r['per_config_s']):>13}{'1':>8}{'':>8}  (reference)")
        p(f"   {'':<7}{'':>3}  {'pinocchio loop + copy':<28}{fmt_t(pin_r['with_copy_total_s']):>11}"
          f"{fmt_t(pin_r['with_copy_per_config_s']):>13}{'':>8}{'1':>8}  (reference for +copy)")
        for name, o in r["ours"].items():
            c = o["check"]
            p(f"   {'':<7}{'':>3}  {'poe2dh.' + name + ' (N=' + str(r['N']) + ')':<28}{fmt_t(o['total_s']):>11}"
              f"{fmt_t(o['per_config_s']):>13}{o['ratio']:>8.2f}{o['ratio_vs_pin_with_copy']:>8.2f}  "
              f"{c['max_position_m']:>10.2g} m{c['max_rotation_rad']:>8.2g} rad"
              f"{'' if c['ok'] else '  FAILED'}")
    p(f"   errors: vs Pinocchio's own URDF parse on the first {a['n_check']} timed outputs; "
      f"tolerance {CHECK_TOLERANCE:g} x reach / rad")
    p("")
    cv = res["convert"]
    p("2. Conversion poe2dh.convert(model, warn=False), random R/P/H chains (scale 1)")
    hdr = f"   {'n':>6}  {'R/P/H':<14}{'total':>11}{'per joint':>12}{'calls/repeat':>14}"
    p(hdr)
    p("   " + "-" * (len(hdr) - 3))
    for r in cv["rows"]:
        ty = "/".join(str(r["types"][k]) for k in "RPH")
        p(f"   {r['n']:>6}  {ty:<14}{fmt_t(r['total_s']):>11}{fmt_t(r['per_joint_s']):>12}{r['number']:>14}")
    p(f"   t(1000)/t(100) = {cv['ratio_1000_over_100']:.2f} (10 for linear time); "
      f"t(100)/t(6) = {cv['ratio_100_over_6']:.2f}")
    if "profile" in res:
        p("")
        p(f"3. Where the time goes: cProfile of one call, UR5e, N = {a['n_fk']} "
          "(ufunc time is in the calling function's tottime)")
        for name, pr in res["profile"].items():
            p(f"   {name}: {fmt_t(pr['total_s'])} profiled")
            p(f"     {'tottime':>10} {'share':>6} {'ncalls':>7}  function")
            for f in pr["functions"]:
                p(f"     {fmt_t(f['tottime_s']):>10} {100 * f['tottime_s'] / pr['total_s']:>5.1f}% "
                  f"{f['ncalls']:>7}  {f['function']}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", metavar="FILE", help="also write the figures as JSON to FILE")
    ap.add_argument("--n-fk", type=int, default=100_000, help="configurations per batched FK call (100000)")
    ap.add_argument("--n-pin", type=int, default=20_000, help="configurations in Pinocchio's loop (20000)")
    ap.add_argument("--n-check", type=int, default=2_000, help="configurations checked vs Pinocchio (2000)")
    ap.add_argument("--repeat", type=int, default=5, help="best-of repeats (5)")
    ap.add_argument("--min-time", type=float, default=0.05,
                    help="minimum seconds per repeat for small conversion calls (0.05)")
    ap.add_argument("--seed", type=int, default=20240601)
    ap.add_argument("--profile", action="store_true", help="also profile dh.fk / poe.fk (cProfile)")
    args = ap.parse_args(argv)
    if min(args.n_fk, args.n_pin, args.n_check, args.repeat) < 1:
        ap.error("--n-fk, --n-pin, --n-check and --repeat must be positive")

    rng = np.random.default_rng(args.seed)
    res = {"environment": environment(),
           "settings": {"n_fk": args.n_fk, "n_pin": min(args.n_pin, args.n_fk),
                        "n_check": min(args.n_check, args.n_fk, args.n_pin), "repeat": args.repeat,
                        "min_time": args.min_time, "seed": args.seed}}
    res["fk"] = [bench_fk(label, fn, args, rng) for label, fn in FK_ROBOTS]
    res["convert"] = bench_convert(args, rng)
    if args.profile:
        res["profile"] = profile_fk(args, rng)
    print_report(res)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=2)
            f.write("\n")
    ok = all(o["check"]["ok"] for r in res["fk"] for o in r["ours"].values())
    if not ok:
        print("FK check FAILED: the timed results disagree with Pinocchio", file=sys.stderr)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
