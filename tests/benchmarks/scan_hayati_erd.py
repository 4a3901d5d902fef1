"""Scan example-robot-data's URDF default chains: standard D-H vs the Hayati (parallel-safe) table.

Per robot: worst |d| of the standard D-H table and worst length (|x|, |y|, D-H |d|, |a|, tool d)
of the Hayati table, both relative to the length scale L, and the FK position error of
each (and of the POE model) vs Pinocchio's own parse of the URDF, relative to L.
Run: PYTHONPATH=src python tests/benchmarks/scan_hayati_erd.py
"""
import os, sys, warnings
sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))
import numpy as np
from conftest import erd_robots_dir
import poe2dh.io as inputs
from poe2dh.conversion import standard as conversion
from poe2dh.conversion.hayati import poe_to_hayati
from poe2dh.core import hayati
from poe2dh.core import dh, poe
from poe2dh.checks import verify
from poe2dh.core.joints import HELICAL
root = erd_robots_dir()
print("| robot (tip) | n | L | std D-H max abs(d)/L | Hayati max length/L | FK err D-H | FK err Hayati | FK err POE | Hayati steps | warnings | snapped |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for p in sorted(root.rglob("*.urdf")):
    rel = p.relative_to(root)
    try:
        TIPS = {"romeo_laas": "LWristYaw_link", "romeo": "LWristYawLink", "pr2": "l_wrist_roll_link", "talos_full": "wrist_left_ft_tool_link"}
        tip0 = next((v for k, v in TIPS.items() if p.name.startswith(k)), None)
        try:
            src = inputs.load(str(p), tip=tip0)
        except Exception as e:
            msg = str(e)
            if "pass --tip" not in msg:
                raise
            tip = msg.split("ending at ")[1].split(";")[0].split(", ")[0]
            src = inputs.load(str(p), tip=tip)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            conv = conversion.convert(src.model)
        nwarn = sum(issubclass(w.category, conversion.ConditioningWarning) for w in caught)
        t = poe_to_hayati(src.model)
    except Exception as e:
        print(f"{rel}: skipped: {type(e).__name__}: {str(e).replace(str(root), chr(46))[:200]}", flush=True)
        continue
    m = src.model
    L = poe.length_scale(m)
    Q = poe.sample_configurations(m, 300, np.random.default_rng(0), *src.limits)
    try:
        Tref = (verify._oracle_urdf(src.chain) if HELICAL not in m.types else verify._oracle_from_poe(m))(Q)
    except Exception as e:
        print(f"{rel}: oracle failed {e}", flush=True); continue
    e_dh = verify.fk_errors(dh.fk(conv.dh, Q), Tref, L)
    e_h = verify.fk_errors(hayati.fk(t, Q), Tref, L)
    e_poe = verify.fk_errors(poe.fk(m, Q), Tref, L)
    d_dh = max(np.abs(conv.dh.joints[:, [1, 3]]).max(), abs(conv.dh.base[1]), abs(conv.dh.base[3]), abs(conv.dh.tool[1]))
    d_dh_only = max(np.abs(conv.dh.joints[:, 1]).max(), abs(conv.dh.base[1]), abs(conv.dh.tool[1]))
    lens = [abs(t.tool[1])]
    for i in range(t.n + 1):
        k, pp = t.step(i)
        lens += [abs(pp[1]), abs(pp[3])] if k == "dh" else [abs(pp[0]), abs(pp[1])]
    nh = sum(k == "hayati" for k in t.kinds)
    snapped = sum(s.snapped and s.sine > 0 for s in conv.steps)
    r = (str(rel), m.n, L, d_dh_only / L, max(lens) / L, e_dh.max_position_relative, e_h.max_position_relative,
         e_poe.max_position_relative, e_dh.max_rotation, e_h.max_rotation, nh, nwarn, snapped, m.tip_link)
    print("| %s | %d | %.4g | %.3g | %.3g | %.2g | %.2g | %.2g | %d/%d | %d | %d |" % (str(rel).split("/")[-1] + " (" + m.tip_link + ")", m.n, L, d_dh_only / L, max(lens) / L, e_dh.max_position_relative, e_h.max_position_relative, e_poe.max_position_relative, nh, m.n + 1, nwarn, snapped), flush=True)
