<?xml version="1.0"?>
<!--
  diffbot: a small differential-drive robot written for qnav (TurtleBot3-class).

  Frames (REP 103/105): base_footprint is the ground projection of base_link; base_link sits
  0.010 m above the ground with the wheel axle on its y axis at x = 0. The round chassis is
  centred on the axle; the centre of mass is behind it and a ball caster holds the tail up: a
  centre of mass over the axle would tip the robot onto its chassis edge.

  Numbers qnav reads from this file (robot frame = ground point under the axle midpoint):
    wheel radius 0.033 m, wheel separation 0.160 m, axle height 0.033 m
    footprint x -0.100 .. 0.100, y -0.100 .. 0.100 (0.20 m x 0.20 m), round (radius 0.100 m),
    height 0.115 m
    mass 1.32 kg (chassis 1.0, wheels 2 x 0.1, caster 0.02, scanner 0.1)
    base_scan at x -0.020, y 0, z 0.100, yaw 0; wheel speed limit 6.5 rad/s
-->
<robot name="diffbot">
  <material name="chassis_grey">
    <color rgba="0.35 0.35 0.38 1.0"/>
  </material>
  <material name="bumper_orange">
    <color rgba="1.0 0.45 0.05 1.0"/>
  </material>
  <material name="tyre_black">
    <color rgba="0.08 0.08 0.08 1.0"/>
  </material>
  <material name="caster_steel">
    <color rgba="0.75 0.75 0.78 1.0"/>
  </material>
  <material name="scanner_blue">
    <color rgba="0.1 0.25 0.7 1.0"/>
  </material>

  <link name="base_footprint"/>

  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.010" rpy="0 0 0"/>
  </joint>

  <link name="base_link">
    <!-- Chassis: a round shell 0.20 m across and 0.07 m high, centred on the axle, 0.015 m above
         the ground. Wheels, caster and scanner lie inside its outline, so the robot is round
         seen from above (like a TurtleBot) and turns on the spot without sweeping more room. -->
    <visual>
      <origin xyz="0 0 0.040" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.07"/>
      </geometry>
      <material name="chassis_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.040" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.07"/>
      </geometry>
    </collision>
    <!-- Front bumper strip, drawn only: the shell is what touches. -->
    <visual>
      <origin xyz="0.085 0 0.040" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.10 0.02"/>
      </geometry>
      <material name="bumper_orange"/>
    </visual>
    <!-- 1 kg with its centre of mass 0.03 m behind the axle (the battery sits at the back);
         inertia of the homogeneous shell about its own axes. -->
    <inertial>
      <origin xyz="-0.03 0 0.040" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0029083" ixy="0" ixz="0" iyy="0.0029083" iyz="0" izz="0.005"/>
    </inertial>
  </link>

  <!-- Wheels: the joint frame is turned -pi/2 about x so its z axis (the axle) points along
       base_link's +y; positive joint speed drives the robot forward on both sides. -->
  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.08 0.023" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1.0" velocity="6.5"/>
    <dynamics damping="0.01" friction="0.0"/>
  </joint>

  <link name="wheel_left_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.018"/>
      </geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.018"/>
      </geometry>
    </collision>
    <!-- 0.1 kg solid cylinder about its own z (the axle). -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2.9925e-05" ixy="0" ixz="0" iyy="2.9925e-05" iyz="0" izz="5.445e-05"/>
    </inertial>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.08 0.023" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1.0" velocity="6.5"/>
    <dynamics damping="0.01" friction="0.0"/>
  </joint>

  <link name="wheel_right_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.018"/>
      </geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.018"/>
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2.9925e-05" ixy="0" ixz="0" iyy="2.9925e-05" iyz="0" izz="5.445e-05"/>
    </inertial>
  </link>

  <!-- Ball caster 0.08 m behind the axle, touching the ground. -->
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_link"/>
    <origin xyz="-0.08 0 0.0" rpy="0 0 0"/>
  </joint>

  <link name="caster_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="caster_steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="8e-07" ixy="0" ixz="0" iyy="8e-07" iyz="0" izz="8e-07"/>
    </inertial>
  </link>

  <!-- 2D laser scanner on top of the chassis, facing forward. -->
  <joint name="scan_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base_scan"/>
    <origin xyz="-0.02 0 0.09" rpy="0 0 0"/>
  </joint>

  <link name="base_scan">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.035" length="0.03"/>
      </geometry>
      <material name="scanner_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.035" length="0.03"/>
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.8125e-05" ixy="0" ixz="0" iyy="3.8125e-05" iyz="0" izz="6.125e-05"/>
    </inertial>
  </link>
</robot>
