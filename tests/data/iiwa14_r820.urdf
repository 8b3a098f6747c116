<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820: kinematics and joint limits only (no meshes, no inertias), written
  for kinsym from the manufacturer's published data. Base link: iiwa_link_0; tip link (the
  centre of the output flange): iiwa_link_ee.

  Sources of the numbers:
  * Lengths, from KUKA's data sheet and specification of the LBR iiwa 14 R820 (dimensions
    drawing): 0.36 m from the mounting surface of the base to the axis of A2 (the shoulder),
    0.42 m from A2 to A4 (the elbow), 0.40 m from A4 to A6 (the wrist) and 0.126 m from A6 to
    the mounting face of the output flange. A1, A3, A5 and A7 lie on the arm's centre line;
    A2, A4 and A6 cross it at right angles. (The "820" of the name is 0.42 + 0.40.)
  * Position limits, from the same data sheet's axis data: A1, A3, A5 +/-170 deg; A2, A4, A6
    +/-120 deg; A7 +/-175 deg, written below in radians (deg * pi / 180, to the nearest
    double).
  * Effort (maximum torque, N m) and velocity (maximum axis speed, rad/s) are those of the
    same data sheet's axis table (320, 320, 176, 176, 110, 40, 40 N m; 85, 85, 100, 75, 130,
    135, 135 deg/s). kinsym does not use them; they are here because URDF requires them.
  * Positive rotation directions: A2 and A6 about +y, A4 about -y of the base frame in the
    zero (upright) position, A1, A3, A5 and A7 about +z. These are the signs of the standard
    DH table of the kinsym preset `iiwa7` (alpha = -pi/2, pi/2, pi/2, -pi/2, -pi/2, pi/2, 0),
    which tests/arms.rs checks this file against.

  Frames: in the zero position the arm stands straight up, and every link frame is parallel
  to the base frame (x forward, z up along the arm). Each link frame sits on the arm's centre
  line at the point its joint's axis crosses it: link 1 at the base, links 2 and 3 at the
  shoulder, 4 and 5 at the elbow, 6 and 7 at the wrist. These are kinematic frames, not the
  housings' (so every offset below is one of the four published lengths); frames along one
  joint axis give the same motion wherever on the axis they sit.
-->
<robot name="iiwa14_r820">
  <link name="iiwa_link_0"/>
  <link name="iiwa_link_1"/>
  <link name="iiwa_link_2"/>
  <link name="iiwa_link_3"/>
  <link name="iiwa_link_4"/>
  <link name="iiwa_link_5"/>
  <link name="iiwa_link_6"/>
  <link name="iiwa_link_7"/>
  <link name="iiwa_link_ee"/>

  <!-- A1: about the vertical centre line, through the centre of the base. Limit +/-170 deg,
       320 N m, 85 deg/s (data sheet). -->
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320" velocity="1.4835298641951802"/>
  </joint>
  <!-- A2: the shoulder, 0.36 m above the mounting surface (data sheet). Limit +/-120 deg,
       320 N m, 85 deg/s. -->
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.36" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320" velocity="1.4835298641951802"/>
  </joint>
  <!-- A3: along the upper arm, through the shoulder. Limit +/-170 deg, 176 N m,
       100 deg/s. -->
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.7453292519943295"/>
  </joint>
  <!-- A4: the elbow, 0.42 m above A2 (data sheet). Limit +/-120 deg, 176 N m, 75 deg/s. -->
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.42" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.3089969389957472"/>
  </joint>
  <!-- A5: along the forearm, through the elbow. Limit +/-170 deg, 110 N m, 130 deg/s. -->
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.2689280275926285"/>
  </joint>
  <!-- A6: the wrist, 0.40 m above A4 (data sheet). Limit +/-120 deg, 40 N m, 135 deg/s. -->
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.40" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="2.356194490192345"/>
  </joint>
  <!-- A7: the flange axis, through the wrist. Limit +/-175 deg, 40 N m, 135 deg/s. -->
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="2.356194490192345"/>
  </joint>
  <!-- The output flange's mounting face, 0.126 m beyond A6 along A7 (data sheet). -->
  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin xyz="0 0 0.126" rpy="0 0 0"/>
  </joint>
</robot>
