<a xmlns:xacro="http://www.ros.org/wiki/xacro">
	<xacro:property name="var" value="2"/>
	<xacro:macro name="foo"><inc2/></xacro:macro>
</a>
