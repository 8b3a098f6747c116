<?xml version="1.0"?>
<!--
  A 7-joint serial arm with the geometry of the KUKA LBR iiwa 14 R820 in standard DH
  (d1 = 0.36, d3 = 0.42, d5 = 0.40, d7 = 0.126, a = 0, twists -pi/2, pi/2, pi/2, -pi/2,
  -pi/2, pi/2, 0), written as URDF joints: joint i+1's origin is DH row i's Tz(d) Rx(alpha).
  The 0.36 m of the first row is split as 0.1575 below joint a1 and 0.2025 above it, as in
  the manufacturer's link frames; translations along z commute with the rotation about z.
  A fixed mount joint, a fixed flange joint and a fixed tool joint fold into neighbouring
  transforms, and two branches (a camera and a cooling fan) are not on the base-to-tool path.
-->
<robot name="arm7">
  <link name="world"/>
  <link name="link0"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="link4"/>
  <link name="link5"/>
  <link name="link6"/>
  <link name="link7"/>
  <link name="flange"/>
  <link name="tool0"/>
  <link name="camera_link"/>
  <link name="fan_link"/>

  <joint name="world_mount" type="fixed">
    <parent link="world"/>
    <child link="link0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="a1" type="revolute">
    <parent link="link0"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320" velocity="1.48"/>
  </joint>
  <joint name="a2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.2025" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320" velocity="1.48"/>
  </joint>
  <joint name="a3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.75"/>
  </joint>
  <joint name="a4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.42" rpy="1.570796326794897 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.31"/>
  </joint>
  <joint name="a5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.27"/>
  </joint>
  <joint name="a6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.40" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="2.36"/>
  </joint>
  <joint name="a7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="2.36"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="link7"/>
    <child link="flange"/>
    <origin xyz="0 0 0.126" rpy="0 0 0"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="camera_mount" type="fixed">
    <parent link="link4"/>
    <child link="camera_link"/>
    <origin xyz="0.05 0 0.1" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="fan" type="continuous">
    <parent link="link0"/>
    <child link="fan_link"/>
    <origin xyz="-0.1 0 0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
</robot>
