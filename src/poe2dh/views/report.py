"""The calibration report as an interactive page: the verdict, residuals per pose, the actual table with
1-sigma bars, and the nominal and actual robots overlaid with joint sliders.

Built from a calibration result (poe2dh.calibration.fit.Calibration) and the measurements it was
fitted to, in the nominal model's length unit; both are read by their fields, since views do not
import the calibration layer.  Residuals per pose are recomputed here from the two POE models
(position: distance, rotation: angle of the rotation error); the 3D view is the robot page's
(:mod:`poe2dh.views.page`) with two chains, the actual robot drawn over the nominal one.
"""

from __future__ import annotations

import math

import numpy as np

from poe2dh.core import lie
from poe2dh.core.poe import fk, length_scale
from poe2dh.views.ops import CONVENTIONS
from poe2dh.views.page import FOOTER, VIEW_BODY, chain_data, page_html

__all__ = ['report_page', 'fit_verdict']


def fit_verdict(res) -> dict:
    """{'ok', 'headline', 'details'}: the fit's verdict, the result's own where it carries one (``verdict``),
    else from what every result has: convergence and the residuals before and after."""
    u = f" {res.actual.length_unit}" if res.actual.length_unit else ""
    b, a = res.before, res.after
    ratio = b.position_rms / a.position_rms if a.position_rms > 0 else math.inf
    state = "converged" if res.converged else "did NOT converge"
    fit = (f"the fit {state} after {res.iterations} iterations; position RMS {b.position_rms:.4g}{u} before, "
           f"{a.position_rms:.4g}{u} after" + (f" ({ratio:.3g} x smaller)" if math.isfinite(ratio) else ""))
    own = getattr(res, "verdict", None)
    if own is not None:  # calibration.verdict.Verdict: its headline, its rule and its likely causes
        head, *rest = own.lines()
        return {"ok": bool(own.ok), "headline": head, "details": [fit, *(line.strip() for line in rest)]}
    ok = bool(res.converged) and a.position_rms <= b.position_rms
    details = [f"noise estimate (weighted residual RMS per equation): {res.sigma:.4g}{u}", str(res.message)]
    if a.position_rms > b.position_rms:
        details.insert(0, "the actual model fits the measurements worse than the nominal one")
    return {"ok": ok, "headline": fit, "details": details}


def _finite(x):
    x = float(x)
    return x if math.isfinite(x) else None


def _pose_errors(model, meas, rotation: bool):
    """(position distance (N,), rotation angle (N,) or None) of a POE model at the measured poses."""
    T = fk(model, meas.q)
    dp = np.linalg.norm(meas.p - T[:, :3, 3], axis=1)
    if not rotation:
        return dp, None
    return dp, np.linalg.norm(lie.log3(meas.R @ np.swapaxes(T[:, :3, :3], 1, 2)), axis=1)


def _nominal_values(table, convention_rows) -> dict:
    """{'row.parameter': value} of a table, as the calibration names its parameters (scales and pitches too)."""
    out = {}
    for step in convention_rows["steps"]:
        for k, v in step["params"].items():
            out[f"{step['row']}.{k}"] = v
    for j in convention_rows["joints"]:
        out[f"{j['name']}.scale"] = j["scale"]
        out[f"{j['name']}.pitch"] = j["pitch"]
    return out


def _parameters(names, kinds, values, std, amplification, status, notes, nominal: dict) -> list[dict]:
    """One record per identified parameter; deviation from the nominal table's same-named value (angles wrapped)."""
    out = []
    for nm, k, v, s, amp, st in zip(names, kinds, values, std, amplification, status):
        dev = None
        if nm in nominal:
            d = float(v) - float(nominal[nm])
            if k == "angle":
                d = math.atan2(math.sin(d), math.cos(d))
            dev = _finite(d)
        out.append({"name": str(nm), "kind": str(k), "value": _finite(v), "std": _finite(s),
                    "amplification": _finite(amp), "status": str(st), "note": str(notes.get(nm, "")),
                    "deviation": dev})
    return out


def _tables(res, convention: str, limits):
    """(actual table, nominal table) of the result in a convention, with the nominal's joint limits."""
    from poe2dh.conversion.hayati import poe_to_hayati
    from poe2dh.conversion.standard import poe_conversion
    from poe2dh.core.dh import to_modified
    from poe2dh.formats.table import with_limits

    if convention == "hayati":
        actual = res.hayati if res.hayati is not None else poe_to_hayati(res.actual)
        nominal = poe_to_hayati(res.nominal)
    else:
        actual, nominal = res.dh, poe_conversion(res.nominal, warn=False).dh
        if convention == "modified":
            actual, nominal = to_modified(actual), to_modified(nominal)
    return with_limits(actual, limits), with_limits(nominal, limits)


