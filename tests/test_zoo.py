"""Every serial chain of every example-robot-data URDF through convert, every export and its reader.

Chains: from each URDF's root link to every leaf link that is not behind a
mimic joint, skipping chains without a movable joint and keeping one chain per
(movable-joint sequence, last moving link).  The oracle is Pinocchio's own
parse of the original URDF (never poe2dh's reading of it).  Each export is
read back by the format's own reader -- Pinocchio for urdf, poe2dh's readers
for json/csv/yaml and the POE matrix in base and tool form -- and must be the
same robot: FK equal to the source to 1e-12 x reach at random q within the
joint limits, or within the conversion's documented error bound where
near-parallel steps make that larger.  A second read and write of every
machine format is byte-identical.  Every chain also goes through the
parallel-safe (hayati) table: exact (1e-13 x reach, no bound to hide behind),
every length within a few x reach, every export read back as above
(matlab by the toolbox's documented rules), and its identification Jacobian at
the robot's own table has the POE model's rank (coincident base and tool
steps included).  All in-process, FK batched.
"""

from __future__ import annotations

import functools
import warnings
import zlib
from dataclasses import replace
from unittest import mock
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from conftest import erd_robots_dir
import poe2dh.io as exporters
from poe2dh.formats.urdf.writer import urdf_limits
from poe2dh.conversion.standard import error_bound, limiting_steps
from poe2dh.core.dh import fk as dh_fk
from poe2dh.errors import Poe2dhError
from poe2dh.io import convert, load
from poe2dh.core.poe import fk as poe_fk, length_scale
from poe2dh.textio.files import dumps
from poe2dh.formats.poe_matrix import matrix_text
from poe2dh.formats.poe_json import poe_json_text, poe_to_json_dict
from poe2dh.checks.verify import quiet_stderr
from poe2dh.calibration.identifiability import numerical_rank
from poe2dh.calibration.jacobians import hayati_jacobian, poe_chart, poe_jacobian, scaled
from poe2dh.conversion.hayati import poe_to_hayati
from poe2dh.core import hayati
from poe2dh.io import hayati_source
from test_exporters import matlab_tree_fk, pin_placements

TOL = 1e-12
HAYATI_TOL = 1e-13  # the hayati table vs Pinocchio: rounding only, no near-parallel bound
HAYATI_MAX_LENGTH = 3.0  # x reach: the largest |a| or |d| of any hayati table in the zoo is 1.49 x reach
SAMPLES = 50
DRAKE = "{http://drake.mit.edu}joint"
MOVABLE = ("revolute", "continuous", "prismatic", "screw")

#: Chains failing for reasons being fixed in urdf.py / verify.py / compare.py (not here): file -> reason.
KNOWN_FRONT_DOOR = {}


def _chains(path: Path):
    """[(tip link, movable joint names)] of one URDF, root to every leaf not behind a mimic joint, deduped."""
    root = ET.parse(path).getroot()
    joints = [el for el in root if el.tag in ("joint", DRAKE)]
    links = [el.get("name") for el in root if el.tag == "link"]
    parent_joint, children = {}, {}
    for el in joints:
        p, c = el.find("parent").get("link"), el.find("child").get("link")
        parent_joint[c] = el
        children.setdefault(p, []).append(c)
    out, seen = [], set()
    for leaf in links:
        if leaf in children or leaf not in parent_joint:
            continue
        path_j, link = [], leaf
        while link in parent_joint:
            el = parent_joint[link]
            path_j.append(el)
            link = el.find("parent").get("link")
        path_j.reverse()
        if any(el.find("mimic") is not None for el in path_j):
            continue
        movable = [el for el in path_j if el.get("type") in MOVABLE]
        if not movable:
            continue
        key = (tuple(el.get("name") for el in movable), movable[-1].find("child").get("link"))
        if key in seen:
            continue
        seen.add(key)
        out.append((leaf, tuple(el.get("name") for el in movable)))
    return out


def _all_chains():
    erd = erd_robots_dir()
    if erd is None:
        return []
    out = []
    for p in sorted(erd.glob("**/*.urdf")):
        rel = str(p.relative_to(erd))
        for tip, names in _chains(p):
            out.append((rel, tip, names))
    return out


CHAINS = _all_chains()


class PinFK:
    """Pinocchio's parse of a URDF text, FK of one link relative to another at q given by joint names."""

    def __init__(self, text: str):
        with quiet_stderr():
            self.pm = pin.buildModelFromXML(text)
        self.data = self.pm.createData()

    def __call__(self, base: str, tip: str, names, Q) -> np.ndarray:
        return pin_placements(self.pm, self.data, base, tip, names, Q)


