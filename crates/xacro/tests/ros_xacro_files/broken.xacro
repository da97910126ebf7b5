<a xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="m" params="x"/>
  <xacro:m/>
</a>
