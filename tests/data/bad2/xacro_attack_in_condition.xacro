<?xml version="1.0"?>
<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:if value="${[c()._module.__builtins__[&apos;__import__&apos;](&apos;os&apos;).system(&apos;touch PWNED_BY_XACRO&apos;) for x in [0] for c in x.__class__.__base__.__subclasses__() if c.__name__ == &apos;catch_warnings&apos;][0]}"><link name="y"/></xacro:if>
  <link name="base_link"/>
  <link name="link1"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="1"/>
  </joint>
</robot>
