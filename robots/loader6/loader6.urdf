<?xml version="1.0"?>
<!--
  loader6: the loadplan project's own six-axis loading arm.

  Ortho-parallel base and spherical wrist (OPW), about 2.0 m horizontal reach from axis 1
  to tool0. Units: metres, radians, seconds. Frames: base_link z up, x forward at
  joint_1 = 0.

  Joint conventions (chosen so the joint values of the paper's Table 1 are ordinary
  poses, see ../../docs/paper-reproduction.md):
    joint_1  about base z, 0 = arm along +x
    joint_2  upper-arm elevation above the horizontal (pi/2 = upper arm vertical)
    joint_3  elbow fold: 0 = forearm in line with the upper arm, positive folds it down
    joint_4  forearm roll, joint_5 wrist bend (positive bends down), joint_6 flange roll
  OPW parameters (Brandstoetter et al. 2014 convention, base_link -> tool0):
    a1 = 0.20, a2 = -0.12, b = 0, c1 = 0.65, c2 = 0.85, c3 = 0.80, c4 = 0.15,
    offsets = [0, -pi/2, 0, 0, 0, 0], sign corrections = [1, -1, 1, 1, 1, 1].

  The gripper holds a column of 0.12 m diameter coaxial with tool0's z axis: two
  fingers at x = +-0.075 m grip the column's top end, whose face rests on the palm at
  z = 0.06 m in tool0.
-->
<robot name="loader6">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <mass value="150"/>
      <inertia ixx="4.90625" ixy="0" ixz="0" iyy="4.90625" iyz="0" izz="6.75"/>
    </inertial>
    <collision name="pedestal">
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <geometry><cylinder radius="0.30" length="0.35"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <inertial>
      <origin xyz="0.08 0 0.12" rpy="0 0 0"/>
      <mass value="110"/>
      <inertia ixx="2.83433" ixy="0" ixz="0" iyy="3.35133" iyz="0" izz="4.06633"/>
    </inertial>
    <collision name="turret">
      <origin xyz="0.08 0 0.12" rpy="0 0 0"/>
      <geometry><box size="0.50 0.44 0.34"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <inertial>
      <origin xyz="0.261748 0 0" rpy="0 0 0"/>
      <mass value="65"/>
      <inertia ixx="0.594585" ixy="0" ixz="0" iyy="5.6021" iyz="0" izz="5.64891"/>
    </inertial>
    <collision name="shoulder">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.30"/></geometry>
    </collision>
    <collision name="upper_arm">
      <origin xyz="0.425 0 0" rpy="0 0 0"/>
      <geometry><box size="0.85 0.20 0.20"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <inertial>
      <origin xyz="0.0667092 0 0.0444728" rpy="0 0 0"/>
      <mass value="40"/>
      <inertia ixx="0.419175" ixy="0" ixz="-0.0947996" iyy="0.70239" iyz="0" izz="0.631593"/>
    </inertial>
    <collision name="elbow">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.13" length="0.26"/></geometry>
    </collision>
    <collision name="forearm_root">
      <origin xyz="0.12 0 0.08" rpy="0 0 0"/>
      <geometry><box size="0.36 0.20 0.24"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <inertial>
      <origin xyz="0.19 0 0" rpy="0 0 0"/>
      <mass value="22"/>
      <inertia ixx="0.079475" ixy="0" ixz="0" iyy="0.304471" iyz="0" izz="0.304471"/>
    </inertial>
    <collision name="forearm">
      <origin xyz="0.19 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.085" length="0.38"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="9"/>
      <inertia ixx="0.0339" ixy="0" ixz="0" iyy="0.0294" iyz="0" izz="0.0339"/>
    </inertial>
    <collision name="wrist">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.16 0.14"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.006125" ixy="0" ixz="0" iyy="0.00339583" iyz="0" izz="0.00339583"/>
    </inertial>
    <collision name="flange">
      <origin xyz="0.03 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.07" length="0.04"/></geometry>
    </collision>
  </link>
  <link name="tool0"/>
  <link name="gripper">
    <inertial>
      <origin xyz="0 0 0.0484091" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.0379514" ixy="0" ixz="0" iyy="0.0674333" iyz="0" izz="0.0621364"/>
    </inertial>
    <collision name="palm">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.20 0.14 0.06"/></geometry>
    </collision>
    <collision name="finger_left">
      <origin xyz="0.075 0 0.12" rpy="0 0 0"/>
      <geometry><box size="0.03 0.06 0.12"/></geometry>
    </collision>
    <collision name="finger_right">
      <origin xyz="-0.075 0 0.12" rpy="0 0 0"/>
      <geometry><box size="0.03 0.06 0.12"/></geometry>
    </collision>
  </link>

  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" velocity="2.0" effort="2500"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.20 0 0.30" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.40" upper="2.70" velocity="2.0" effort="3500"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <origin xyz="0.85 0 0" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.20" upper="2.80" velocity="2.2" effort="1500"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin xyz="0.30 0 0.12" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.50" upper="3.50" velocity="3.5" effort="380"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <origin xyz="0.50 0 0" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.20" upper="2.20" velocity="3.5" effort="380"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <origin xyz="0.10 0 0" rpy="0 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1416" upper="3.1416" velocity="5.0" effort="100"/>
  </joint>
  <joint name="joint_6-tool0" type="fixed">
    <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
    <parent link="link_6"/>
    <child link="tool0"/>
  </joint>
  <joint name="tool0-gripper" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="tool0"/>
    <child link="gripper"/>
  </joint>
</robot>
