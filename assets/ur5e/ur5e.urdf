<?xml version="1.0"?>
<!-- Universal Robots UR5e arm for Reflex, written for Reflex from Universal Robots' published
     standard DH parameters of the UR5e (d1 0.1625, a2 -0.425, a3 -0.3922, d4 0.1333, d5 0.0997,
     d6 0.0996; alpha1 = alpha4 = pi/2, alpha5 = -pi/2) and the public data sheet's joint ranges
     (+-2 pi), speeds (pi rad/s) and torques. No file was copied. Each URDF joint i sits at DH
     frame i-1 (origin Tz(d) Tx(a) Rx(alpha) of the previous row, axis z), so the URDF reproduces
     the DH forward kinematics exactly; the DH model puts the upper arm and forearm in the plane
     of joint 2's origin (the real links' offsets along the joint axes add up to d4). The masses
     and inertias are ESTIMATES (see README.md in this folder); the collision and visual geometry
     is Reflex's own capsule fit along the DH segments. The tip is the flange `flange` (d6 along
     wrist_3_link's z). pi/2 is written as 1.5707963267948966. -->
<robot name="ur5e">
  <material name="ur_grey"><color rgba="0.75 0.77 0.80 1"/></material>
  <material name="ur_blue"><color rgba="0.20 0.45 0.75 1"/></material>
  <material name="ur_dark"><color rgba="0.25 0.25 0.27 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="2.9"/>
      <inertia ixx="0.00603563" ixy="0" ixz="0" iyy="0.00603563" iyz="0" izz="0.00815625"/>
    </inertial>
    <visual name="base_link_base">
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.09"/></geometry>
      <material name="ur_dark"/>
    </visual>
    <collision name="base_link_base">
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.09"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0.11125" rpy="0 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.00667773" ixy="0" ixz="0" iyy="0.00667773" iyz="0" izz="0.0067698"/>
    </inertial>
    <visual name="shoulder_link_capsule">
      <origin xyz="0 0 0.11125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1025"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual name="shoulder_link_capsule_cap0">
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual name="shoulder_link_capsule_cap1">
      <origin xyz="0 0 0.1625" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision name="shoulder_link_capsule">
      <origin xyz="0 0 0.11125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1025"/></geometry>
    </collision>
    <collision name="shoulder_link_capsule_cap0">
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision name="shoulder_link_capsule_cap1">
      <origin xyz="0 0 0.1625" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.0145044" ixy="0" ixz="0" iyy="0.128542" iyz="0" izz="0.128542"/>
    </inertial>
    <visual name="upper_arm_link_capsule">
      <origin xyz="-0.2125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.425"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual name="upper_arm_link_capsule_cap0">
      <origin xyz="-0.425 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual name="upper_arm_link_capsule_cap1">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision name="upper_arm_link_capsule">
      <origin xyz="-0.2125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.425"/></geometry>
    </collision>
    <collision name="upper_arm_link_capsule_cap0">
      <origin xyz="-0.425 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision name="upper_arm_link_capsule_cap1">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.1961 0 0" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.0035575" ixy="0" ixz="0" iyy="0.0382599" iyz="0" izz="0.0382599"/>
    </inertial>
    <visual name="forearm_link_capsule">
      <origin xyz="-0.1961 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.3922"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual name="forearm_link_capsule_cap0">
      <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual name="forearm_link_capsule_cap1">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision name="forearm_link_capsule">
      <origin xyz="-0.1961 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.3922"/></geometry>
    </collision>
    <collision name="forearm_link_capsule_cap0">
      <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision name="forearm_link_capsule_cap1">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0 0.06665" rpy="0 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.00272218" ixy="0" ixz="0" iyy="0.00272218" iyz="0" izz="0.00138713"/>
    </inertial>
    <visual name="wrist_1_link_capsule">
      <origin xyz="0 0 0.06665" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1333"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual name="wrist_1_link_capsule_cap0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual name="wrist_1_link_capsule_cap1">
      <origin xyz="0 0 0.1333" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision name="wrist_1_link_capsule">
      <origin xyz="0 0 0.06665" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1333"/></geometry>
    </collision>
    <collision name="wrist_1_link_capsule_cap0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
    <collision name="wrist_1_link_capsule_cap1">
      <origin xyz="0 0 0.1333" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0 0.04985" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.00173497" ixy="0" ixz="0" iyy="0.00173497" iyz="0" izz="0.00131625"/>
    </inertial>
    <visual name="wrist_2_link_capsule">
      <origin xyz="0 0 0.04985" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0997"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual name="wrist_2_link_capsule_cap0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <visual name="wrist_2_link_capsule_cap1">
      <origin xyz="0 0 0.0997" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="ur_grey"/>
    </visual>
    <collision name="wrist_2_link_capsule">
      <origin xyz="0 0 0.04985" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0997"/></geometry>
    </collision>
    <collision name="wrist_2_link_capsule_cap0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
    <collision name="wrist_2_link_capsule_cap1">
      <origin xyz="0 0 0.0997" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.0498" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.000486519" ixy="0" ixz="0" iyy="0.000486519" iyz="0" izz="0.000369562"/>
    </inertial>
    <visual name="wrist_3_link_capsule">
      <origin xyz="0 0 0.0498" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0996"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual name="wrist_3_link_capsule_cap0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <visual name="wrist_3_link_capsule_cap1">
      <origin xyz="0 0 0.0996" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="ur_blue"/>
    </visual>
    <collision name="wrist_3_link_capsule">
      <origin xyz="0 0 0.0498" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0996"/></geometry>
    </collision>
    <collision name="wrist_3_link_capsule_cap0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
    <collision name="wrist_3_link_capsule_cap1">
      <origin xyz="0 0 0.0996" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <link name="flange"/>
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
</robot>
