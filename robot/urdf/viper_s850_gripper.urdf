<?xml version="1.0"?>
<!-- Adept Viper s850 with the parallel gripper on its flange. Written by robot/urdf/generate.py; do not edit by hand. -->
<robot name="viper_s850_gripper">
  <material name="viper_grey"><color rgba="0.85 0.85 0.82 1.0"/></material>
  <material name="gripper_dark"><color rgba="0.25 0.25 0.28 1.0"/></material>
  <material name="finger_steel"><color rgba="0.6 0.62 0.65 1.0"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.08" rpy="0.0 0.0 0.0"/>
      <mass value="7"/>
      <inertia ixx="0.0324333333" ixy="0" ixz="0" iyy="0.0324333333" iyz="0" izz="0.035"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.08" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.1" length="0.16"/></geometry>
      <material name="viper_grey"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.08" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.1" length="0.16"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <inertial>
      <origin xyz="0.04506237 0.0 0.294085239" rpy="0.0 0.0 0.0"/>
      <mass value="6.5"/>
      <inertia ixx="0.0420689697" ixy="0" ixz="-0.0119841546" iyy="0.0473474072" iyz="0" izz="0.0346703294"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.2325" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.08" length="0.135"/></geometry>
      <material name="viper_grey"/>
    </visual>
    <visual>
      <origin xyz="0.075 0.0 0.335" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.085" length="0.18"/></geometry>
      <material name="viper_grey"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.2325" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.08" length="0.135"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.075 0.0 0.335" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.085" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="joint_1" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="150" velocity="4.363323129985824"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.1825 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="5.5"/>
      <inertia ixx="0.0099" ixy="0" ixz="0" iyy="0.0660114583" iyz="0" izz="0.0660114583"/>
    </inertial>
    <visual>
      <origin xyz="0.1825 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.06" length="0.365"/></geometry>
      <material name="viper_grey"/>
    </visual>
    <collision>
      <origin xyz="0.1825 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <geometry><cylinder radius="0.06" length="0.365"/></geometry>
    </collision>
  </link>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.075 0.0 0.335" rpy="-1.5707963267948966 0.0 0.0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.3161255787892263" upper="0.7853981633974483" effort="150" velocity="4.363323129985824"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0.047184466 0.018349515 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="3.5"/>
      <inertia ixx="0.0142235158" ixy="-0.00274975493" ixz="0" iyy="0.0151329748" iyz="0" izz="0.0206144194"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.07" length="0.14"/></geometry>
      <material name="viper_grey"/>
    </visual>
    <visual>
      <origin xyz="0.09 0.035 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.06" length="0.21"/></geometry>
      <material name="viper_grey"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.07" length="0.14"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.09 0.035 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.06" length="0.21"/></geometry>
    </collision>
  </link>
  <joint name="joint_3" type="revolute">
    <origin xyz="0.365 0.0 0.0" rpy="0.0 0.0 -3.141592653589793"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5061454830783556" upper="4.468042885105484" effort="75" velocity="4.363323129985824"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0.0 0.0 0.2375" rpy="0.0 0.0 0.0"/>
      <mass value="2.5"/>
      <inertia ixx="0.00869270833" ixy="0" ixz="0" iyy="0.00869270833" iyz="0" izz="0.003125"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.2375" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.05" length="0.185"/></geometry>
      <material name="viper_grey"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.2375" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.05" length="0.185"/></geometry>
    </collision>
  </link>
  <joint name="joint_4" type="revolute">
    <origin xyz="0.09 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.3161255787892263" upper="3.3161255787892263" effort="25" velocity="6.544984694978735"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0014175" ixy="0" ixz="0" iyy="0.0014175" iyz="0" izz="0.001215"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="viper_grey"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
  </link>
  <joint name="joint_5" type="revolute">
    <origin xyz="0.0 0.0 0.405" rpy="1.5707963267948966 0.0 0.0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="25" velocity="6.544984694978735"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0.0 0.0 0.0625" rpy="0.0 0.0 0.0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000150625" ixy="0" ixz="0" iyy="0.000150625" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0625" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.04" length="0.035"/></geometry>
      <material name="viper_grey"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0625" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.04" length="0.035"/></geometry>
    </collision>
  </link>
  <joint name="joint_6" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 -3.141592653589793"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="15" velocity="10.471975511965978"/>
  </joint>
  <link name="tool0">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="1.66666667e-08" ixy="0" ixz="0" iyy="1.66666667e-08" iyz="0" izz="1.66666667e-08"/>
    </inertial>
  </link>
  <joint name="flange" type="fixed">
    <origin xyz="0.0 0.0 0.08" rpy="0.0 0.0 0.0"/>
    <parent link="link_6"/>
    <child link="tool0"/>
  </joint>
  <joint name="gripper_mount" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <parent link="tool0"/>
    <child link="gripper_base"/>
  </joint>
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
