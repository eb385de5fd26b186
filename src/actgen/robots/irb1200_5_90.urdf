<?xml version="1.0"?>
<!-- ABB IRB 1200-5/0.9, written by actgen from the published kinematic dimensions (ABB product
     specification: reach 901 mm; offsets 399.1/448/42/451/82 mm as in ROS-Industrial's
     abb_irb1200_support) with primitive link shapes and nominal masses. Joint limits and speeds
     from the product specification. Zero pose: upper arm vertical, forearm along +x. -->
<robot name="abb_irb1200_5_90">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.125"/><mass value="10.0"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.125" rpy="0 0 0"/><geometry><cylinder radius="0.1" length="0.25"/></geometry><material name="abb_white"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <collision><origin xyz="0 0 0.125" rpy="0 0 0"/><geometry><cylinder radius="0.1" length="0.25"/></geometry></collision>
  </link>
  <link name="link_1">
    <inertial><origin xyz="0 0 0.32"/><mass value="6.0"/><inertia ixx="0.06" iyy="0.06" izz="0.06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.32" rpy="0 0 0"/><geometry><box size="0.18 0.16 0.15"/></geometry><material name="abb_white"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <collision><origin xyz="0 0 0.32" rpy="0 0 0"/><geometry><box size="0.18 0.16 0.15"/></geometry></collision>
  </link>
  <link name="link_2">
    <inertial><origin xyz="0 0 0.224"/><mass value="5.0"/><inertia ixx="0.05" iyy="0.05" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.224" rpy="0 0 0"/><geometry><box size="0.08 0.1 0.448"/></geometry><material name="abb_white"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <collision><origin xyz="0 0 0.224" rpy="0 0 0"/><geometry><box size="0.08 0.1 0.448"/></geometry></collision>
  </link>
  <link name="link_3">
    <inertial><origin xyz="0.0 0 0.021"/><mass value="3.0"/><inertia ixx="0.03" iyy="0.03" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.0 0 0.021" rpy="0 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry><material name="abb_white"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <collision><origin xyz="0.0 0 0.021" rpy="0 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <link name="link_4">
    <inertial><origin xyz="0.23 0 0"/><mass value="2.0"/><inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.23 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.36"/></geometry><material name="abb_white"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <collision><origin xyz="0.23 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.36"/></geometry></collision>
  </link>
  <link name="link_5">
    <inertial><origin xyz="0.04 0 0"/><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.04 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.035" length="0.07"/></geometry><material name="abb_white"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <collision><origin xyz="0.04 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.035" length="0.07"/></geometry></collision>
  </link>
  <link name="link_6">
    <inertial><origin xyz="0.005 0 0"/><mass value="0.2"/><inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.005 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.01"/></geometry><material name="abb_white"><color rgba="0.92 0.92 0.9 1"/></material></visual>
    <collision><origin xyz="0.005 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.01"/></geometry></collision>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.3991" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="300" velocity="5.0265"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.7453" upper="2.2689" effort="300" velocity="4.1888"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.448" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.4907" upper="1.2217" effort="300" velocity="5.2360"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0.042" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-4.7124" upper="4.7124" effort="300" velocity="6.9813"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0.451 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.2689" upper="2.2689" effort="300" velocity="7.0686"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0.082 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-6.9813" upper="6.9813" effort="300" velocity="10.4720"/>
  </joint>
  <link name="tool0">
    <inertial><mass value="0.01"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/><child link="tool0"/><origin xyz="0 0 0" rpy="0 1.5708 0"/>
  </joint>
</robot>
