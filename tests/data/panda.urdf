<?xml version="1.0"?>
<!--
  Franka Emika Panda: kinematics and joint limits only (no meshes, no inertias, no hand),
  written for kinsym from the manufacturer's published parameters. Base link: panda_link0;
  tip link (the flange): panda_link8.

  Sources of the numbers: the Franka Control Interface documentation, page "Robot and
  interface specifications" (frankaemika.github.io/docs/control_parameters.html):
  * its Denavit-Hartenberg table, in Craig's modified convention
    (T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)):

      joint    a (m)     d (m)   alpha (rad)
      1        0         0.333   0
      2        0         0       -pi/2
      3        0         0.316   pi/2
      4        0.0825    0       pi/2
      5        -0.0825   0.384   -pi/2
      6        0         0       pi/2
      7        0.088     0       pi/2
      flange   0         0.107   0

  * its joint limits (q_min, q_max, rad): q1, q3, q5, q7 +/-2.8973; q2 +/-1.7628;
    q4 -3.0718 ... -0.0698; q6 -0.0175 ... 3.7525;
  * its torque limits (tau_max, N m: 87 for joints 1-4, 12 for 5-7) and joint velocity limits
    (dq_max, rad/s: 2.1750 for joints 1-4, 2.6100 for 5-7), as effort and velocity; kinsym
    does not use them, URDF requires them.

  Each row of the table becomes one joint: Rx(alpha) Tx(a) Tz(d) is a URDF origin with
  xyz = Rx(alpha) (a, 0, d) = (a, -d sin(alpha), d cos(alpha)) and rpy = (alpha, 0, 0),
  followed by the rotation about z (Rz(theta) and Tz(d) commute). Link i's frame is DH
  frame i, and link 8's is the flange frame. The 1.5707963267948966 below is pi/2 rounded to
  the nearest double; kinsym reads it as an exact quarter turn.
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

  <!-- Row 1: a = 0, d = 0.333, alpha = 0. Limit +/-2.8973, 87 N m, 2.1750 rad/s. -->
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <!-- Row 2: a = 0, d = 0, alpha = -pi/2. Limit +/-1.7628, 87 N m, 2.1750 rad/s. -->
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.1750"/>
  </joint>
  <!-- Row 3: a = 0, d = 0.316, alpha = pi/2: xyz = (0, -0.316, 0). Limit +/-2.8973,
       87 N m, 2.1750 rad/s. -->
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <!-- Row 4: a = 0.0825, d = 0, alpha = pi/2. Limit -3.0718 ... -0.0698, 87 N m,
       2.1750 rad/s. -->
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.1750"/>
  </joint>
  <!-- Row 5: a = -0.0825, d = 0.384, alpha = -pi/2: xyz = (-0.0825, 0.384, 0). Limit
       +/-2.8973, 12 N m, 2.6100 rad/s. -->
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <!-- Row 6: a = 0, d = 0, alpha = pi/2. Limit -0.0175 ... 3.7525, 12 N m,
       2.6100 rad/s. -->
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.6100"/>
  </joint>
  <!-- Row 7: a = 0.088, d = 0, alpha = pi/2. Limit +/-2.8973, 12 N m, 2.6100 rad/s. -->
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <!-- Flange row: a = 0, d = 0.107, alpha = 0. -->
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
</robot>
