<?xml version="1.0" encoding="ISO-8859-1"?>
<!--
  Generic 4-axis SCARA, kinematics only (no meshes, no inertials).
  Joint types R R P R; all four axes parallel (vertical). Metres and radians.

  Written for poe2dh; a generic SCARA with the dimensions stated here (not a
  model of a specific product and not derived from any existing URDF file).
  The horizontal link lengths, 0.325 m (axis 1 to axis 2) and 0.275 m (axis 2 to
  the quill axis 3/4), 0.600 m reach, and the 0.210 m quill stroke are those
  advertised for 600 mm-class SCARAs such as the Adept Cobra s600; the base
  height 0.3 m, the 0.02 m elbow rise, quill and flange lengths are our choice.

  Geometry (base_link at the foot of axis 1, z up):
    joint1  R  about +z, origin (0, 0, 0.3)
    joint2  R  about +z, origin (0.3, 0.125, 0.02) in link1: |(0.3, 0.125)| = 0.325 m;
               the inner link points 22.62 deg (atan2(0.125, 0.3)) off link1's x axis
               at q1 = 0 (non-zero zero-position offset on purpose)
    joint3  P  quill: origin (0.264, -0.077, 0) in link2, |(0.264, -0.077)| = 0.275 m,
               rpy (pi, 0, 0) so the quill frame's z points down; q3 > 0 moves it down
    joint4  R  about the quill z axis (pointing down), origin 0.18 m below the quill frame
    tool0   fixed, 0.02 m further down (flange face)

  Joint limits: J1 +/-105 deg, J2 +/-157.5 deg, J3 0 .. 0.21 m, J4 +/-360 deg, of the
  order of those advertised for this class of SCARA; efforts and velocities are
  plausible values chosen by us.
-->
<robot name="scara">
  <link name="base_link"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="link4"/>
  <link name="tool0"/>
  <joint name="jöint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8325957145940461" upper="1.8325957145940461" effort="80" velocity="6"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.3 0.125 0.02" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.748893571891069" upper="2.748893571891069" effort="40" velocity="10"/>
  </joint>
  <joint name="joint3" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.264 -0.077 0" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.21" effort="150" velocity="1"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.18" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="5" velocity="20"/>
  </joint>
  <joint name="tool0_fixed_joint" type="fixed">
    <parent link="link4"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>
</robot>
