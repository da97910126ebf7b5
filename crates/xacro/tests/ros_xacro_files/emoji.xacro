<?xml version="1.0"?>
<robot xmlns:xacro="http://ros.org/wiki/xacro">
  <xacro:property name="burger" value="🍔" />
  ${burger}
</robot>
