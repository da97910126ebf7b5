<?xml version="1.0"?>
<robot name="seed" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="prefix" default="a_"/>
  <xacro:property name="len" value="0.4"/>
  <xacro:property name="geom"><box size="0.1 0.1 ${len}"/></xacro:property>
  <xacro:macro name="segment" params="n parent *origin side:=^|left">
    <link name="$(arg prefix)l${n}"><collision><geometry><xacro:insert_block name="geom"/></geometry></collision></link>
    <joint name="j${n}" type="revolute"><xacro:insert_block name="origin"/>
      <parent link="${parent}"/><child link="$(arg prefix)l${n}"/><axis xyz="0 0 1"/>
      <limit lower="${-pi/2}" upper="${pi/2 if side == 'left' else pi}" velocity="1" effort="0"/></joint>
    <xacro:if value="${n &lt; 3}"><xacro:segment n="${n+1}" parent="$(arg prefix)l${n}"><origin xyz="0 0 ${len}"/></xacro:segment></xacro:if>
  </xacro:macro>
  <link name="base"/>
  <xacro:segment n="1" parent="base"><origin xyz="0 0 0.1"/></xacro:segment>
</robot>
