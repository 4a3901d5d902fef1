"""Identifiability (SPEC section 4): analytic identification Jacobians and their numerical ranks.

Expected values are the counts C3 = 5h + 4r + 2t + n + 6 and C2 = 4r + 2t + 6
(the paper's formulas, counted here from the joint types), finite differences
of the independent forward kinematics (poe.fk and dh.fk, structure-of-arrays
code that shares nothing with the Jacobians), and redundancies derived by
hand from the D-H product (written out in each test).
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ROBOTS
from poe2dh import cli
from poe2dh.core import lie, poe
from poe2dh.core import dh as dhmod
from poe2dh.conversion.standard import dh_to_poe, poe_to_dh
from poe2dh.calibration.jacobians import chart_point, dh_jacobian, poe_chart, poe_fk_jacobian, scaled
from poe2dh.calibration.identifiability import generic_neighbour, identifiability, numerical_rank
from poe2dh.core.poe import sample_configurations
from poe2dh.io import load
from poe2dh.formats.urdf.reader import load_chain

from test_golden import POE_ACTUAL, POE_NOMINAL, TYPES_ACTUAL, split

BUNDLED = sorted(p.name for p in ROBOTS.iterdir() if p.suffix in (".urdf", ".txt"))  # URDFs and POE matrices
ERD_ARMS = ["ur_description/urdf/ur5_robot.urdf", "ur_description/urdf/ur10_robot.urdf",
            "kinova_description/robots/kinova.urdf", "xarm_description/urdf/xarm7.urdf",
            "z1_description/urdf/z1.urdf", "so_arm_description/urdf/so100.urdf",
            "talos_data/robots/talos_left_arm.urdf"]


def counts(types):
    r, t, h = types.count("R"), types.count("P"), types.count("H")
    n = len(types)
    return 5 * h + 4 * r + 2 * t + n + 6, 4 * (r + h) + 2 * t + 6


def puma(unit_factor=1.0):
    tw, M = split(POE_NOMINAL)
    tw[:, 3:] *= unit_factor
    M[:3, 3] *= unit_factor
    return poe.POEModel(tw, M, ("R",) * 6, tuple(f"joint{i + 1}" for i in range(6)))


def random_chain(seed: int, types: str, unit: float = 1.0) -> poe.POEModel:
    """A random chain: unit axes, axis points in [-1, 1]^3 * unit, pitches in +-[0.05, 0.3] * unit, scales in [0.5, 2]."""
    g = np.random.default_rng(seed)
    tw = np.empty((len(types), 6))
    for i, t in enumerate(types):
        u = g.standard_normal(3)
        u /= np.linalg.norm(u)
        s = g.uniform(0.5, 2.0)
        if t == "P":
            tw[i] = s * np.r_[0, 0, 0, u]
        else:
            r = g.uniform(-1, 1, 3) * unit
            h = g.choice([-1, 1]) * g.uniform(0.05, 0.3) * unit if t == "H" else 0.0
            tw[i] = s * np.r_[u, np.cross(r, u) + h * u]
    xi_t = np.r_[g.uniform(-2, 2, 3), g.uniform(-1, 1, 3) * unit]
    return poe.POEModel(tw, lie.exp(xi_t), tuple(types))


def fd_twists(fk, T, h=1e-6):
    """Central differences of a pose function, as spatial twists (dT T^-1)^vee: (N, 6)."""
    return lie.vee((fk(h) - fk(-h)) / (2 * h) @ lie.inv(T))


class TestJacobiansAgainstFiniteDifferences:
    @pytest.mark.parametrize("types", ["RHRP", "PHHR", "HPRPH"])
    @pytest.mark.parametrize("at_zero", [True, False])
    def test_poe_chart(self, types, at_zero):
        model = random_chain(7, types)
        chart = poe_chart(model)
        g = np.random.default_rng(1)
        Q = g.uniform(-2, 2, (6, model.n))
        x = np.zeros(chart.size) if at_zero else 0.2 * g.standard_normal(chart.size)
        T, J = poe_fk_jacobian(chart, Q, x)
        np.testing.assert_allclose(T, poe.fk(chart_point(chart, x), Q), atol=1e-12)
        for k in range(chart.size):
            def fk(h, k=k):
                e = np.zeros(chart.size)
                e[k] = h
                return poe.fk(chart_point(chart, x + e), Q)
            np.testing.assert_allclose(J[:, :, k], fd_twists(fk, T), atol=1e-7, err_msg=chart.names[k])

    @pytest.mark.parametrize("types", ["RHRP", "HPRPH"])
    @pytest.mark.parametrize("full", [False, True])
    def test_dh(self, types, full):
        table = poe_to_dh(random_chain(11, types), warn=False)
        Q = np.random.default_rng(2).uniform(-2, 2, (6, table.n))
        kw = dict(base="full", tool="full") if full else {}
        J, names, _ = dh_jacobian(table, Q, **kw)
        T = dhmod.fk(table, Q)
        six = ("rx", "ry", "rz", "tx", "ty", "tz")
        Hb = dhmod.dh_matrix(*table.base)
        for k, name in enumerate(names):
            row, par = name.rsplit(".", 1)

            def fk(h, row=row, par=par):
                base, joints, tool = table.base.copy(), table.joints.copy(), table.tool.copy()
                pitch, scale = table.pitch.copy(), table.scale.copy()
                if par in six:  # full base Hb exp(h e) / full tool T exp(h e), by definition
                    E = lie.exp(h * np.eye(6)[six.index(par)])
                    T0 = dhmod.fk(table, Q)
                    return Hb @ E @ lie.inv(Hb) @ T0 if row == "base" else T0 @ E
                if row == "base":
                    base[("theta", "d", "alpha", "a").index(par)] += h
                elif row == "tool":
                    tool[("theta", "d").index(par)] += h
                else:
                    i = table.names.index(row)
                    if par == "pitch":
                        pitch[i] += h
                    elif par == "scale":
                        scale[i] += h
                    else:
                        joints[i, ("theta", "d", "alpha", "a").index(par)] += h
                return dhmod.fk(replace(table, base=base, joints=joints, tool=tool, pitch=pitch, scale=scale), Q)
            np.testing.assert_allclose(J[:, :, k], fd_twists(fk, T), atol=1e-7, err_msg=name)


def check_ranks(model, lower=None, upper=None, table_deficit=None):
    """POE rank C3 (C2 fixed), D-H generic rank C3 (C2 fixed), full 6+6: C3 with 6 + 2t redundant."""
    rep = identifiability(model, samples=60, seed=3, lower=lower, upper=upper)
    c3, c2 = counts(model.types)
    b = rep.blocks
    assert (rep.counts["formula_count"], rep.counts["formula_c2"]) == (c3, c2)
    assert b["poe"].parameters == c3 and b["poe"].rank == c3
    assert b["poe_fixed"].rank == c2
    assert b["dh_generic"].rank == c3 and b["dh_fixed_generic"].rank == c2
    t = model.types.count("P")
    assert b["dh"].parameters == c3 + 2 * t  # 2 redundant per P: its axis has no position
    assert b["dh_full_generic"].parameters == c3 + 6 + 2 * t
    assert b["dh_full_generic"].rank == c3
    if table_deficit is not None:
        assert b["dh"].rank == c3 - table_deficit
        assert b["dh_fixed"].rank == c2 - table_deficit
    return rep


def parallel_deficit(table) -> int:
    """Rank lost at a D-H table of R/H joints, derived from the product by hand.

    A step with alpha = 0 or pi, Rz(t) Tz(d) Rx(0|pi) Tx(a), followed by the
    next row Rz(t' + q) Tz(d'), lets Tz(d) and Tz(d') act along one axis (one
    redundancy); with a = 0 also Rz(t) and Rz(t') merge (a second).  "0 or pi"
    and "a = 0" to 1e-9 (rad, and of the length scale): a URDF's rpy of
    3.14159265359 is pi - 2e-13, parallel as far as float64 can tell.
    """
    L = poe.length_scale(dh_to_poe(table))
    rows = [table.base] + list(table.joints)
    return sum(1 + (abs(a) <= 1e-9 * L) for _, _, alpha, a in rows
               if min(abs(alpha), abs(math.pi - abs(alpha))) <= 1e-9)


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_robots(name):
    src = load(str(ROBOTS / name))
    chain = src.chain
    model = src.model
    table = poe_to_dh(model, warn=False)
    deficit = parallel_deficit(table) if set(model.types) <= {"R", "H"} else None
    rep = check_ranks(model, chain.lower if chain else None, chain.upper if chain else None, deficit)
    if name not in ("screw_chain.urdf", "puma560_actual_poe.txt"):
        # every other bundled arm has parallel or coincident consecutive axes
        assert rep.parallel_steps and rep.blocks["dh"].rank < rep.counts["formula_count"]


@pytest.mark.parametrize("path", ERD_ARMS)
def test_example_robot_data_arms(erd, path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # some describe axes that are a few urad from parallel
        chain = load_chain(str(erd / path))
    rep = identifiability(chain.model, samples=1, seed=0)  # only for the conversion's notes
    # A near-parallel pair (so100's base and joint 1, d ~ 7 km) makes the D-H rank numerically lower
    # than the exact-parallel count; compare the at-table rank only where the conversion is well conditioned.
    deficit = None if rep.conditioning else parallel_deficit(poe_to_dh(chain.model, warn=False))
    check_ranks(chain.model, chain.lower, chain.upper, deficit)


def test_talos_arm_table_is_generic(erd):
    """No two consecutive axes of TALOS's arm are parallel: its own table already has rank C3."""
    chain = load_chain(str(erd / "talos_data/robots/talos_left_arm.urdf"))
    rep = identifiability(chain.model, samples=60, seed=1, lower=chain.lower, upper=chain.upper)
    assert rep.parallel_steps == []
    assert rep.blocks["dh"].rank == rep.counts["formula_count"] == 41


@settings(max_examples=25, deadline=None)
@given(types=st.text(alphabet="RPH", min_size=1, max_size=7), seed=st.integers(0, 2**32 - 1),
       unit_exp=st.sampled_from([-3, 0, 3]))
def test_random_chains(types, seed, unit_exp):
    """Random R/P/H chains, in units from mm to km: every parameterisation reaches its count.

    Random axes are never parallel, so the chain's own D-H table is generic too.
    """
    model = random_chain(seed, types, unit=10.0**unit_exp)
    rep = check_ranks(model, table_deficit=0)
    assert rep.parallel_steps == []


def test_puma_table_combinations():
    """The nominal PUMA's table: base -> joint 1 coincident, joints 2-3 parallel, joint 6 -> tool anti-parallel.

    By hand: Rz(tb) Tz(db) . Rz(t1 + q) Tz(d1) merges tb with t1 and db with d1;
    Tz(d2) Rx(0) Tx(a2) Rz(t3 + q) Tz(d3) lets d2 and d3 slide together;
    Rz(t6 + q) Tz(d6) Rx(pi) Rz(tt) Tz(dt) = Rz(t6 + q) Tz(d6) Rz(-tt) Tz(-dt) Rx(pi) merges t6 with -tt
    and d6 with -dt.
    """
    rep = identifiability(puma(), samples=60)
    assert sorted(rep.blocks["dh"].unidentifiable) == sorted(
        ["base.theta - joint1.theta", "base.d - joint1.d", "joint2.d - joint3.d",
         "joint6.theta + tool.theta", "joint6.d + tool.d"])
    assert rep.blocks["poe"].unidentifiable == []


def test_restricted_base_and_tool():
    """Full 6+6 base/tool at a generic PUMA: C3 = 36, 42 parameters, the 6 redundant ones named.

    Base Hb exp(e rz) Rz(t1 + q) = Hb Rz(t1 + e + q): base.rz and joint1.theta trade one for one (and
    tz with d1).  The tool T exp(dx) absorbs all four of L_6, so each of joint6.theta, d, alpha, a
    trades against tool terms only.
    """
    rep = identifiability(puma(), samples=60, seed=4)
    full = rep.blocks["dh_full_generic"]
    assert (full.parameters, full.rank) == (42, 36)
    combos = full.unidentifiable
    assert "base.rz - joint1.theta" in combos and "base.tz - joint1.d" in combos
    rest = [c for c in combos if not c.startswith("base.")]
    assert len(rest) == 4
    for par, c in zip(("theta", "d", "alpha", "a"), sorted(rest, key=lambda c: ("theta", "d", "alpha", "a").index(
            c.split()[0].split(".")[1]))):
        terms = [t for t in c.replace(" - ", " + ").split(" + ")]
        assert terms[0] == f"joint6.{par}"
        assert all(t.split()[-1].startswith("tool.") for t in terms[1:])
    assert f"rank {full.rank} (C3 = 36): 6 redundant" in rep.to_text()


def test_seed_case_actual_puma():
    """The paper's shown case: the actual PUMA (RRHHHH), its own table, C3 = 5*4 + 4*2 + 6 + 6 = 40.

    No consecutive axes are parallel there, so the table itself reaches C3, and the full 6+6 base/tool
    adds exactly 6 redundant parameters: "the identifiable six are the four with the base and the two
    with the tool" (the seed's Inference 2).
    """
    tw, M = split(POE_ACTUAL)
    rep = identifiability(poe.POEModel(tw, M, TYPES_ACTUAL), samples=60, seed=2)
    b = rep.blocks
    assert rep.counts["formula_count"] == 40 and rep.parallel_steps == []
    assert (b["poe"].rank, b["dh"].parameters, b["dh"].rank) == (40, 40, 40)
    assert (b["dh_full"].parameters, b["dh_full"].rank) == (46, 40)


def test_scale_aware_rank():
    """The same robot in mm and in m: identical unit-free singular values and ranks."""
    mm, m = puma(1.0), puma(1e-3)
    Q = sample_configurations(mm, 50, np.random.default_rng(0))
    out = []
    for model in (mm, m):
        chart = poe_chart(model)
        A = scaled(poe_jacobian_at(chart, Q), chart.kinds, poe.length_scale(model))
        out.append(numerical_rank(A))
    assert out[0][0] == out[1][0] == 36
    np.testing.assert_allclose(out[0][1], out[1][1], rtol=1e-9)


def poe_jacobian_at(chart, Q):
    return poe_fk_jacobian(chart, Q)[1]


def test_rank_threshold_sees_a_lost_parameter():
    """A POE 'parameter' that moves nothing (a joint that never moves) drops the rank by its 5 line+scale
    coordinates: the threshold separates structural zeros from the smallest real singular value."""
    model = puma()
    Q = sample_configurations(model, 60, np.random.default_rng(5))
    Q[:, 5] = 0.0  # joint 6 frozen at 0: its line and scale are invisible (tilt/shift move exp(xi 0) = I)
    chart = poe_chart(model)
    rank, s, tol = numerical_rank(scaled(poe_jacobian_at(chart, Q), chart.kinds, poe.length_scale(model)))
    assert rank == 36 - 5
    assert s[rank - 1] > 1e6 * tol and s[rank] < tol


def test_generic_neighbour_is_close():
    model = puma()
    near = generic_neighbour(model, np.random.default_rng(0))
    q = sample_configurations(model, 20, np.random.default_rng(1))
    dp = np.abs(poe.fk(near, q)[:, :3, 3] - poe.fk(model, q)[:, :3, 3]).max()
    assert 0 < dp < 0.2 * poe.length_scale(model)


def test_cli_json(capsys):
    assert cli.main(["identifiability", str(ROBOTS / "ur5e.urdf"), "--format", "json", "--samples", "50"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("revolute", "prismatic", "helical", "formula_count", "poe_rank", "dh_rank", "dh_parameter_count"):
        assert key in d
    assert (d["revolute"], d["prismatic"], d["helical"], d["formula_count"]) == (6, 0, 0, 36)
    assert d["poe_rank"] == 36 and d["dh_generic_rank"] == 36 and d["dh_full_generic_rank"] == 36
    assert d["dh_rank"] == 30  # UR5e: base/joint 1 and wrist 3/tool coincident (2 + 2), joints 2-3-4 parallel (1 + 1)


def test_cli_text_and_errors(capsys):
    assert cli.main(["identifiability", str(ROBOTS / "screw_chain.urdf"), "--samples", "40"]) == 0
    out = capsys.readouterr().out
    assert "C3 = 5h + 4r + 2t + n + 6 = 25" in out and "max(rows, cols) * eps * sigma_max" in out
    assert cli.main(["identifiability", str(ROBOTS / "nope.urdf")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no such file" in err
    assert cli.main(["identifiability", str(ROBOTS / "ur5e.urdf"), "--samples", "0"]) == 2
