<?xml version="1.0"?>
<!--
  widebot: a wider and heavier differential-drive robot written for qnav.

  Frames (REP 103/105): base_link is the centre of the chassis box, 0.105 m above base_footprint
  (its ground projection). The wheel axle is 0.08 m ahead of the chassis centre, so the centre of
  mass is behind the axle and the ball caster at the tail carries it: a centre of mass over the
  axle would tip the robot. The wheel joints are revolute with limits far beyond one turn, and
  their cylinders are laid on their side in the collision origin rather than in the joint.

  Numbers qnav reads from this file (robot frame = ground point under the axle midpoint, which is
  base_link x = 0.08):
    wheel radius 0.06 m, wheel separation 0.36 m, axle height 0.06 m
    footprint x -0.28 .. 0.12, y -0.20 .. 0.20 (0.40 m x 0.40 m), height 0.25 m
    mass 6.0 kg (chassis 4.9, wheels 2 x 0.4, caster 0.1, laser mount 0.05, laser 0.15)
    laser at x 0.04, y 0, z 0.225, yaw 0; wheel speed limit 10 rad/s
-->
<robot name="widebot">
  <material name="body_green">
    <color rgba="0.2 0.5 0.25 1.0"/>
  </material>
  <material name="tyre_black">
    <color rgba="0.05 0.05 0.05 1.0"/>
  </material>
  <material name="steel">
    <color rgba="0.7 0.7 0.72 1.0"/>
  </material>
  <material name="laser_yellow">
    <color rgba="0.95 0.8 0.1 1.0"/>
  </material>

  <link name="base_footprint"/>

  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.105" rpy="0 0 0"/>
  </joint>

  <link name="base_link">
    <!-- Chassis: 0.40 x 0.30 x 0.15 m, 0.03 m above the ground. -->
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.40 0.30 0.15"/>
      </geometry>
      <material name="body_green"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.40 0.30 0.15"/>
      </geometry>
    </collision>
    <!-- A 4.9 kg homogeneous box. -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.9"/>
      <inertia ixx="0.0459375" ixy="0" ixz="0" iyy="0.0745208" iyz="0" izz="0.1020833"/>
    </inertial>
  </link>

  <!-- Wheels: the joint frames keep base_link's orientation and turn about y. -->
  <joint name="left_wheel_joint" type="revolute">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0.08 0.18 -0.045" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-10000" upper="10000" effort="20" velocity="10"/>
  </joint>

  <link name="left_wheel">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.04"/>
      </geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.04"/>
      </geometry>
    </collision>
    <!-- 0.4 kg solid cylinder with its axis along this link's y. -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00041333" ixy="0" ixz="0" iyy="0.00072" iyz="0" izz="0.00041333"/>
    </inertial>
  </link>

  <joint name="right_wheel_joint" type="revolute">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0.08 -0.18 -0.045" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-10000" upper="10000" effort="20" velocity="10"/>
  </joint>

  <link name="right_wheel">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.04"/>
      </geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.06" length="0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00041333" ixy="0" ixz="0" iyy="0.00072" iyz="0" izz="0.00041333"/>
    </inertial>
  </link>

  <!-- Ball caster at the tail, touching the ground. -->
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_link"/>
    <origin xyz="-0.14 0 -0.075" rpy="0 0 0"/>
  </joint>

  <link name="caster_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-05" ixy="0" ixz="0" iyy="3.6e-05" iyz="0" izz="3.6e-05"/>
    </inertial>
  </link>

  <!-- Laser on a small mount at the front of the top plate. -->
  <joint name="laser_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="laser_mount"/>
    <origin xyz="0.12 0 0.085" rpy="0 0 0"/>
  </joint>

  <link name="laser_mount">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.06 0.06 0.02"/>
      </geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.06 0.06 0.02"/>
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.6667e-05" ixy="0" ixz="0" iyy="1.6667e-05" iyz="0" izz="3e-05"/>
    </inertial>
  </link>

  <joint name="laser_joint" type="fixed">
    <parent link="laser_mount"/>
    <child link="laser"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
  </joint>

  <link name="laser">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.05"/>
      </geometry>
      <material name="laser_yellow"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.05"/>
      </geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="6.5e-05" ixy="0" ixz="0" iyy="6.5e-05" iyz="0" izz="6.75e-05"/>
    </inertial>
  </link>
</robot>