def report_page(res, meas, convention: str = "standard", angles: str = "rad", limits: dict | None = None) -> str:
    """HTML text of the calibration report of ``res`` (a Calibration) on ``meas`` (the measurements, in the
    nominal model's length unit); ``convention`` of the drawn frames and table, ``angles`` 'rad' or 'deg'
    for the table, the sliders and the plots; ``limits`` {joint: (lower, upper)} for the sliders."""
    from poe2dh.conversion.standard import poe_conversion
    from poe2dh.errors import InputError

    if convention not in CONVENTIONS:
        raise InputError(f"unknown convention {convention!r} (expected {', '.join(CONVENTIONS)})")
    if angles not in ("rad", "deg"):
        raise InputError(f"unknown angle unit {angles!r} (expected rad or deg)")
    actual_t, nominal_t = _tables(res, convention, limits)
    robot = res.nominal.robot or "robot"
    actual = chain_data(actual_t, convention, "actual", "actual", convention[0].upper())
    nominal = chain_data(nominal_t, convention, "nominal", "nominal", "n")
    rotation = not res.position_only and getattr(meas, "R", None) is not None
    before_p, before_r = _pose_errors(res.nominal, meas, rotation)
    after_p, after_r = _pose_errors(res.actual, meas, rotation)
    unit = res.actual.length_unit

    def stats(r):
        return {"position_rms": _finite(r.position_rms), "position_max": _finite(r.position_max),
                "rotation_rms": None if r.rotation_rms is None else _finite(r.rotation_rms),
                "rotation_max": None if r.rotation_max is None else _finite(r.rotation_max)}

    nominal_dh = chain_data(poe_conversion(res.nominal, warn=False).dh, "standard", "nominal", "", "")
    params = _parameters(res.dh_names, res.dh_kinds, res.dh_values, res.dh_std, res.dh_amplification,
                         res.dh_status, res.dh_notes, _nominal_values(nominal_dh, nominal_dh))
    hayati = []
    hp = getattr(res, "hayati_params", None)
    if hp is not None:
        from poe2dh.conversion.hayati import poe_to_hayati

        nh = chain_data(poe_to_hayati(res.nominal), "hayati", "nominal", "", "")
        hayati = _parameters(hp.names, hp.kinds, hp.values, hp.std, hp.amplification, hp.status, hp.notes,
                             _nominal_values(nh, nh))
    held = list(getattr(res, "held", ()))
    notes = []
    if getattr(res, "holdout_count", 0):
        notes.append(f"{res.holdout_count} of the {len(meas.q)} measured poses were kept out of the fit; the "
                     "plots show every pose, the summary the fitted ones")
    if getattr(res, "unit_note", ""):
        notes.append(f"units: {res.unit_note}")
    if held:
        notes.append("held at nominal (not identifiable from these measurements): " + ", ".join(map(str, held)))
    notes += [f"conditioning: {c}" for c in getattr(res, "conditioning", [])]
    data = {
        "title": f"{robot}: calibration report",
        "subtitle": f"{res.samples} fitted poses of {len(meas.q)} measured; {convention} frames, actual over "
                    f"nominal (dashed); angles in {angles}" + (f", lengths in {unit}" if unit else ""),
        "angle_unit": angles, "length_unit": unit, "reach": float(length_scale(res.actual)),
        "q0": [0.0] * res.actual.n, "chains": [actual, nominal], "notes": notes, "warnings": [], "verify": None,
        "report": {
            "verdict": fit_verdict(res), "before": stats(res.before), "after": stats(res.after),
            "holdout": None if getattr(res, "holdout", None) is None else stats(res.holdout),
            "fitted": res.fitted_text() if hasattr(res, "fitted_text") else "",
            "residuals": {"before_position": before_p.tolist(), "after_position": after_p.tolist(),
                          "before_rotation": None if before_r is None else before_r.tolist(),
                          "after_rotation": None if after_r is None else after_r.tolist()},
            "parameters": params, "hayati": hayati, "iterations": res.iterations, "sigma": _finite(res.sigma),
            # the 1-sigma plot shows the table of the page's convention (the hayati one, or the D-H one)
            "plotted": "hayati" if convention == "hayati" and hayati else "dh",
        },
    }
    pose = ("<h2>Nominal tool pose</h2><pre id=\"tool-pose-nominal\"></pre>\n"
            "<p>actual - nominal tool position: <span id=\"tool-gap\"></span></p>\n")
    view = VIEW_BODY.format(extra_pose=pose).split("</header>", 1)[1]
    body = REPORT_HEAD + REPORT_BODY + "<h2 class=\"section\">Nominal and actual robot</h2>\n" + view + FOOTER
    return page_html(data["title"], data, body, scripts=("viewer.js", "report.js"))


REPORT_HEAD = """<header><h1 id="title"></h1><p id="subtitle"></p></header>
<div id="verdict" class="verdict"></div>
<section id="report-summary"></section>
"""


REPORT_BODY = """<section id="report">
<h2>Residuals per pose</h2>
<div class="plots"><div class="plot" id="residual-plot"></div><div class="plot" id="rotation-plot"></div>
<div class="plot" id="histogram-plot"></div></div>
<h2 id="parameter-heading">Actual table: deviation from the nominal one, with 1-sigma bars</h2>
<div class="plots" id="parameter-plots"></div>
<h2>Actual standard D-H table</h2>
<table id="param-table"></table>
<h2>Actual hayati table</h2>
<table id="hayati-param-table"></table>
</section>
"""
