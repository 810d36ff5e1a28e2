<?xml version="1.0"?>
<!-- Mitsubishi PA-10 (7-DOF), authored for ambidex from the public dimensions quoted in
     shared/REFERENCE.md (Choreonoid PA10.body / MAGIKS DH): shoulder height 0.315 m, upper arm
     0.45 m, forearm 0.50 m, wrist to flange 0.08 m; axes z x z x z x z from the base; joint
     limits +-177 +-94 +-174 +-137 +-255 +-165 +-255 deg. Roll joints (j3, j5) sit halfway along
     their links; this does not change the kinematics. Zero pose: arm straight along +z.
     Collision shapes are cylinders (treated as capsules by ambidex's collision checker). -->
<robot name="pa10">
  <link name="base_link">
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.1" length="0.1"/></geometry></collision>
  </link>
  <link name="link1">
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.09" length="0.2"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.089233" upper="3.089233" effort="100" velocity="1.0"/>
  </joint>
  <link name="link2">
    <collision><origin xyz="0 0 0.1125"/><geometry><cylinder radius="0.07" length="0.225"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.315" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1.640609" upper="1.640609" effort="100" velocity="1.0"/>
  </joint>
  <link name="link3">
    <collision><origin xyz="0 0 0.1125"/><geometry><cylinder radius="0.065" length="0.225"/></geometry></collision>
  </link>
  <joint name="j3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.225" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.036873" upper="3.036873" effort="100" velocity="1.0"/>
  </joint>
  <link name="link4">
    <collision><origin xyz="0 0 0.125"/><geometry><cylinder radius="0.06" length="0.25"/></geometry></collision>
  </link>
  <joint name="j4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0 0.225" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.391101" upper="2.391101" effort="100" velocity="1.0"/>
  </joint>
  <link name="link5">
    <collision><origin xyz="0 0 0.125"/><geometry><cylinder radius="0.055" length="0.25"/></geometry></collision>
  </link>
  <joint name="j5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.450590" upper="4.450590" effort="100" velocity="1.0"/>
  </joint>
  <link name="link6">
    <collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.05" length="0.08"/></geometry></collision>
  </link>
  <joint name="j6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.879793" upper="2.879793" effort="100" velocity="1.0"/>
  </joint>
  <link name="link7">
    <collision><origin xyz="0 0 0.07"/><geometry><cylinder radius="0.045" length="0.02"/></geometry></collision>
  </link>
  <joint name="j7" type="revolute">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.450590" upper="4.450590" effort="100" velocity="1.0"/>
  </joint>
  <link name="flange"/>
  <joint name="flange_joint" type="fixed">
    <parent link="link7"/><child link="flange"/><origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
</robot>
