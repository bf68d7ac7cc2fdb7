<?xml version="1.0"?>
<!--
  Franka Emika Panda, kinematics only (no meshes, no inertias), written for dmpbank.

  Source: Franka Emika, "Robot and interface specifications", FCI documentation,
  https://frankaemika.github.io/docs/control_parameters.html
  * Denavit-Hartenberg parameters (Craig's modified convention), a / d in metres, alpha in rad:
      joint1: a=0       d=0.333 alpha=0
      joint2: a=0       d=0     alpha=-pi/2
      joint3: a=0       d=0.316 alpha=pi/2
      joint4: a=0.0825  d=0     alpha=pi/2
      joint5: a=-0.0825 d=0.384 alpha=-pi/2
      joint6: a=0       d=0     alpha=pi/2
      joint7: a=0.088   d=0     alpha=pi/2
      flange: a=0       d=0.107 alpha=0
    Each joint origin below is Rot_x(alpha) Trans_x(a) Trans_z(d), i.e.
    xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0), rotation about the local z axis.
  * Joint position limits q_min / q_max (rad) and velocity limits dq_max (rad/s):
      q_max  =  2.8973  1.7628  2.8973 -0.0698  2.8973  3.7525  2.8973
      q_min  = -2.8973 -1.7628 -2.8973 -3.0718 -2.8973 -0.0175 -2.8973
      dq_max =  2.1750  2.1750  2.1750  2.1750  2.6100  2.6100  2.6100
    Effort limits (Nm): 87 for joints 1-4, 12 for joints 5-7.
  * Franka Hand: flange -> hand rotated by -pi/4 about z; hand -> TCP 0.1034 m along z.
  Frames: panda_link0 = robot base, panda_link8 = flange (dmpbank's default end effector).
-->
<robot name="panda">
  <link name="panda_link0"/>
  <link name="panda_link1"/>
  <link name="panda_link2"/>
  <link name="panda_link3"/>
  <link name="panda_link4"/>
  <link name="panda_link5"/>
  <link name="panda_link6"/>
  <link name="panda_link7"/>
  <link name="panda_link8"/>
  <link name="panda_hand"/>
  <link name="panda_hand_tcp"/>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.1750" effort="87"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.1750" effort="87"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.1750" effort="87"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.1750" effort="87"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.6100" effort="12"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.6100" effort="12"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.6100" effort="12"/>
  </joint>
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>
  <joint name="panda_hand_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>
</robot>
