<?xml version="1.0"?>
<robot name="demo_arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="prefix" default="demo_"/>
  <xacro:arg name="with_wrist" default="true"/>
  <xacro:property name="prefix" value="$(arg prefix)"/>
  <xacro:include filename="$(find demo_description)/urdf/seg.xacro"/>
  <xacro:include filename="seg.xacro" ns="other"/>
  <xacro:property name="wrist_axis" value="${[0, 1, 0]}"/>
  <xacro:property name="flange" value="${dict(x=0.0, y=0.0, z=round(0.0996, 4))}"/>
  <link name="${prefix}base"/>
  <xacro:seg prefix="${prefix}" i="1" parent="${prefix}base" xyz="0 0 ${limits.offsets[0]}" lim="${limits.shoulder}">
    <inertial><mass value="${3.7 * 1}"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </xacro:seg>
  <xacro:seg prefix="${prefix}" i="2" parent="${prefix}l1" xyz="0 ${limits['offsets'][1]} 0" rpy="0 ${math.pi/2} 0"
             axis="0 1 0" lim="${limits.elbow}"><visual><geometry><box size="0.1 0.1 ${other.two_pi / 10}"/></geometry></visual></xacro:seg>
  <xacro:seg prefix="${prefix}" i="3" parent="${prefix}l2" xyz="0 ${limits.offsets[2]} ${limits.lengths.upper}"
             axis="${' '.join(str(c) for c in wrist_axis) if False else '0 1 0'}" kind="continuous" lim="${None}"><origin/></xacro:seg>
  <xacro:if value="$(arg with_wrist)">
    <xacro:seg prefix="${prefix}" i="4" parent="${prefix}l3" xyz="0 0 ${limits.lengths.fore}"
               axis="${'%d %d %d' % (wrist_axis[0], wrist_axis[1], wrist_axis[2])}" lim="${dict(lower=-math.radians(90), upper=math.radians(90) if len(wrist_axis) == 3 else 0)}"><origin/></xacro:seg>
  </xacro:if>
  <xacro:unless value="${not True}">
    <link name="${prefix}flange"/>
    <joint name="${prefix}flange_fixed" type="fixed">
      <parent link="${prefix}l$(eval 2 + 2 if with_wrist else 3)"/>
      <child link="${prefix}flange"/>
      <origin xyz="${flange['x']} ${flange.get('y', 0)} ${flange['z']}" rpy="0 0 ${-math.pi if 1 &lt; 2 and 3 >= 2 else 0}"/>
    </joint>
  </xacro:unless>
</robot>
