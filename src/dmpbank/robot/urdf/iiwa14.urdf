<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820, kinematics only (no meshes, no inertias), written for dmpbank.

  Source: KUKA Roboter GmbH, "LBR iiwa 7 R800, LBR iiwa 14 R820 Specifications"
  (data sheet / Spez LBR iiwa), axis data and dimensions of the LBR iiwa 14 R820:
  * Link lengths along the arm in the zero (stretched, vertical) configuration:
      base -> A2 (shoulder) 0.36 m  (0.1575 m base -> A1 bearing + 0.2025 m A1 -> A2),
      A2 -> A4 (elbow)      0.42 m  (0.2045 + 0.2155),
      A4 -> A6 (wrist)      0.40 m  (0.1845 + 0.2155),
      A6 -> flange          0.126 m (0.081 + 0.045).
    Joint frames are placed at the usual bearing positions (0.1575 / 0.2025 / 0.2045 / 0.2155 /
    0.1845 / 0.2155 / 0.081 / 0.045 m); only the axis positions matter for the kinematics.
  * Axes in the zero configuration (base frame): A1 +z, A2 +y, A3 +z, A4 -y, A5 +z, A6 +y, A7 +z
    (the KUKA sense of rotation, as in the common ROS descriptions).
  * Range of motion (deg) and maximum speed (deg/s):
      A1 +-170, 85; A2 +-120, 85; A3 +-170, 100; A4 +-120, 75; A5 +-170, 130; A6 +-120, 135;
      A7 +-175, 135.  In rad: 2.9671 / 2.0944 / 3.0543 and 1.4835 / 1.7453 / 1.3090 / 2.2689 /
      2.3562 rad/s.
  * Maximum torques (Nm): A1 320, A2 320, A3 176, A4 176, A5 110, A6 40, A7 40.
  Frames: iiwa_link_0 = robot base, iiwa_link_ee = flange (dmpbank's default end effector).
-->
<robot name="iiwa14">
  <link name="iiwa_link_0"/>
  <link name="iiwa_link_1"/>
  <link name="iiwa_link_2"/>
  <link name="iiwa_link_3"/>
  <link name="iiwa_link_4"/>
  <link name="iiwa_link_5"/>
  <link name="iiwa_link_6"/>
  <link name="iiwa_link_7"/>
  <link name="iiwa_link_ee"/>

  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="1.4835" effort="320"/>
  </joint>
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.2025" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="1.4835" effort="320"/>
  </joint>
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0 0.2045" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="1.7453" effort="176"/>
  </joint>
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="1.3090" effort="176"/>
  </joint>
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0 0.1845" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.2689" effort="110"/>
  </joint>
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="2.3562" effort="40"/>
  </joint>
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543" upper="3.0543" velocity="2.3562" effort="40"/>
  </joint>
  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
</robot>
