<?xml version="1.0"?>
<!-- UR10's end: ee_link and tool0 both hang from wrist_3_link on fixed joints. -->
<robot name="two_tool_frames">
  <link name="base"/><link name="shoulder"/><link name="wrist_3_link"/><link name="ee_link"/><link name="tool0"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="shoulder"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="shoulder"/><child link="wrist_3_link"/><origin xyz="0 0.2 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="ee_link"/><origin xyz="0 0.08 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/><origin xyz="0 0.08 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
</robot>
