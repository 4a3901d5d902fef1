# near_parallel: base -> tool, 4 joints, parallel-safe (hayati) D-H (row = Rz(theta) Tz(d) Rx(alpha) Tx(a) for a dh step, Rz(theta) Tx(a) Rx(alpha) Ry(beta) for a hayati step), lengths in m, angles in deg
# the joint variable q_i adds s_i q_i to theta (revolute, helical) or d (prismatic; helical: s_i h_i q_i)
schema: "poe2dh/general-dh/v1"
robot: "near_parallel"
base_link: "base"
tip_link: "tool"
convention: "hayati"
length_unit: "m"
angle_unit: "deg"
base: {theta: 0.0, alpha: 0.0, a: 0.0, beta: 0.0}
joints:
  - {name: "j1", type: "revolute", pitch: 0.0, scale: 1.0, theta: 0.0, d: 0.4999996326794896, alpha: 90.00021045914971, a: 0.049999999999999996, lower: -171.88733853924697, upper: 171.88733853924697}
  - {name: "j2", type: "revolute", pitch: 0.0, scale: 1.0, theta: 2.8584184478877925, alpha: 0.01774114868952979, a: 0.40048306195159267, beta: -0.010583783270556897, lower: -171.88733853924697, upper: 171.88733853924697}
  - {name: "j3", type: "revolute", pitch: 0.0, scale: 1.0, theta: 0.0, alpha: 0.005148393418361495, a: 0.0, beta: 0.011731767242963863, lower: -171.88733853924697, upper: 171.88733853924697}
  - {name: "j4", type: "prismatic", pitch: 0.0, scale: 1.0, theta: 8.732070542608461, alpha: 3.4658423079019403, a: 0.3048771546371147, beta: 12.323755323311143, lower: -0.1, upper: 0.1}
tool: {theta: 10.378184351220806, d: 0.030824354535970294}
