<?xml version="1.0"?>
<!-- One revolute joint whose rotated axis |R axis| is 0.9999999999999999 in float64 (rpy below):
     its scale must still be exactly 1, so every export accepts it. -->
<robot name="scale_ulp">
  <link name="base"/>
  <link name="l1"/>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0.1 0.2 0.3" rpy="1.97 -0.54 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="tool_fixed" type="fixed">
    <parent link="l1"/>
    <child link="tool"/>
    <origin xyz="0 0 0.2"/>
  </joint>
</robot>
