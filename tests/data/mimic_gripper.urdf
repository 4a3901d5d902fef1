<?xml version="1.0"?>
<!-- PR2's gripper in small: the longest chains end at finger tips behind mimic joints. -->
<robot name="mimic_gripper">
  <link name="base"/><link name="upper"/><link name="palm"/>
  <link name="l_finger"/><link name="l_tip"/><link name="r_finger"/><link name="r_tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="palm"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="l_finger_joint" type="revolute">
    <parent link="palm"/><child link="l_finger"/><origin xyz="0.05 0.01 0"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="l_tip_joint" type="revolute">
    <parent link="l_finger"/><child link="l_tip"/><origin xyz="0.03 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0" effort="1" velocity="1"/><mimic joint="l_finger_joint" multiplier="-1"/>
  </joint>
  <joint name="r_finger_joint" type="revolute">
    <parent link="palm"/><child link="r_finger"/><origin xyz="0.05 -0.01 0"/><axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.5" effort="1" velocity="1"/><mimic joint="l_finger_joint"/>
  </joint>
  <joint name="r_tip_joint" type="revolute">
    <parent link="r_finger"/><child link="r_tip"/><origin xyz="0.03 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-0.5" upper="0" effort="1" velocity="1"/><mimic joint="l_finger_joint" multiplier="-1"/>
  </joint>
</robot>
