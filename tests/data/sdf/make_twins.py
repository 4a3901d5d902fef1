"""Writes the SDFormat twins of the bundled URDFs in this folder (run once; the output is checked in).

Independent of poe2dh: the URDFs are read with ElementTree, their numbers (joint origins, axes, limits)
copied or composed here with numpy, and each twin says the same robot with other SDFormat constructs:

* ur5e.sdf (1.9): every joint posed on a <frame> placed relative_to its parent link (the URDF origin),
  every link relative_to its joint; tool0 hangs from a <frame> attached to wrist_3_link;
* panda.sdf (1.9): every link posed in the model frame (the URDF's composed poses), joints at their
  child links, axes expressed_in="__model__";
* puma560.sdf (1.6): links in the model frame (1.6's default), joints at their child links, axes in the
  joint frame (1.6's default, without use_parent_model_frame);
* stanford_arm.sdf (1.6): links in the model frame, axes in the model frame (use_parent_model_frame);
* scara.sdf (1.9): the quill (link3, link4, tool0) is a nested model, joined by joint3 to link2;
* screw_chain.sdf (1.10): as ur5e, with the screw joint as an SDFormat screw joint
  (<screw_thread_pitch>, metres per revolution);
* world.sdf (1.9): a world holding the UR5e twin (an <include> by relative path) and a table model.

    python tests/data/sdf/make_twins.py
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROBOTS = HERE.parents[2] / "robots"
DRAKE = "{http://drake.mit.edu}"


def rpy_matrix(r, p, y):
    """R = Rz(y) Ry(p) Rx(r) (URDF's and SDFormat's roll-pitch-yaw)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def matrix_rpy(R):
    """The roll-pitch-yaw of R (away from pitch = +-pi/2, which no twin has)."""
    return math.atan2(R[2, 1], R[2, 2]), math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2])), math.atan2(R[1, 0],
                                                                                                          R[0, 0])


def num(x: float) -> str:
    x = float(x) + 0.0
    return "0" if x == 0 else repr(x)


def pose_text(T) -> str:
    return " ".join(num(v) for v in (*T[:3, 3], *matrix_rpy(T[:3, :3])))


def read_urdf(name: str):
    """(robot name, [joint dicts in chain order]) of a bundled URDF (a single chain)."""
    root = ET.parse(ROBOTS / f"{name}.urdf").getroot()
    joints = []
    for el in list(root.iter("joint")) + list(root.iter(f"{DRAKE}joint")):
        o = el.find("origin")
        axis = el.find("axis")
        lim = el.find("limit")
        pitch = el.find(f"{DRAKE}screw_thread_pitch")
        joints.append(dict(name=el.get("name"), type=el.get("type"), parent=el.find("parent").get("link"),
                           child=el.find("child").get("link"), xyz=o.get("xyz"), rpy=o.get("rpy"),
                           axis=None if axis is None else axis.get("xyz"),
                           limit=None if lim is None else dict(lim.attrib),
                           pitch=None if pitch is None else pitch.get("value")))
    order, link = [], next(ln.get("name") for ln in root.iter("link")
                           if all(j["child"] != ln.get("name") for j in joints))
    base = link
    while True:
        nxt = [j for j in joints if j["parent"] == link]
        if not nxt:
            break
        order.append(nxt[0])
        link = nxt[0]["child"]
    return root.get("name"), base, order


def origin(j):
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(*map(float, j["rpy"].split()))
    T[:3, 3] = [float(v) for v in j["xyz"].split()]
    return T


def world_poses(base, joints):
    """Each link's pose in the base (model) frame at q = 0."""
    poses = {base: np.eye(4)}
    for j in joints:
        poses[j["child"]] = poses[j["parent"]] @ origin(j)
    return poses


def limit_text(j, pad):
    lim = j["limit"]
    if lim is None or j["type"] not in ("revolute", "prismatic", "continuous"):
        return ""
    keys = ([] if j["type"] == "continuous" else ["lower", "upper"]) + ["effort", "velocity"]
    body = "".join(f"<{k}>{lim[k]}</{k}>" for k in keys if k in lim)
    return f"\n{pad}<limit>{body}</limit>" if body else ""


def joint_kind(j):
    return {"fixed": "fixed", "revolute": "revolute", "continuous": "continuous", "prismatic": "prismatic",
            "screw": "screw"}[j["type"]]


