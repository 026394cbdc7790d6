<?xml version="1.0"?>
<!--
  adaptbench 3-DOF arm (papers 000/001 setting): a column carries a shoulder whose joint 1
  pitches the arm up and down (axis y); joints 2 and 3 swing it left and right (axes z of their
  links). Links are solid aluminium-like cylinders along x: inertias are those of uniform rods
  (Ixx = m r^2 / 2, Iyy = Izz = m (3 r^2 + L^2) / 12, about the centre of mass).
  Joint friction is the unmodelled effect a learned model must pick up.
-->
<robot name="arm3_unlimited">
  <link name="base"/>

  <joint name="shoulder_pitch" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="1e9" velocity="6"/>
    <dynamics damping="0.05" friction="0.1"/>
  </joint>
  <link name="upper_arm">
    <!-- L = 0.4 m, r = 0.04 m, m = 2.0 kg -->
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0016" ixy="0" ixz="0" iyy="0.0274667" iyz="0" izz="0.0274667"/>
    </inertial>
  </link>

  <joint name="elbow_yaw" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="1e9" velocity="6"/>
    <dynamics damping="0.04" friction="0.08"/>
  </joint>
  <link name="forearm">
    <!-- L = 0.4 m, r = 0.035 m, m = 1.5 kg -->
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.000919" ixy="0" ixz="0" iyy="0.0204594" iyz="0" izz="0.0204594"/>
    </inertial>
  </link>

  <joint name="wrist_yaw" type="revolute">
    <parent link="forearm"/>
    <child link="hand"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="1e9" velocity="6"/>
    <dynamics damping="0.03" friction="0.05"/>
  </joint>
  <link name="hand">
    <!-- L = 0.3 m, r = 0.03 m, m = 1.0 kg -->
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00045" ixy="0" ixz="0" iyy="0.007725" iyz="0" izz="0.007725"/>
    </inertial>
  </link>

  <!-- the tool point, where payloads sit by default -->
  <joint name="tool_mount" type="fixed">
    <parent link="hand"/>
    <child link="tool"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
