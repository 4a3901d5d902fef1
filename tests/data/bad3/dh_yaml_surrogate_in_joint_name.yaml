# scara: base_link -> tool0, 4 joints, standard D-H (row = Rz(theta) Tz(d) Rx(alpha) Tx(a)), lengths in m, angles in rad
# the joint variable q_i adds s_i q_i to theta (revolute, helical) or d (prismatic; helical: s_i h_i q_i)
schema: "poe2dh/general-dh/v1"
robot: "scara"
base_link: "base_link"
tip_link: "tool0"
convention: "standard"
length_unit: "m"
angle_unit: "rad"
base: {theta: 0.0, d: 0.0, alpha: 0.0, a: 0.0}
joints:
  - {name: "joint1", type: "revolute", pitch: 0.0, scale: 1.0, theta: 0.39479111969976155, d: 0.0, alpha: 0.0, a: 0.325, lower: -1.8325957145940461, upper: 1.8325957145940461}
  - {name: "j\ud800", type: "revolute", pitch: 0.0, scale: 1.0, theta: 0.0, d: 0.0, alpha: 3.141592653589793, a: 0.0, lower: -2.748893571891069, upper: 2.748893571891069}
  - {name: "joint3", type: "prismatic", pitch: 0.0, scale: 1.0, theta: 0.6785852289080896, d: 0.0, alpha: 0.0, a: 0.275, lower: 0.0, upper: 0.21}
  - {name: "joint4", type: "revolute", pitch: 0.0, scale: 1.0, theta: 0.0, d: -0.12000000000000001, alpha: 0.0, a: 0.0, lower: -6.283185307179586, upper: 6.283185307179586}
tool: {theta: -0.28379410920832804, d: 0.0}
