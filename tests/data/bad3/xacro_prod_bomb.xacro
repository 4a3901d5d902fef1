<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="b">
<xacro:property name="r" value="${math.prod([1&lt;&lt;4000]*499990)}"/>
<link name="x${r}"/>
<link name="l0"/><link name="l1"/>
<joint name="j" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
