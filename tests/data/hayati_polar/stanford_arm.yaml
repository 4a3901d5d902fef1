# stanford_arm: base_link -> tool0, 6 joints, parallel-safe (hayati) D-H (row = Rz(theta) Tz(d) Rx(alpha) Tx(a) for a dh step, Rz(theta) Tx(a) Rx(alpha) Ry(beta) for a hayati step), lengths in m, angles in rad
# the joint variable q_i adds s_i q_i to theta (revolute, helical) or d (prismatic; helical: s_i h_i q_i)
schema: "poe2dh/general-dh/v1"
robot: "stanford_arm"
base_link: "base_link"
tip_link: "tool0"
convention: "hayati"
length_unit: "m"
angle_unit: "rad"
base: {theta: 0.0, alpha: 0.0, a: 0.0, beta: 0.0}
joints:
  - {name: "joint1", type: "revolute", pitch: 0.0, scale: 1.0, theta: 3.141592653589793, d: 0.412, alpha: 1.5707963267948966, a: 0.0, lower: -2.9670597283903604, upper: 2.9670597283903604}
  - {name: "joint2", type: "revolute", pitch: 0.0, scale: 1.0, theta: 3.141592653589793, d: 0.0, alpha: 1.5707963267948966, a: 0.0, lower: -2.9670597283903604, upper: 2.9670597283903604}
  - {name: "joint3", type: "prismatic", pitch: 0.0, scale: 1.0, theta: 1.5707963267948966, alpha: 0.0, a: 0.154, beta: 0.0, lower: 0.0, upper: 0.5}
  - {name: "joint4", type: "revolute", pitch: 0.0, scale: 1.0, theta: 1.5707963267948966, d: 0.0, alpha: 1.5707963267948966, a: 0.0, lower: -2.9670597283903604, upper: 2.9670597283903604}
  - {name: "joint5", type: "revolute", pitch: 0.0, scale: 1.0, theta: 3.141592653589793, d: 0.0, alpha: 1.5707963267948966, a: 0.0, lower: -1.5707963267948966, upper: 1.5707963267948966}
  - {name: "joint6", type: "revolute", pitch: 0.0, scale: 1.0, theta: 0.0, alpha: 0.0, a: 0.0, beta: 0.0, lower: -2.9670597283903604, upper: 2.9670597283903604}
tool: {theta: 0.0, d: 0.26300000000000007}
