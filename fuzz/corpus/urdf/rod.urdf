<robot name="rod">
  <link name="base"/>
  <link name="arm"><collision><origin xyz="1 0 0"/><geometry><sphere radius="0.005"/></geometry></collision></link>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" velocity="3" effort="0"/>
    <mimic joint="turn" multiplier="1" offset="0"/>
  </joint>
</robot>