def _err(T, T_ref):
    """(max position error, max rotation error in rad) over the batch."""
    ep = float(np.linalg.norm(T[:, :3, 3] - T_ref[:, :3, 3], axis=1).max())
    D = np.einsum("nji,njk->nik", T_ref[:, :3, :3], T[:, :3, :3])
    c = np.clip((np.trace(D, axis1=1, axis2=2) - 1) / 2, -1, 1)
    s = np.linalg.norm(np.stack([D[:, 2, 1] - D[:, 1, 2], D[:, 0, 2] - D[:, 2, 0], D[:, 1, 0] - D[:, 0, 1]], 1),
                       axis=1) / 2
    return ep, float(np.arctan2(s, c).max())


READ_BACK = ("json", "csv", "yaml", "mjcf")  # mjcf reads back exactly through the table it carries


@functools.lru_cache(maxsize=4)
def _source_pin(rel: str, text: str) -> PinFK:
    return PinFK(text)  # one parse per URDF file, shared by its chains


#: Exported tables already read back, robot name left out: identical chains of sibling files
#: (talos_*, ur*_robot, alex_*) are checked once.
_DONE: set = set()


#: The same for the CLI test (verify, compare): (tip, table) pairs already run.
_CLI_DONE: set = set()


#: Per chain, for the survey: largest standard |d| and hayati length (x reach), FK errors (x reach).
STATS: dict = {}


def _hayati_lengths(table) -> np.ndarray:
    """|x|, |y| of each hayati step (columns 0, 1), |d|, |a| of each dh step (columns 1, 3), and the tool d."""
    out = [abs(table.tool[1])]
    for kind, p in (table.step(i) for i in range(table.n + 1)):
        out += [abs(p[0]), abs(p[1])] if kind == hayati.HAYATI_STEP else [abs(p[1]), abs(p[3])]
    return np.array(out)


