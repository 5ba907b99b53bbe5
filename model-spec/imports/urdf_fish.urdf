<?xml version="1.0"?>
<!-- A small carangiform robot fish as a CAD tool would export it: a hull
     with its battery fixed inside, a peduncle link and a caudal fin, each
     turned about its z axis by a servo. Written for boxfish's import
     example (model-spec/imports/README.md); MIT OR Apache-2.0. -->
<robot name="urdf_fish">
  <link name="hull">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="6.667e-4" ixy="0" ixz="0" iyy="3.093e-3" iyz="0" izz="2.907e-3"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.06 0.08"/></geometry>
    </visual>
  </link>
  <link name="battery">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="6.5e-5" ixy="0" ixz="0" iyy="1.25e-4" iyz="0" izz="1.3e-4"/>
    </inertial>
  </link>
  <link name="peduncle">
    <inertial>
      <origin xyz="-0.03 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="7.08e-6" ixy="0" ixz="0" iyy="2.17e-5" iyz="0" izz="1.54e-5"/>
    </inertial>
    <visual>
      <origin xyz="-0.03 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.01 0.04"/></geometry>
    </visual>
  </link>
  <link name="caudal_fin">
    <inertial>
      <origin xyz="-0.03 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1.0673e-5" ixy="0" ixz="0" iyy="1.6667e-5" iyz="0" izz="6.007e-6"/>
    </inertial>
    <visual>
      <origin xyz="-0.03 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.002 0.08"/></geometry>
    </visual>
  </link>
  <joint name="battery_mount" type="fixed">
    <parent link="hull"/>
    <child link="battery"/>
    <origin xyz="0.03 0 0.01" rpy="0 0 0"/>
  </joint>
  <joint name="theta_1" type="revolute">
    <parent link="hull"/>
    <child link="peduncle"/>
    <origin xyz="-0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="0.5" velocity="8"/>
  </joint>
  <joint name="theta_2" type="revolute">
    <parent link="peduncle"/>
    <child link="caudal_fin"/>
    <origin xyz="-0.06 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="0.5" velocity="8"/>
  </joint>
</robot>
