<a xmlns:xacro="http://www.ros.org/xacro">
  <xacro:foo file="${xacro.abs_filename('include1.xml')}"/>
</a>
