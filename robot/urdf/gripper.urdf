<?xml version="1.0"?>
<!-- Parallel-plate gripper, opening 0..0.05 m, tcp 0.12 m out of the flange. Written by robot/urdf/generate.py; do not edit by hand. -->
<robot name="parallel_gripper">
  <material name="viper_grey"><color rgba="0.85 0.85 0.82 1.0"/></material>
  <material name="gripper_dark"><color rgba="0.25 0.25 0.28 1.0"/></material>
  <material name="finger_steel"><color rgba="0.6 0.62 0.65 1.0"/></material>
  <link name="gripper_base">
    <inertial>
      <origin xyz="0.0 0.0 0.035" rpy="0.0 0.0 0.0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000620833333" ixy="0" ixz="0" iyy="0.000308333333" iyz="0" izz="0.000520833333"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.035" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.05 0.1 0.07"/></geometry>
      <material name="gripper_dark"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.035" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.05 0.1 0.07"/></geometry>
    </collision>
  </link>
  <link name="tcp">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="1.66666667e-08" ixy="0" ixz="0" iyy="1.66666667e-08" iyz="0" izz="1.66666667e-08"/>
    </inertial>
  </link>
  <joint name="tcp_joint" type="fixed">
    <origin xyz="0.0 0.0 0.12" rpy="0.0 0.0 0.0"/>
    <parent link="gripper_base"/>
    <child link="tcp"/>
  </joint>
  <link name="finger_left">
    <inertial>
      <origin xyz="0.0 0.004 0.105" rpy="0.0 0.0 0.0"/>
      <mass value="0.04"/>
      <inertia ixx="1.65466667e-05" ixy="0" ixz="0" iyy="1.76666667e-05" iyz="0" izz="1.54666667e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.004 0.105" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.02 0.008 0.07"/></geometry>
      <material name="finger_steel"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.004 0.105" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.02 0.008 0.07"/></geometry>
    </collision>
  </link>
  <joint name="finger_left_joint" type="prismatic">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <parent link="gripper_base"/>
    <child link="finger_left"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.025" effort="20" velocity="0.05"/>
  </joint>
  <link name="finger_right">
    <inertial>
      <origin xyz="0.0 -0.004 0.105" rpy="0.0 0.0 0.0"/>
      <mass value="0.04"/>
      <inertia ixx="1.65466667e-05" ixy="0" ixz="0" iyy="1.76666667e-05" iyz="0" izz="1.54666667e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 -0.004 0.105" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.02 0.008 0.07"/></geometry>
      <material name="finger_steel"/>
    </visual>
    <collision>
      <origin xyz="0.0 -0.004 0.105" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.02 0.008 0.07"/></geometry>
    </collision>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <parent link="gripper_base"/>
    <child link="finger_right"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.025" effort="20" velocity="0.05"/>
  </joint>
</robot>
