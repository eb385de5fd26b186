<?xml version="1.0"?>
<!-- KUKA KR 6 R900 sixx (KR AGILUS), written by actgen from the published kinematic dimensions
     (KUKA data sheet: reach 901 mm; link offsets 400/25/455/35/420/80 mm as in ROS-Industrial's
     kuka_kr6_support) with primitive link shapes and nominal masses. Joint limits and speeds from
     the data sheet. Zero pose: upper arm and forearm horizontal, pointing along +x. -->
<robot name="kuka_kr6_r900">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.1"/><mass value="8.0"/><inertia ixx="0.08" iyy="0.08" izz="0.08" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.11" length="0.2"/></geometry><material name="kuka_orange"><color rgba="0.96 0.47 0.0 1"/></material></visual>
    <collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.11" length="0.2"/></geometry></collision>
  </link>
  <link name="link_1">
    <inertial><origin xyz="0.0 0 -0.1"/><mass value="6.0"/><inertia ixx="0.06" iyy="0.06" izz="0.06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.0 0 -0.1" rpy="0 0 0"/><geometry><box size="0.2 0.18 0.2"/></geometry><material name="kuka_orange"><color rgba="0.96 0.47 0.0 1"/></material></visual>
    <collision><origin xyz="0.0 0 -0.1" rpy="0 0 0"/><geometry><box size="0.2 0.18 0.2"/></geometry></collision>
  </link>
  <link name="link_2">
    <inertial><origin xyz="0.2275 0 0"/><mass value="5.0"/><inertia ixx="0.05" iyy="0.05" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.2275 0 0" rpy="0 0 0"/><geometry><box size="0.455 0.09 0.1"/></geometry><material name="kuka_orange"><color rgba="0.96 0.47 0.0 1"/></material></visual>
    <collision><origin xyz="0.2275 0 0" rpy="0 0 0"/><geometry><box size="0.455 0.09 0.1"/></geometry></collision>
  </link>
  <link name="link_3">
    <inertial><origin xyz="0.02 0 0.0175"/><mass value="3.0"/><inertia ixx="0.03" iyy="0.03" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.02 0 0.0175" rpy="0 0 0"/><geometry><box size="0.12 0.1 0.1"/></geometry><material name="kuka_orange"><color rgba="0.96 0.47 0.0 1"/></material></visual>
    <collision><origin xyz="0.02 0 0.0175" rpy="0 0 0"/><geometry><box size="0.12 0.1 0.1"/></geometry></collision>
  </link>
  <link name="link_4">
    <inertial><origin xyz="0.21 0 0"/><mass value="2.0"/><inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.21 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.34"/></geometry><material name="kuka_orange"><color rgba="0.96 0.47 0.0 1"/></material></visual>
    <collision><origin xyz="0.21 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.34"/></geometry></collision>
  </link>
  <link name="link_5">
    <inertial><origin xyz="0.04 0 0"/><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.04 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.035" length="0.07"/></geometry><material name="kuka_orange"><color rgba="0.96 0.47 0.0 1"/></material></visual>
    <collision><origin xyz="0.04 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.035" length="0.07"/></geometry></collision>
  </link>
  <link name="link_6">
    <inertial><origin xyz="0.005 0 0"/><mass value="0.2"/><inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.005 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.01"/></geometry><material name="kuka_orange"><color rgba="0.96 0.47 0.0 1"/></material></visual>
    <collision><origin xyz="0.005 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.01"/></geometry></collision>
  </link>
  <joint name="joint_a1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-2.9671" upper="2.9671" effort="300" velocity="6.2832"/>
  </joint>
  <joint name="joint_a2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.3161" upper="0.7854" effort="300" velocity="5.2360"/>
  </joint>
  <joint name="joint_a3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0.455 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.7227" effort="300" velocity="6.2832"/>
  </joint>
  <joint name="joint_a4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-3.2289" upper="3.2289" effort="300" velocity="6.6497"/>
  </joint>
  <joint name="joint_a5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0.42 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="300" velocity="6.7719"/>
  </joint>
  <joint name="joint_a6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-6.1087" upper="6.1087" effort="300" velocity="10.7338"/>
  </joint>
  <link name="tool0">
    <inertial><mass value="0.01"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="link_6-tool0" type="fixed">
    <parent link="link_6"/><child link="tool0"/><origin xyz="0 0 0" rpy="0 1.5708 0"/>
  </joint>
</robot>
