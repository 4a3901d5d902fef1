<?xml version="1.0"?>
<!--
  PUMA 560 (nominal product-of-exponentials model), kinematics only
  (no meshes, no inertials). Lengths in METRES, angles in radians.

  Written for poe2dh from published numbers; not derived from any existing URDF file.

  Source of the kinematic parameters: nominal POE model of the PUMA 560 as used in
    F. C. Park and K. Okamura ("Okamura & Park"), "Kinematic calibration using the
    product of exponentials formula", Robotica 14(4):415-421, 1996,
  in the form (base/space-frame twists, mm) used in
    L. Wu, R. Crawford, J. Roberts, "Geometric interpretation of the general POE model
    for a serial-link robot via conversion into D-H parameterization", ICRA 2019.
  The numbers below are those of Wu, Crawford & Roberts; they were not re-checked against Okamura & Park.
  Columns are twists xi_i = (w_i; v_i), v_i = -w_i x r_i for a point r_i on axis i,
  last column is the tool twist xi_T with M = exp([xi_T]):
        xi1   xi2   xi3   xi4   xi5   xi6   xi_T
    w   0     0     0     0     0     0     0
        0    -1    -1     0    -1     0     0
        1     0     0    -1     0    -1     0
    v   0     0     0   -50   -20   -50   250
        0     0     0   250     0   250    50
        0     0  -100     0  -250     0   -20      [mm]
  T(q) = exp([xi1] q1) ... exp([xi6] q6) exp([xi_T]).
  Note: w_T = 0, so M is a pure translation (250, 50, -20) mm (identity rotation);
  the tool frame sits at the wrist centre (intersection of axes 4, 5, 6).

  URDF frames of THIS file: every link frame is parallel to base_link at q = 0;
  joint i's origin is the point r_i on axis i (chosen by us), expressed from the
  previous one, and its <axis> is w_i:
    r1 = r2 = (0, 0, 0), r3 = (0.100, 0, 0), r4 = (0.250, 0.050, 0),
    r5 = r6 = (0.250, 0.050, -0.020), tool0 = (0.250, 0.050, -0.020)  [m]
  FK(base_link -> tool0, q) equals the POE FK above (lengths / 1000) for the same q
  (checked with Pinocchio to ~1e-16 at random q).

  Joint limits: the PUMA 560 travel ranges as commonly tabulated for the Unimation
  arm (J1 +/-160, J2 -225..45, J3 -45..225, J4 -110..170, J5 +/-100, J6 +/-266 deg).
  Those ranges refer to the Unimation zero position, which is not the zero of this
  nominal POE model, so take them as plausible only. Effort and velocity values are
  plausible, of the order of the PUMA 560's joint ratings; not taken from a table.
-->
<robot name="puma560">
  <link name="base_link"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="link4"/>
  <link name="link5"/>
  <link name="link6"/>
  <link name="tool0"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="97.6" velocity="2"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483" effort="186.4" velocity="2"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.7853981633974483" upper="3.9269908169872414" effort="89.4" velocity="2.5"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.15 0.05 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.9198621771937625" upper="2.9670597283903604" effort="24.2" velocity="4.5"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="20.1" velocity="4.5"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" effort="21.3" velocity="4.5"/>
  </joint>
  <joint name="tool0_fixed_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
