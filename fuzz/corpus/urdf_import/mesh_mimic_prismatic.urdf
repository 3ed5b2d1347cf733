<?xml version="1.0"?>
<robot name="gripper">
  <link name="base"><visual><geometry><mesh filename="package://cube.obj" scale="0.1 0.1 0.1"/></geometry></visual>
    <collision><geometry><mesh filename="cube.obj"/></geometry></collision></link>
  <joint name="a" type="prismatic"><parent link="base"/><child link="left"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/><dynamics damping="0.5"/></joint>
  <link name="left"><inertial><origin rpy="0.1 0.2 0.3"/><mass value="0.1"/><inertia ixx="1e-4" ixy="1e-6" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <collision><geometry><box size="0.01 0.01 0.05"/></geometry></collision></link>
  <joint name="b" type="prismatic"><parent link="base"/><child link="right"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/><mimic joint="a" multiplier="1" offset="0"/></joint>
  <link name="right"/>
  <joint name="tip_joint" type="fixed"><parent link="base"/><child link="tip"/><origin xyz="0 0 0.1"/></joint>
  <link name="tip"/>
</robot>
