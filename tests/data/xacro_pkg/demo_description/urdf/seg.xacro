<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="limits" value="${xacro.load_yaml('$(find demo_description)/config/limits.yaml')}"/>
  <xacro:property name="two_pi" value="${2 * math.pi}" lazy_eval="false"/>
  <xacro:macro name="seg" params="prefix i parent xyz rpy:='0 0 0' axis:='0 0 1' lim:=^ kind:=revolute *extra">
    <link name="${prefix}l${i}"><xacro:insert_block name="extra"/></link>
    <joint name="${'%sj%d' % (prefix, i)}" type="${kind}">
      <parent link="${parent}"/>
      <child link="${prefix}l${i}"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <axis xyz="${axis}"/>
      <xacro:if value="${kind != 'continuous'}">
        <limit lower="${lim['lower']}" upper="${lim['upper']}" effort="${python.abs(-10)}" velocity="${min(3.15, two_pi)}"/>
      </xacro:if>
    </joint>
  </xacro:macro>
</robot>
