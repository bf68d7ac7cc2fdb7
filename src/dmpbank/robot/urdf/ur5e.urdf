<?xml version="1.0"?>
<!--
  Universal Robots UR5e, kinematics only (no meshes, no inertias), written for dmpbank.

  Source: Universal Robots, "DH parameters for calculations of kinematics and dynamics"
  (https://www.universal-robots.com/articles/ur/application-installation/
  dh-parameters-for-calculations-of-kinematics-and-dynamics/) and the UR5e technical
  specifications.
  * Standard DH parameters of the UR5e (metres, rad):
      joint1: d1=0.1625  a1=0        alpha1=pi/2
      joint2: d2=0       a2=-0.425   alpha2=0
      joint3: d3=0       a3=-0.3922  alpha3=0
      joint4: d4=0.1333  a4=0        alpha4=pi/2
      joint5: d5=0.0997  a5=0        alpha5=-pi/2
      joint6: d6=0.0996  a6=0        alpha6=0
    Joint i's origin below is Trans_x(a_{i-1}) Rot_x(alpha_{i-1}) Trans_z(d_i), i.e.
    xyz = (a_{i-1}, -d_i sin(alpha_{i-1}), d_i cos(alpha_{i-1})), rpy = (alpha_{i-1}, 0, 0),
    rotation about the local z axis, so joint angles are the controller's (DH theta_i).
  * Working range: +-360 deg on every joint; maximum speed 180 deg/s (3.1416 rad/s) on every
    joint. The elbow is limited to +-180 deg (+-pi) here, as in Universal Robots' ROS
    description, because the forearm collides with the upper arm beyond that.
  * Joint torques (Nm): 150 (joints 1-3), 28 (joints 4-6).
  Frames: base = the DH base frame (the controller's Base feature; Universal Robots' ROS
  description calls it "base" and has a base_link rotated by pi about z), tool0 = the flange,
  z out of the flange (the controller's tool flange frame, dmpbank's default end effector).
-->
<robot name="ur5e">
  <link name="base"/>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="wrist_3_link"/>
  <link name="tool0"/>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1625" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0.1333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.0997 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0996 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <joint name="wrist_3_tool0" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
