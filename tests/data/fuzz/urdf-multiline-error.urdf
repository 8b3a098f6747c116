<robot name="planar3">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axic xyz="0 0 1"/><limit lower="-3"Fupper="3" effort="1" velocity="1"/></joint>
  <joint name="j1" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="tip"/><origin xyz="0.8 0 0" rpy="0 1.5707></joint>
  <joint n963267948966 0"/><axis xyz="1 1 0"/></joint>
</robot>
