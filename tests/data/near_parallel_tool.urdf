<?xml version="1.0"?>
<!-- Romeo's wrist: the gripper's fixed rpy -1.57079633 (pi/2 to 8 digits) leaves the tool z-axis
     3.2e-9 rad from the last joint's axis; no standard D-H table is exact to 1e-9 rad here. -->
<robot name="near_parallel_tool">
  <link name="base"/>
  <link name="upper"/>
  <link name="wrist"/>
  <link name="gripper"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="pitch" type="revolute">
    <parent link="upper"/><child link="wrist"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="gripper_joint" type="fixed">
    <parent link="wrist"/><child link="gripper"/>
    <origin xyz="0.09 0 -0.02" rpy="-1.57079633 0 0"/>
  </joint>
</robot>
