<?xml version="1.0"?>
<!-- Kinematic parameters from Universal Robots' published DH table for the UR10e (d1 0.1807,
     a2 -0.6127, a3 -0.57155, d4 0.17415, d5 0.11985, d6 0.11655 m), laid out as
     UniversalRobots/Universal_Robots_ROS2_Description's urdf/ur_macro.xacro lays them out (the
     same chain, fixed frames and axes as ur5e.urdf beside this file); limits from that repository's
     config/ur10e/joint_limits.yaml (commit 8ef39b34648e476d39a14745e9b8101615d8db35: +-360 deg
     position, +-180 deg for elbow_joint; 120 deg/s for the shoulder joints, 180 deg/s for the
     others, written here in rad and rad/s). Nominal kinematics (no per-robot calibration).
     The fourth arm of the tabletop task: it is added through configs alone.
     Kinematics only: no meshes, collision geometry, inertia or dynamics; no gripper. -->
<robot name="ur10e">
  <link name="base_link"/>
  <link name="base_link_inertia"/>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="wrist_3_link"/>
  <link name="flange"/>
  <link name="tool0"/>

  <joint name="base_link-base_link_inertia" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
  </joint>
  <joint name="shoulder_pan_joint" type="revolute">
    <origin xyz="0 0 0.1807" rpy="0 0 0"/>
    <parent link="base_link_inertia"/>
    <child link="shoulder_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330.0" velocity="2.0943951023931953"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330.0" velocity="2.0943951023931953"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <origin xyz="-0.6127 0 0" rpy="0 0 0"/>
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <origin xyz="-0.57155 0 0.17415" rpy="0 0 0"/>
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56.0" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <origin xyz="0 -0.11985 0" rpy="1.5707963267948966 0 0"/>
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56.0" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <origin xyz="0 0.11655 0" rpy="1.5707963267948966 3.141592653589793 3.141592653589793"/>
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56.0" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_3-flange" type="fixed">
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
    <parent link="wrist_3_link"/>
    <child link="flange"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
    <parent link="flange"/>
    <child link="tool0"/>
  </joint>
</robot>