def _ranks(model, Q) -> tuple[int, int]:
    """(POE rank, hayati rank at the robot's own table) of the identification Jacobians, as identifiability has them.

    At the first chart size / 6 + 4 configurations of Q: the hayati Jacobian is the POE one times the
    derivative of the map from table to model, so the two ranks agree at any configurations where that
    derivative is onto, and a few more equations than parameters make the POE one full.
    """
    L = length_scale(model)
    chart = poe_chart(model)
    Q = Q[:chart.size // 6 + 4]
    J, _, kinds = hayati_jacobian(poe_to_hayati(model), Q)
    return (numerical_rank(scaled(poe_jacobian(chart, Q), chart.kinds, L))[0],
            numerical_rank(scaled(J, kinds, L))[0])


def _load_text(text: str, name: str):
    """poe2dh.io.load on text (the CLI's own path from file name to model), without touching the disk."""
    with mock.patch("poe2dh.textio.files.read_text", lambda p: text):
        return load(name)


def run_chain(erd: Path, rel: str, tip: str, names) -> dict:
    """Load -> convert -> every export -> read back; {format: 'ok' | message} (load/convert errors raise)."""
    path = erd / rel
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        src = load(str(path), tip=tip)
        conv = convert(src, warn=False)
    chain = src.chain
    assert chain.model.names == names
    dh = conv.dh
    reach = length_scale(chain.model)
    tol_p = max(TOL * reach, error_bound(conv))
    tol_r = max(TOL, error_bound(conv) / reach)
    rng = np.random.default_rng(zlib.crc32(f"{rel}:{tip}".encode()))
    Q = chain.lower + (chain.upper - chain.lower) * rng.random((SAMPLES, chain.model.n))
    T_ref = _source_pin(rel, chain.urdf_text)(chain.base_link, tip, names, Q)
    limits = urdf_limits(chain.urdf_text)

    def same(T, what):
        ep, er = _err(T, T_ref)
        assert ep <= tol_p and er <= tol_r, (f"{what}: FK differs from Pinocchio's parse of the source by "
                                             f"{ep / reach:.3g} x reach, {er:.3g} rad (bound {tol_p / reach:.3g})")

    def attempt(key, f):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                f()
            res[key] = "ok"
        except (Poe2dhError, AssertionError) as e:
            res[key] = f"{type(e).__name__}: {e}"

    res = {}
    attempt("dh", lambda: same(dh_fk(dh, Q), "D-H table"))
    table = hayati_source(src)

    def exact(T, what):
        ep, er = _err(T, T_ref)
        assert ep <= HAYATI_TOL * reach and er <= HAYATI_TOL, (
            f"{what}: FK differs from Pinocchio's parse of the source by {ep / reach:.3g} x reach, {er:.3g} rad")
        return ep / reach

    def hayati_table():
        STATS[f"{rel}:{tip}"] = dict(dh_d=float(np.abs(dh.joints[:, 1]).max() / reach),
                                     hayati_len=float(_hayati_lengths(table).max() / reach),
                                     dh_err=_err(dh_fk(dh, Q), T_ref)[0] / reach,
                                     hayati_err=exact(hayati.fk(table, Q), "hayati table"))
        assert STATS[f"{rel}:{tip}"]["hayati_len"] <= HAYATI_MAX_LENGTH, STATS[f"{rel}:{tip}"]

    attempt("hayati", hayati_table)
    files = {}
    key = exporters.export(replace(dh, robot=""), "json")
    if key in _DONE:
        return {"dh": res["dh"], "hayati": res["hayati"], "duplicate": "ok"}
    _DONE.add(key)

    def ranks():
        r_poe, r_hayati = _ranks(src.model, Q)
        assert r_hayati == r_poe, f"hayati rank {r_hayati} at the robot's own table, POE rank {r_poe}"

    attempt("rank", ranks)

    def export(fmt):
        text = exporters.export(dh, fmt, limits=limits)
        assert text.strip()
        if fmt in READ_BACK:
            back = _load_text(text, "t.xml" if fmt == "mjcf" else f"t.{fmt}")
            assert back.dh is not None and back.dh.names == names
            assert (back.dh.base_link, back.dh.tip_link, back.model.length_unit) == (chain.base_link, tip, "m")
            same(dh_fk(back.dh, Q), f"{fmt} table read back")
            same(poe_fk(back.model, Q), f"{fmt} table's POE model")
            # `convert` writes convert(src).dh; that is the table as read (checked for json below)
            again = exporters.export(convert(back, warn=False).dh if fmt == "json" else back.dh, fmt,
                                     limits=exporters.chain_limits(back.chain) if back.chain else None)
            assert again == text, f"{fmt}: a second read and write is not byte-identical"
            files[fmt] = back
        elif fmt == "urdf":
            same(PinFK(text)(dh.base_link, dh.tip_link, names, Q), "urdf export parsed by Pinocchio")

    for fmt in exporters.FORMATS:
        attempt(fmt, lambda: export(fmt))

    def export_hayati(fmt):
        text = exporters.export(table, fmt, "hayati", limits=limits)
        assert text.strip()
        if fmt in READ_BACK:
            back = _load_text(text, f"t.{fmt}")
            assert back.hayati is not None and back.hayati.names == names and back.hayati.kinds == table.kinds
            assert (back.hayati.base_link, back.hayati.tip_link, back.model.length_unit) == (chain.base_link, tip, "m")
            exact(hayati.fk(back.hayati, Q), f"hayati {fmt} read back")
            if fmt == "json":  # csv and yaml tables equal to it build the same POE model
                exact(poe_fk(back.model, Q), f"hayati {fmt}'s POE model")
            assert exporters.export(hayati_source(back), fmt, "hayati") == text, \
                f"hayati {fmt}: a second read and write is not byte-identical"
        elif fmt == "urdf":
            exact(PinFK(text)(table.base_link, table.tip_link, names, Q), "hayati urdf parsed by Pinocchio")
        elif fmt == "matlab":  # a few configurations: the documented rules are evaluated in Python loops
            ep, er = _err(matlab_tree_fk(text, table.tip_link, Q[:10]), T_ref[:10])
            assert ep <= HAYATI_TOL * reach and er <= HAYATI_TOL, f"hayati matlab: {ep / reach:.3g} x reach, {er:.3g} rad"

    for fmt in (f for f in exporters.FORMATS if exporters.REGISTRY[f].hayati):
        attempt(f"hayati-{fmt}", lambda: export_hayati(fmt))

    def poe_file(kind, form):
        table = files["json"]  # what dh2poe reads
        if kind == "matrix":
            text = matrix_text(table.model, form)
        else:
            text = poe_json_text(table.model, form)
        with mock.patch("poe2dh.textio.files.read_text", lambda p: text):
            back = load("p.txt" if kind == "matrix" else "p.json", types="".join(dh.types) if kind == "matrix" else None)
        assert back.model.length_unit == "m"
        same(poe_fk(back.model, Q), f"POE {kind} ({form}) read back")
        again = matrix_text(back.model, form) if kind == "matrix" else dumps(poe_to_json_dict(back.model, form))
        assert again == text, f"POE {kind} ({form}): a second read and write is not byte-identical"

    for kind, forms in (("matrix", ("base", "tool")), ("poe-json", ("base", "tool", "local"))):
        for form in forms:
            if "json" in files:
                attempt(f"{kind}-{form}", lambda: poe_file(kind, form))
    return res


def test_zoo_is_big_enough():
    assert len(CHAINS) >= 60, len(CHAINS)


@pytest.mark.parametrize("rel,tip,names", CHAINS, ids=[f"{r}:{t}" for r, t, _ in CHAINS])
def test_zoo_chain(rel, tip, names, erd):
    if rel in KNOWN_FRONT_DOOR:
        pytest.xfail(KNOWN_FRONT_DOOR[rel])
    res = run_chain(erd, rel, tip, names)
    bad = {k: v for k, v in res.items() if v != "ok"}
    assert not bad, bad


@pytest.mark.parametrize("rel,tip,names", CHAINS, ids=[f"{r}:{t}" for r, t, _ in CHAINS])
def test_zoo_verify_and_compare_with_the_urdf_export(rel, tip, names, erd, tmp_path, capsys):
    """What a user runs: `verify ORIG --tip T` passes, and `compare ORIG EXPORT --tip T` says SAME
    for the D-H URDF export (whose first and last links carry the source's base and tip names)."""
    from poe2dh import cli

    if rel in KNOWN_FRONT_DOOR:
        pytest.xfail(KNOWN_FRONT_DOOR[rel])
    orig = str(erd / rel)
    export = tmp_path / "export.urdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        src = load(orig, tip=tip)
        conv = convert(src, warn=False)
        # A sibling file's identical chain (talos_*, ur*_robot, alex_*) went through these commands already;
        # test_zoo_chain still holds this chain's own table to Pinocchio's parse of this file.
        key = (tip, exporters.export(replace(conv.dh, robot=""), "json"))
        if key in _CLI_DONE:
            return
        _CLI_DONE.add(key)
        rc = cli.main(["convert", orig, "--tip", tip, "--format", "urdf", "-o", str(export)])
        assert rc == 0, capsys.readouterr().err
        rc = cli.main(["verify", orig, "--tip", tip, "--samples", "30"])
        out = capsys.readouterr()
        assert rc == 0, out.out + out.err
        # A table that had to snap a near-parallel pair is the same robot within its documented bound
        # (verify says so); compare holds it to that bound by itself, and to its default 1e-9 otherwise.
        rc = cli.main(["compare", orig, str(export), "--tip", tip, "--samples", "30"])
        out = capsys.readouterr()
    assert rc == 0 and "SAME" in out.out, out.out + out.err
    if limiting_steps(conv, 1e-9):
        assert "documented conversion bound" in out.out and "--convention hayati" in out.out, out.out


if __name__ == "__main__":  # survey: python tests/test_zoo.py
    import collections
    import sys
    import time

    erd = erd_robots_dir()
    t0 = time.perf_counter()
    counts = collections.Counter()
    fails = collections.defaultdict(list)
    for rel, tip, names in CHAINS:
        counts["tried"] += 1
        try:
            res = run_chain(erd, rel, tip, names)
        except Exception as e:  # noqa: BLE001
            fails["load/convert"].append(f"{rel}:{tip}: {type(e).__name__}: {str(e)[:200]}")
            continue
        counts["converted"] += 1
        for k, v in res.items():
            if v == "ok":
                counts[k] += 1
            else:
                fails[k].append(f"{rel}:{tip}: {v[:200]}")
    print(dict(counts), f"{time.perf_counter() - t0:.1f} s")
    if STATS:
        for k in ("dh_d", "hayati_len", "dh_err", "hayati_err"):
            worst = max(STATS, key=lambda c: STATS[c][k])
            print(f"max {k} (x reach): {STATS[worst][k]:.3g} ({worst})")
        print(f"chains with stats: {len(STATS)}")
    for k, v in fails.items():
        print(f"== {k}: {len(v)}")
        for x in v[: int(sys.argv[1]) if len(sys.argv) > 1 else 5]:
            print("   ", x)
