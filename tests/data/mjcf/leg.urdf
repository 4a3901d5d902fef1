<?xml version="1.0"?>
<!-- The URDF twin of leg.xml: the same frames with rpy computed from its euler/zaxis specs. -->
<robot name="leg">
  <link name="pelvis"/>
  <link name="hip_yaw_link"/>
  <link name="hip"/>
  <link name="thigh"/>
  <link name="shin"/>
  <link name="ankle_pitch_link"/>
  <link name="ankle"/>
  <link name="foot"/>
  <joint name="hip_yaw" type="revolute">
    <parent link="pelvis"/><child link="hip_yaw_link"/>
    <origin xyz="0 0.1 -0.05" rpy="0.08726646259971649 0 0.17453292519943298"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7853981633974483" upper="0.7853981633974483" effort="1" velocity="1"/>
  </joint>
  <joint name="hip_roll" type="revolute">
    <parent link="hip_yaw_link"/><child link="hip"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/>
  </joint>
  <joint name="hip_pitch" type="revolute">
    <parent link="hip"/><child link="thigh"/>
    <origin xyz="0 0 -0.03" rpy="0 -0.13962634015954634 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/>
  </joint>
  <joint name="knee" type="revolute">
    <parent link="thigh"/><child link="shin"/>
    <origin xyz="0.01 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6179938779914944" effort="1" velocity="1"/>
  </joint>
  <joint name="ankle_pitch" type="revolute">
    <parent link="shin"/><child link="ankle_pitch_link"/>
    <origin xyz="-0.0002616797812147192 0.004993147673772869 -0.38"
            rpy="-0.049958395721942765 0.09954512016161177 0.049870748505428074"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/>
  </joint>
  <joint name="ankle_roll" type="revolute">
    <parent link="ankle_pitch_link"/><child link="ankle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/>
  </joint>
  <joint name="foot_fixed" type="fixed">
    <parent link="ankle"/><child link="foot"/>
    <origin xyz="0.03 0 -0.05" rpy="0 0 0"/>
  </joint>
</robot>