def frames_style(name, version, comment, nested=None):
    """ur5e, screw_chain and scara: joints on <frame>s placed relative_to their parent links."""
    robot, base, joints = read_urdf(name)
    inner = set() if nested is None else set(nested[1])
    lines = [f'<sdf version="{version}">', f'  <model name="{robot}">', f'    <link name="{base}"/>']
    nest = []

    def scoped(link):
        return f"{nested[0]}::{link}" if link in inner else link

    for j in joints:
        out = nest if j["child"] in inner and j["parent"] in inner else lines
        pad = "      " if out is nest else "    "
        parent, child = (j["parent"], j["child"]) if out is nest else (scoped(j["parent"]), scoped(j["child"]))
        frame = f"{j['name']}_origin"
        if name == "ur5e" and j["child"] == "tool0":  # tool0's joint on a frame attached to wrist_3_link
            out.append(f'{pad}<frame name="flange" attached_to="{parent}"><pose>{j["xyz"]} {j["rpy"]}</pose></frame>')
            frame = "flange"
        else:
            out.append(f'{pad}<frame name="{frame}" attached_to="{parent}">'
                       f'<pose relative_to="{parent}">{j["xyz"]} {j["rpy"]}</pose></frame>')
        out.append(f'{pad}<joint name="{j["name"]}" type="{joint_kind(j)}">')
        out.append(f'{pad}  <pose relative_to="{frame}"/>')
        out.append(f"{pad}  <parent>{parent}</parent>")
        out.append(f"{pad}  <child>{child}</child>")
        if j["type"] != "fixed":
            out.append(f"{pad}  <axis>")
            out.append(f"{pad}    <xyz>{j['axis']}</xyz>{limit_text(j, pad + '    ')}")
            out.append(f"{pad}  </axis>")
        if j["pitch"] is not None:
            out.append(f"{pad}  <screw_thread_pitch>{j['pitch']}</screw_thread_pitch>")
        out.append(f"{pad}</joint>")
        if j["child"] in inner and out is lines:
            # the link the nested model starts with: the model's frame is placed on this joint's frame (a pose
            # inside the nested model cannot name the parent model's frames), the link at the model's frame
            into = frame
            nest.insert(0, f'      <link name="{j["child"]}"/>')
        else:
            (nest if j["child"] in inner else lines).append(
                f'{pad}<link name="{j["child"]}"><pose relative_to="{j["name"]}"/></link>')
    if nested is not None:
        lines.append(f'    <model name="{nested[0]}">')
        lines.append(f'      <pose relative_to="{into}"/>')
        lines += nest
        lines.append("    </model>")
    lines += ["  </model>", "</sdf>"]
    return robot, comment, lines


def model_frame_style(name, version, comment, axes):
    """panda, puma560, stanford_arm: links posed in the model frame, joints at their child links; axes
    'model' (expressed_in __model__ / use_parent_model_frame) or 'joint' (in the joint frame)."""
    robot, base, joints = read_urdf(name)
    poses = world_poses(base, joints)
    lines = [f'<sdf version="{version}">', f'  <model name="{robot}">', f'    <link name="{base}"/>']
    for j in joints:
        lines.append(f'    <link name="{j["child"]}"><pose>{pose_text(poses[j["child"]])}</pose></link>')
    for j in joints:
        lines.append(f'    <joint name="{j["name"]}" type="{joint_kind(j)}">')
        lines.append(f"      <parent>{j['parent']}</parent>")
        lines.append(f"      <child>{j['child']}</child>")
        if j["type"] != "fixed":
            a = np.array([float(v) for v in j["axis"].split()])
            if axes == "joint":
                xyz, extra = j["axis"], ""
            else:
                xyz = " ".join(num(v) for v in poses[j["child"]][:3, :3] @ a)
                extra = ' expressed_in="__model__"' if version != "1.6" else ""
            lines.append("      <axis>")
            lines.append(f"        <xyz{extra}>{xyz}</xyz>{limit_text(j, '        ')}")
            if axes == "model" and version == "1.6":
                lines.append("        <use_parent_model_frame>true</use_parent_model_frame>")
            lines.append("      </axis>")
        lines.append("    </joint>")
    lines += ["  </model>", "</sdf>"]
    return robot, comment, lines


def write(file, comment, lines):
    text = ['<?xml version="1.0"?>', "<!--", *(f"  {c}" for c in comment), "-->", *lines]
    (HERE / file).write_text("\n".join(text) + "\n")


WRITTEN = "Written by tests/data/sdf/make_twins.py from the numbers of robots/{0}.urdf; the same robot,"


def main():
    twins = [
        ("ur5e.sdf", frames_style("ur5e", "1.9", ["joints on <frame>s placed relative_to their parent links"])),
        ("panda.sdf", model_frame_style("panda", "1.9", ["links posed in the model frame, axes expressed_in "
                                                         "__model__"], "model")),
        ("puma560.sdf", model_frame_style("puma560", "1.6", ["SDFormat 1.6: links in the model frame, joints at "
                                                             "their child links, axes in the joint frame"], "joint")),
        ("stanford_arm.sdf", model_frame_style("stanford_arm", "1.6", ["SDFormat 1.6: links in the model frame, "
                                                                       "axes in it (use_parent_model_frame)"],
                                               "model")),
        ("scara.sdf", frames_style("scara", "1.9", ["the quill (link3, link4, tool0) a nested model"],
                                   nested=("quill", ("link3", "link4", "tool0")))),
        ("screw_chain.sdf", frames_style("screw_chain", "1.10", ["SDFormat 1.10's screw joint, metres per "
                                                                 "revolution"])),
    ]
    for file, (robot, comment, lines) in twins:
        write(file, [WRITTEN.format(file[:-4]), f"{comment[0]}."], lines)
    write("world.sdf", ["A world holding the UR5e twin (included by relative path) and a static table model."],
          ['<sdf version="1.9">', '  <world name="workcell">',
           "    <include><uri>ur5e.sdf</uri><name>ur5e</name><pose>0.5 0.25 0.8 0 0 1.5707963267948966</pose>"
           "</include>",
           '    <model name="table"><static>true</static><link name="top"><pose>0 0 0.4 0 0 0</pose></link>'
           "</model>",
           "  </world>", "</sdf>"])


if __name__ == "__main__":
    main()
