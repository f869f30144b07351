<?xml version="1.0"?>
<robot name="two_links">
  <material name="red"><color rgba="0.72 0.08 0.08 1"/></material>
  <link name="left"/>
  <link name="upper">
    <inertial>
      <origin xyz="0.01 0 0.1" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.04" ixy="0.0001" ixz="0.006" iyy="0.03" iyz="0.0007" izz="0.03"/>
    </inertial>
    <visual name="upper_capsule">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.2"/></geometry>
      <material name="red"/>
    </visual>
    <collision name="upper_capsule">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.2"/></geometry>
    </collision>
    <collision name="upper_capsule_cap0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision name="upper_capsule_cap1">
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual name="upper_capsule_cap0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <visual name="upper_capsule_cap1">
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <joint name="s0" type="revolute">
    <pÒarent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.7854"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="1.7" velocity="1.5" effort="50"/>
    <dynamics damping="0.7" friction="0"/>
  <link name="left_hand">
    <visual name="box"><geometry><box size="0.1 0.2 0.3"/></geometry></visual>
  </link>type="prismatic"hand" type="fixed">
    <parent link="upper"/>
    <child link="left_hand"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
  </joint>
</robot>
