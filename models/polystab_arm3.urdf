<?xml version="1.0"?>
<!--
  polystab_arm3: the 3-joint variant of polystab_arm (models/README.md), written the way
  robot descriptions in the wild often are, to exercise polystab_drake's support for them:
  no <transmission> elements (polystab_drake actuates every joint, effort limits from
  <limit>), a continuous (unlimited) base joint, and the wrist a fixed joint: a tool.

  Joint 1 yaws about the vertical z axis; joints 2 and 3 pitch about parallel horizontal
  (link-frame y) axes. At q = 0 every link points straight up (+z). The end-effector point
  is the tip of the tool (frame "end_effector"). The 3D point task takes all three joints:
  no redundancy.

  Every parameter is documented, with its derivation, in models/README.md. Inertias are those
  of solid cylinders of the stated mass and size, plus a motor (a solid cylinder about the
  joint axis) at the distal end of links 2 and 3, combined with the parallel-axis theorem.

  Deliberately absent:
  - joint damping and friction (<dynamics>): friction is modelled separately (LuGre), and
    the feedback linearization must cancel this model exactly;
  - collision geometry: the experiments have no contact, and overlapping geometry of
    non-adjacent links would add contact forces the controller does not model;
  - a joint to "world": polystab_drake.arm.AddArm welds base_link to the world.
-->
<robot name="polystab_arm3">
  <material name="pedestal_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="turret_blue"><color rgba="0.15 0.35 0.75 1"/></material>
  <material name="upper_arm_orange"><color rgba="0.95 0.55 0.10 1"/></material>
  <material name="forearm_green"><color rgba="0.20 0.65 0.30 1"/></material>
  <material name="wrist_red"><color rgba="0.80 0.15 0.15 1"/></material>
  <material name="motor_black"><color rgba="0.10 0.10 0.10 1"/></material>

  <!-- Pedestal: 0.20 m tall, welded to the world. Its inertia never enters the dynamics. -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0246667" ixy="0" ixz="0" iyy="0.0246667" iyz="0" izz="0.016"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.20"/></geometry>
      <material name="pedestal_grey"/>
    </visual>
  </link>

  <!-- Turret: yaws on the pedestal, carries the shoulder (joint 2) motor. -->
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00346667" ixy="0" ixz="0" iyy="0.00346667" iyz="0" izz="0.0036"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.10"/></geometry>
      <material name="turret_blue"/>
    </visual>
  </link>

  <!-- Upper arm: 0.30 m, 1.5 kg tube + 0.6 kg elbow motor at its distal end. -->
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.192857" rpy="0 0 0"/>
      <mass value="2.1"/>
      <inertia ixx="0.0216504" ixy="0" ixz="0" iyy="0.0217104" iyz="0" izz="0.001095"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.30"/></geometry>
      <material name="upper_arm_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.30" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.06"/></geometry>
      <material name="motor_black"/>
    </visual>
  </link>

  <!-- Forearm: 0.25 m, 0.5 kg tube + 0.3 kg wrist motor at its distal end. -->
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.171875" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00571385" ixy="0" ixz="0" iyy="0.00571885" iyz="0" izz="0.00023"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.25"/></geometry>
      <material name="forearm_green"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.25" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
      <material name="motor_black"/>
    </visual>
  </link>

  <!-- Wrist link: 0.09 m, 0.2 kg; its tip is the end-effector point. -->
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00014625" ixy="0" ixz="0" iyy="0.00014625" iyz="0" izz="2.25e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.09"/></geometry>
      <material name="wrist_red"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><sphere radius="0.012"/></geometry>
      <material name="motor_black"/>
    </visual>
  </link>

  <!-- Massless frame at the end-effector point (the tip of the wrist link). -->
  <link name="end_effector"/>

  <joint name="joint1" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="2.5" effort="40"/>
  </joint>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.10" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="2.5" effort="40"/>
  </joint>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="3.0" effort="15"/>
  </joint>

  <joint name="joint4" type="fixed">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
  </joint>

  <joint name="end_effector_joint" type="fixed">
    <parent link="link4"/>
    <child link="end_effector"/>
    <origin xyz="0 0 0.09" rpy="0 0 0"/>
  </joint>
</robot>
