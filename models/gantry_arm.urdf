<?xml version="1.0"?>
<!--
  gantry_arm: a Cartesian gantry with a two-joint wrist, the layout of the common painting
  and dispensing robot (models/README.md). Three prismatic axes carry the wrist: the bridge
  travels along the rails (x), the carriage along the bridge (y), the ram down from the
  carriage (-z); the wrist yaws about the ram (z) and pitches (y), and the end-effector point
  is the tip of the tool (frame "end_effector"), 0.15 m below the pitch axis.

  At q = 0 the bridge is at the rails' x = 0 end, the carriage at the bridge's y = 0 end, the
  ram raised and the tool pointing straight down: the tool tip at (0, 0, 0.775). Travel: x
  [0, 1.2] m, y [0, 0.8] m, ram [0, 0.7] m (tip height 0.775 down to 0.075 m with the tool
  vertical).

  Five joints for the 3D point task: two redundant (the wrist), resolved by the null-space
  posture. Every joint has a <transmission>, so Drake actuates it with the effort limit of
  its <limit> (N for the axes, N m for the wrist). Inertias: solid boxes and cylinders of the
  stated mass and size (models/README.md). No joint damping or friction, no collision geometry
  (as in polystab_arm.urdf).
-->
<robot name="gantry_arm">
  <material name="frame_grey"><color rgba="0.55 0.57 0.60 1"/></material>
  <material name="bridge_yellow"><color rgba="0.95 0.75 0.10 1"/></material>
  <material name="carriage_blue"><color rgba="0.15 0.35 0.75 1"/></material>
  <material name="ram_silver"><color rgba="0.80 0.80 0.82 1"/></material>
  <material name="wrist_black"><color rgba="0.10 0.10 0.10 1"/></material>
  <material name="tool_red"><color rgba="0.80 0.15 0.15 1"/></material>

  <!-- The frame: four 2 m posts and two 1.6 m rails along x at y = -0.35 and y = 1.15,
       welded to the world (its inertia never enters the dynamics). -->
  <link name="base_link">
    <inertial>
      <origin xyz="0.6 0.4 1.0" rpy="0 0 0"/>
      <mass value="150.0"/>
      <inertia ixx="78.125" ixy="0" ixz="0" iyy="82.0" iyz="0" izz="60.125"/>
    </inertial>
    <visual>
      <origin xyz="-0.2 -0.35 1.0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 2.0"/></geometry>
      <material name="frame_grey"/>
    </visual>
    <visual>
      <origin xyz="1.4 -0.35 1.0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 2.0"/></geometry>
      <material name="frame_grey"/>
    </visual>
    <visual>
      <origin xyz="-0.2 1.15 1.0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 2.0"/></geometry>
      <material name="frame_grey"/>
    </visual>
    <visual>
      <origin xyz="1.4 1.15 1.0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 2.0"/></geometry>
      <material name="frame_grey"/>
    </visual>
    <visual>
      <origin xyz="0.6 -0.35 2.04" rpy="0 0 0"/>
      <geometry><box size="1.7 0.08 0.08"/></geometry>
      <material name="frame_grey"/>
    </visual>
    <visual>
      <origin xyz="0.6 1.15 2.04" rpy="0 0 0"/>
      <geometry><box size="1.7 0.08 0.08"/></geometry>
      <material name="frame_grey"/>
    </visual>
  </link>

  <!-- Bridge: a 1.5 m beam across the rails, 30 kg. -->
  <link name="bridge">
    <inertial>
      <origin xyz="0 0.4 0" rpy="0 0 0"/>
      <mass value="30.0"/>
      <inertia ixx="5.68125" ixy="0" ixz="0" iyy="0.09225" iyz="0" izz="5.661"/>
    </inertial>
    <visual>
      <origin xyz="0 0.4 0" rpy="0 0 0"/>
      <geometry><box size="0.12 1.5 0.15"/></geometry>
      <material name="bridge_yellow"/>
    </visual>
  </link>

  <!-- Carriage: runs under the bridge, carries the ram's drive, 8 kg. -->
  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.0333333" ixy="0" ixz="0" iyy="0.0333333" iyz="0" izz="0.0533333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.1"/></geometry>
      <material name="carriage_blue"/>
    </visual>
  </link>

  <!-- Ram: a 0.8 m square tube hanging from the carriage, 6 kg. -->
  <link name="ram">
    <inertial>
      <origin xyz="0 0 -0.4" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.3232" ixy="0" ixz="0" iyy="0.3232" iyz="0" izz="0.0064"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.4" rpy="0 0 0"/>
      <geometry><box size="0.08 0.08 0.8"/></geometry>
      <material name="ram_silver"/>
    </visual>
  </link>

  <!-- Wrist housing: yaws at the ram's foot, carries the pitch motor, 1.5 kg. -->
  <link name="wrist">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00200938" ixy="0" ixz="0" iyy="0.00200938" iyz="0" izz="0.00151875"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry>
      <material name="wrist_black"/>
    </visual>
  </link>

  <!-- Tool: a 0.15 m spray nozzle, 0.8 kg; its tip is the end-effector point. -->
  <link name="tool">
    <inertial>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00158" ixy="0" ixz="0" iyy="0.00158" iyz="0" izz="0.00016"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.15"/></geometry>
      <material name="tool_red"/>
    </visual>
  </link>

  <!-- Massless frame at the end-effector point (the tip of the tool). -->
  <link name="end_effector"/>

  <joint name="x_axis" type="prismatic">
    <parent link="base_link"/>
    <child link="bridge"/>
    <origin xyz="0 0 2.0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="1.2" velocity="1.0" effort="1500"/>
  </joint>

  <joint name="y_axis" type="prismatic">
    <parent link="bridge"/>
    <child link="carriage"/>
    <origin xyz="0 0 -0.125" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.8" velocity="1.0" effort="800"/>
  </joint>

  <joint name="z_axis" type="prismatic">
    <parent link="carriage"/>
    <child link="ram"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.7" velocity="0.8" effort="800"/>
  </joint>

  <joint name="wrist_yaw" type="revolute">
    <parent link="ram"/>
    <child link="wrist"/>
    <origin xyz="0 0 -0.8" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="3.0" effort="30"/>
  </joint>

  <joint name="wrist_pitch" type="revolute">
    <parent link="wrist"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="3.0" effort="20"/>
  </joint>

  <joint name="end_effector_joint" type="fixed">
    <parent link="tool"/>
    <child link="end_effector"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
  </joint>

  <!-- One transmission per joint: without them Drake builds a plant with no actuators. -->
  <transmission name="x_axis_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="x_axis">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="x_axis_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="y_axis_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="y_axis">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="y_axis_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="z_axis_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="z_axis">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="z_axis_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="wrist_yaw_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_yaw">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="wrist_yaw_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="wrist_pitch_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_pitch">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="wrist_pitch_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
</robot>
