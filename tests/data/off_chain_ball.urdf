<?xml version="1.0"?>
<!-- a Drake ball joint and a drake:joint universal on side branches: only the chain world -> tool matters -->
<robot name="off_chain" xmlns:drake="http://drake.mit.edu">
  <link name="base_link"/>
  <link name="world"/>
  <link name="upper"/>
  <link name="tool"/>
  <joint name="j0" type="fixed">
    <parent link="world"/><child link="base_link"/><origin xyz="0 0 0.05"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="upper"/><child link="tool"/><origin xyz="0.3 0 0" rpy="0.2 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <link name="cable"/>
  <link name="camera"/>
  <joint name="cable_joint" type="ball">
    <parent link="upper"/><child link="cable"/><origin xyz="0.1 0 0"/>
  </joint>
  <drake:joint name="camera_joint" type="universal">
    <parent link="base_link"/><child link="camera"/><origin xyz="0 0.1 0"/>
  </drake:joint>
</robot>
