<?xml version="1.0"?>
<!--
  planar3: a three-link revolute arm moving in the world x-z plane (z up).
  Links are solid aluminium bars (density 2700 kg/m^3) of square cross-section;
  masses and inertias follow from the shapes, see README.md beside this file.
  Joint axes are -y so that a positive angle turns the arm counter-clockwise
  when the x-z plane is seen with x to the right and z up.
-->
<robot name="planar3">
  <material name="pedestal_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="link_orange"><color rgba="0.95 0.45 0.05 1"/></material>
  <material name="link_blue"><color rgba="0.10 0.35 0.85 1"/></material>
  <material name="link_green"><color rgba="0.15 0.70 0.25 1"/></material>
  <material name="tip_red"><color rgba="0.85 0.10 0.10 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.10 0.10 0.12"/></geometry>
      <material name="pedestal_grey"/>
    </visual>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="4.7124" effort="120" velocity="10"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1.728"/>
      <inertia ixx="0.0004608" ixy="0" ixz="0" iyy="0.0232704" iyz="0" izz="0.0232704"/>
    </inertial>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><box size="0.40 0.04 0.04"/></geometry>
      <material name="link_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
      <material name="pedestal_grey"/>
    </visual>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.40 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="80" velocity="10"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <mass value="1.157625"/>
      <inertia ixx="0.00023634844" ixy="0" ixz="0" iyy="0.011935596" iyz="0" izz="0.011935596"/>
    </inertial>
    <visual>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <geometry><box size="0.35 0.035 0.035"/></geometry>
      <material name="link_blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.025" length="0.05"/></geometry>
      <material name="pedestal_grey"/>
    </visual>
  </link>

  <joint name="wrist" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="40" velocity="10"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="0.6075"/>
      <inertia ixx="0.000091125" ixy="0" ixz="0" iyy="0.003209625" iyz="0" izz="0.003209625"/>
    </inertial>
    <visual>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.03 0.03"/></geometry>
      <material name="link_green"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.02" length="0.04"/></geometry>
      <material name="pedestal_grey"/>
    </visual>
  </link>

  <joint name="tip_joint" type="fixed">
    <parent link="link3"/>
    <child link="tip"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tip">
    <visual>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="tip_red"/>
    </visual>
  </link>
</robot>
