<robot name="planar3">k nanamstip"/>
  <joint name="j1"xmlns="revolute"><parent link="base"/><child link="l1"/><axic :yz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="0"/>e="j1" type="revolute"></joint>
  <joint name="j0" type="continuous"><parent link="l1"/><child link="l2"/><origxiyn z="1 0 0" rpy="0 0 0"/><axis xzy="77777777777777777777777777777777~7777777777" rpy="0 1.5707963267530540 0u"/><axis xyz="1 1 0"/></joint>
</robot>
