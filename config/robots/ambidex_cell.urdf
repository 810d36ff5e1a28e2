<?xml version="1.0"?>
<!-- The ambidex bimanual cell: two ceiling-mounted PA-10 arms (config/robots/pa10.urdf) with
     Shadow hands (shadow_hand_right/left.urdf) in a humanoid arrangement like the seed's Fig. 1,
     hanging from a beam of the frame above a table. World frame: origin on the table top, x away
     from the robot towards the person, y to the robot's left, z up. Each arm's base is mounted
     upside down (z down) 1.1 m above the table, 0.4 m either side of the centre; each hand's
     forearm is fixed to its arm's flange. The security box and the hand-over pose are in
     config/cell_geometry.yaml. Generated from the same dimensions as the single-robot files. -->
<robot name="ambidex_cell">
  <link name="world"/>
  <link name="table">
    <collision><origin xyz="0.65 0 -0.025"/><geometry><box size="0.9 1.2 0.05"/></geometry></collision>
  </link>
  <link name="frame">
    <collision><origin xyz="-0.25 -0.9 0.3" rpy="0 0 0"/><geometry><cylinder radius="0.03" length="2.1"/></geometry></collision>
    <collision><origin xyz="-0.25 0.9 0.3" rpy="0 0 0"/><geometry><cylinder radius="0.03" length="2.1"/></geometry></collision>
    <collision><origin xyz="1.25 -0.9 0.3" rpy="0 0 0"/><geometry><cylinder radius="0.03" length="2.1"/></geometry></collision>
    <collision><origin xyz="1.25 0.9 0.3" rpy="0 0 0"/><geometry><cylinder radius="0.03" length="2.1"/></geometry></collision>
    <collision><origin xyz="0.5 -0.9 1.35" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.03" length="1.5"/></geometry></collision>
    <collision><origin xyz="0.5 0.9 1.35" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.03" length="1.5"/></geometry></collision>
    <collision><origin xyz="-0.25 0 1.35" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.03" length="1.8"/></geometry></collision>
    <collision><origin xyz="1.25 0 1.35" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.03" length="1.8"/></geometry></collision>
    <collision><origin xyz="0 0 1.2" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.05" length="1.8"/></geometry></collision>
  </link>
  <joint name="table_joint" type="fixed">
    <parent link="world"/><child link="table"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="frame_joint" type="fixed">
    <parent link="world"/><child link="frame"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="right_base_link">
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.1" length="0.1"/></geometry></collision>
  </link>
  <link name="right_link1">
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.09" length="0.2"/></geometry></collision>
  </link>
  <joint name="right_j1" type="revolute">
    <parent link="right_base_link"/><child link="right_link1"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.089233" upper="3.089233" effort="100" velocity="1.0"/>
  </joint>
  <link name="right_link2">
    <collision><origin xyz="0 0 0.1125"/><geometry><cylinder radius="0.07" length="0.225"/></geometry></collision>
  </link>
  <joint name="right_j2" type="revolute">
    <parent link="right_link1"/><child link="right_link2"/>
    <origin xyz="0 0 0.315" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1.640609" upper="1.640609" effort="100" velocity="1.0"/>
  </joint>
  <link name="right_link3">
    <collision><origin xyz="0 0 0.1125"/><geometry><cylinder radius="0.065" length="0.225"/></geometry></collision>
  </link>
  <joint name="right_j3" type="revolute">
    <parent link="right_link2"/><child link="right_link3"/>
    <origin xyz="0 0 0.225" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.036873" upper="3.036873" effort="100" velocity="1.0"/>
  </joint>
  <link name="right_link4">
    <collision><origin xyz="0 0 0.125"/><geometry><cylinder radius="0.06" length="0.25"/></geometry></collision>
  </link>
  <joint name="right_j4" type="revolute">
    <parent link="right_link3"/><child link="right_link4"/>
    <origin xyz="0 0 0.225" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.391101" upper="2.391101" effort="100" velocity="1.0"/>
  </joint>
  <link name="right_link5">
    <collision><origin xyz="0 0 0.125"/><geometry><cylinder radius="0.055" length="0.25"/></geometry></collision>
  </link>
  <joint name="right_j5" type="revolute">
    <parent link="right_link4"/><child link="right_link5"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.450590" upper="4.450590" effort="100" velocity="1.0"/>
  </joint>
  <link name="right_link6">
    <collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.05" length="0.08"/></geometry></collision>
  </link>
  <joint name="right_j6" type="revolute">
    <parent link="right_link5"/><child link="right_link6"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.879793" upper="2.879793" effort="100" velocity="1.0"/>
  </joint>
  <link name="right_link7">
    <collision><origin xyz="0 0 0.07"/><geometry><cylinder radius="0.045" length="0.02"/></geometry></collision>
  </link>
  <joint name="right_j7" type="revolute">
    <parent link="right_link6"/><child link="right_link7"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.450590" upper="4.450590" effort="100" velocity="1.0"/>
  </joint>
  <link name="right_flange"/>
  <joint name="right_flange_joint" type="fixed">
    <parent link="right_link7"/><child link="right_flange"/><origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
  <joint name="right_mount" type="fixed">
    <parent link="world"/><child link="right_base_link"/>
    <origin xyz="0 -0.4 1.1" rpy="3.141592654 0 0"/>
  </joint>
  <link name="right_forearm">
    <collision><origin xyz="0 0 0.095" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.19"/></geometry></collision>
  </link>
  <link name="right_wrist"/>
  <link name="right_palm">
    <collision><origin xyz="0 -0.005 0.05" rpy="0 0 0"/><geometry><box size="0.09 0.03 0.1"/></geometry></collision>
  </link>
  <link name="right_FFknuckle"/>
  <link name="right_FFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="right_FFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="right_FFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="right_FFtip"/>
  <link name="right_MFknuckle"/>
  <link name="right_MFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="right_MFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="right_MFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="right_MFtip"/>
  <link name="right_RFknuckle"/>
  <link name="right_RFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="right_RFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="right_RFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="right_RFtip"/>
  <link name="right_LFmetacarpal"/>
  <link name="right_LFknuckle"/>
  <link name="right_LFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="right_LFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="right_LFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="right_LFtip"/>
  <link name="right_THbase"/>
  <link name="right_THproximal">
    <collision><origin xyz="0 0 0.019" rpy="0 0 0"/><geometry><cylinder radius="0.012" length="0.038"/></geometry></collision>
  </link>
  <link name="right_THhub"/>
  <link name="right_THmiddle">
    <collision><origin xyz="0 0 0.016" rpy="0 0 0"/><geometry><cylinder radius="0.011" length="0.032"/></geometry></collision>
  </link>
  <link name="right_THdistal">
    <collision><origin xyz="0 0 0.00875" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.0175"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <link name="right_THtip"/>
  <link name="right_grasp"/>
  <joint name="right_WRJ2" type="revolute">
    <parent link="right_forearm"/><child link="right_wrist"/>
    <origin xyz="0 0 0.213" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.523599" upper="0.174533" effort="2" velocity="2"/>
  </joint>
  <joint name="right_WRJ1" type="revolute">
    <parent link="right_wrist"/><child link="right_palm"/>
    <origin xyz="0 0 0.034" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.698132" upper="0.488692" effort="2" velocity="2"/>
  </joint>
  <joint name="right_FFJ4" type="revolute">
    <parent link="right_palm"/><child link="right_FFknuckle"/>
    <origin xyz="0.033 0 0.095" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="right_FFJ3" type="revolute">
    <parent link="right_FFknuckle"/><child link="right_FFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="right_FFJ2" type="revolute">
    <parent link="right_FFproximal"/><child link="right_FFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="right_FFJ1" type="revolute">
    <parent link="right_FFmiddle"/><child link="right_FFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="right_FFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="right_FFtip_joint" type="fixed">
    <parent link="right_FFdistal"/><child link="right_FFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="right_MFJ4" type="revolute">
    <parent link="right_palm"/><child link="right_MFknuckle"/>
    <origin xyz="0.011 0 0.099" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="right_MFJ3" type="revolute">
    <parent link="right_MFknuckle"/><child link="right_MFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="right_MFJ2" type="revolute">
    <parent link="right_MFproximal"/><child link="right_MFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="right_MFJ1" type="revolute">
    <parent link="right_MFmiddle"/><child link="right_MFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="right_MFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="right_MFtip_joint" type="fixed">
    <parent link="right_MFdistal"/><child link="right_MFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="right_RFJ4" type="revolute">
    <parent link="right_palm"/><child link="right_RFknuckle"/>
    <origin xyz="-0.011 0 0.095" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="right_RFJ3" type="revolute">
    <parent link="right_RFknuckle"/><child link="right_RFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="right_RFJ2" type="revolute">
    <parent link="right_RFproximal"/><child link="right_RFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="right_RFJ1" type="revolute">
    <parent link="right_RFmiddle"/><child link="right_RFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="right_RFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="right_RFtip_joint" type="fixed">
    <parent link="right_RFdistal"/><child link="right_RFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="right_LFJ5" type="revolute">
    <parent link="right_palm"/><child link="right_LFmetacarpal"/>
    <origin xyz="-0.033 0 0.02071" rpy="0 0 0"/><axis xyz="0.5736 0 0.8192"/>
    <limit lower="0.000000" upper="0.785398" effort="2" velocity="2"/>
  </joint>
  <joint name="right_LFJ4" type="revolute">
    <parent link="right_LFmetacarpal"/><child link="right_LFknuckle"/>
    <origin xyz="0 0 0.06579" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="right_LFJ3" type="revolute">
    <parent link="right_LFknuckle"/><child link="right_LFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="right_LFJ2" type="revolute">
    <parent link="right_LFproximal"/><child link="right_LFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="right_LFJ1" type="revolute">
    <parent link="right_LFmiddle"/><child link="right_LFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="right_LFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="right_LFtip_joint" type="fixed">
    <parent link="right_LFdistal"/><child link="right_LFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="right_THJ5" type="revolute">
    <parent link="right_palm"/><child link="right_THbase"/>
    <origin xyz="0.034 -0.0085 0.029" rpy="0 0.7853981634 0"/><axis xyz="0 0 -1"/>
    <limit lower="-1.047198" upper="1.047198" effort="2" velocity="2"/>
  </joint>
  <joint name="right_THJ4" type="revolute">
    <parent link="right_THbase"/><child link="right_THproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.221730" effort="2" velocity="2"/>
  </joint>
  <joint name="right_THJ3" type="revolute">
    <parent link="right_THproximal"/><child link="right_THhub"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.209440" upper="0.209440" effort="2" velocity="2"/>
  </joint>
  <joint name="right_THJ2" type="revolute">
    <parent link="right_THhub"/><child link="right_THmiddle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.698132" upper="0.698132" effort="2" velocity="2"/>
  </joint>
  <joint name="right_THJ1" type="revolute">
    <parent link="right_THmiddle"/><child link="right_THdistal"/>
    <origin xyz="0 0 0.032" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="right_THtip_joint" type="fixed">
    <parent link="right_THdistal"/><child link="right_THtip"/>
    <origin xyz="0 0 0.0275" rpy="0 0 0"/>
  </joint>
  <joint name="right_grasp_joint" type="fixed">
    <parent link="right_palm"/><child link="right_grasp"/>
    <origin xyz="0 -0.05 0.05" rpy="0 -1.570796327 -1.570796327"/>
  </joint>
  <joint name="right_hand_mount" type="fixed">
    <parent link="right_flange"/><child link="right_forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="left_base_link">
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.1" length="0.1"/></geometry></collision>
  </link>
  <link name="left_link1">
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.09" length="0.2"/></geometry></collision>
  </link>
  <joint name="left_j1" type="revolute">
    <parent link="left_base_link"/><child link="left_link1"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.089233" upper="3.089233" effort="100" velocity="1.0"/>
  </joint>
  <link name="left_link2">
    <collision><origin xyz="0 0 0.1125"/><geometry><cylinder radius="0.07" length="0.225"/></geometry></collision>
  </link>
  <joint name="left_j2" type="revolute">
    <parent link="left_link1"/><child link="left_link2"/>
    <origin xyz="0 0 0.315" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1.640609" upper="1.640609" effort="100" velocity="1.0"/>
  </joint>
  <link name="left_link3">
    <collision><origin xyz="0 0 0.1125"/><geometry><cylinder radius="0.065" length="0.225"/></geometry></collision>
  </link>
  <joint name="left_j3" type="revolute">
    <parent link="left_link2"/><child link="left_link3"/>
    <origin xyz="0 0 0.225" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.036873" upper="3.036873" effort="100" velocity="1.0"/>
  </joint>
  <link name="left_link4">
    <collision><origin xyz="0 0 0.125"/><geometry><cylinder radius="0.06" length="0.25"/></geometry></collision>
  </link>
  <joint name="left_j4" type="revolute">
    <parent link="left_link3"/><child link="left_link4"/>
    <origin xyz="0 0 0.225" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.391101" upper="2.391101" effort="100" velocity="1.0"/>
  </joint>
  <link name="left_link5">
    <collision><origin xyz="0 0 0.125"/><geometry><cylinder radius="0.055" length="0.25"/></geometry></collision>
  </link>
  <joint name="left_j5" type="revolute">
    <parent link="left_link4"/><child link="left_link5"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.450590" upper="4.450590" effort="100" velocity="1.0"/>
  </joint>
  <link name="left_link6">
    <collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.05" length="0.08"/></geometry></collision>
  </link>
  <joint name="left_j6" type="revolute">
    <parent link="left_link5"/><child link="left_link6"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.879793" upper="2.879793" effort="100" velocity="1.0"/>
  </joint>
  <link name="left_link7">
    <collision><origin xyz="0 0 0.07"/><geometry><cylinder radius="0.045" length="0.02"/></geometry></collision>
  </link>
  <joint name="left_j7" type="revolute">
    <parent link="left_link6"/><child link="left_link7"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.450590" upper="4.450590" effort="100" velocity="1.0"/>
  </joint>
  <link name="left_flange"/>
  <joint name="left_flange_joint" type="fixed">
    <parent link="left_link7"/><child link="left_flange"/><origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
  <joint name="left_mount" type="fixed">
    <parent link="world"/><child link="left_base_link"/>
    <origin xyz="0 0.4 1.1" rpy="3.141592654 0 0"/>
  </joint>
  <link name="left_forearm">
    <collision><origin xyz="0 0 0.095" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.19"/></geometry></collision>
  </link>
  <link name="left_wrist"/>
  <link name="left_palm">
    <collision><origin xyz="0 -0.005 0.05" rpy="0 0 0"/><geometry><box size="0.09 0.03 0.1"/></geometry></collision>
  </link>
  <link name="left_FFknuckle"/>
  <link name="left_FFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="left_FFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="left_FFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="left_FFtip"/>
  <link name="left_MFknuckle"/>
  <link name="left_MFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="left_MFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="left_MFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="left_MFtip"/>
  <link name="left_RFknuckle"/>
  <link name="left_RFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="left_RFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="left_RFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="left_RFtip"/>
  <link name="left_LFmetacarpal"/>
  <link name="left_LFknuckle"/>
  <link name="left_LFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="left_LFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="left_LFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="left_LFtip"/>
  <link name="left_THbase"/>
  <link name="left_THproximal">
    <collision><origin xyz="0 0 0.019" rpy="0 0 0"/><geometry><cylinder radius="0.012" length="0.038"/></geometry></collision>
  </link>
  <link name="left_THhub"/>
  <link name="left_THmiddle">
    <collision><origin xyz="0 0 0.016" rpy="0 0 0"/><geometry><cylinder radius="0.011" length="0.032"/></geometry></collision>
  </link>
  <link name="left_THdistal">
    <collision><origin xyz="0 0 0.00875" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.0175"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <link name="left_THtip"/>
  <link name="left_grasp"/>
  <joint name="left_WRJ2" type="revolute">
    <parent link="left_forearm"/><child link="left_wrist"/>
    <origin xyz="0 0 0.213" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.523599" upper="0.174533" effort="2" velocity="2"/>
  </joint>
  <joint name="left_WRJ1" type="revolute">
    <parent link="left_wrist"/><child link="left_palm"/>
    <origin xyz="0 0 0.034" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.698132" upper="0.488692" effort="2" velocity="2"/>
  </joint>
  <joint name="left_FFJ4" type="revolute">
    <parent link="left_palm"/><child link="left_FFknuckle"/>
    <origin xyz="-0.033 0 0.095" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="left_FFJ3" type="revolute">
    <parent link="left_FFknuckle"/><child link="left_FFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="left_FFJ2" type="revolute">
    <parent link="left_FFproximal"/><child link="left_FFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="left_FFJ1" type="revolute">
    <parent link="left_FFmiddle"/><child link="left_FFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="left_FFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="left_FFtip_joint" type="fixed">
    <parent link="left_FFdistal"/><child link="left_FFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="left_MFJ4" type="revolute">
    <parent link="left_palm"/><child link="left_MFknuckle"/>
    <origin xyz="-0.011 0 0.099" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="left_MFJ3" type="revolute">
    <parent link="left_MFknuckle"/><child link="left_MFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="left_MFJ2" type="revolute">
    <parent link="left_MFproximal"/><child link="left_MFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="left_MFJ1" type="revolute">
    <parent link="left_MFmiddle"/><child link="left_MFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="left_MFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="left_MFtip_joint" type="fixed">
    <parent link="left_MFdistal"/><child link="left_MFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="left_RFJ4" type="revolute">
    <parent link="left_palm"/><child link="left_RFknuckle"/>
    <origin xyz="0.011 0 0.095" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="left_RFJ3" type="revolute">
    <parent link="left_RFknuckle"/><child link="left_RFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="left_RFJ2" type="revolute">
    <parent link="left_RFproximal"/><child link="left_RFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="left_RFJ1" type="revolute">
    <parent link="left_RFmiddle"/><child link="left_RFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="left_RFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="left_RFtip_joint" type="fixed">
    <parent link="left_RFdistal"/><child link="left_RFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="left_LFJ5" type="revolute">
    <parent link="left_palm"/><child link="left_LFmetacarpal"/>
    <origin xyz="0.033 0 0.02071" rpy="0 0 0"/><axis xyz="0.5736 0 -0.8192"/>
    <limit lower="0.000000" upper="0.785398" effort="2" velocity="2"/>
  </joint>
  <joint name="left_LFJ4" type="revolute">
    <parent link="left_LFmetacarpal"/><child link="left_LFknuckle"/>
    <origin xyz="0 0 0.06579" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="left_LFJ3" type="revolute">
    <parent link="left_LFknuckle"/><child link="left_LFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="left_LFJ2" type="revolute">
    <parent link="left_LFproximal"/><child link="left_LFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="left_LFJ1" type="revolute">
    <parent link="left_LFmiddle"/><child link="left_LFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="left_LFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="left_LFtip_joint" type="fixed">
    <parent link="left_LFdistal"/><child link="left_LFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="left_THJ5" type="revolute">
    <parent link="left_palm"/><child link="left_THbase"/>
    <origin xyz="-0.034 -0.0085 0.029" rpy="0 -0.7853981634 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.047198" upper="1.047198" effort="2" velocity="2"/>
  </joint>
  <joint name="left_THJ4" type="revolute">
    <parent link="left_THbase"/><child link="left_THproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.221730" effort="2" velocity="2"/>
  </joint>
  <joint name="left_THJ3" type="revolute">
    <parent link="left_THproximal"/><child link="left_THhub"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.209440" upper="0.209440" effort="2" velocity="2"/>
  </joint>
  <joint name="left_THJ2" type="revolute">
    <parent link="left_THhub"/><child link="left_THmiddle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.698132" upper="0.698132" effort="2" velocity="2"/>
  </joint>
  <joint name="left_THJ1" type="revolute">
    <parent link="left_THmiddle"/><child link="left_THdistal"/>
    <origin xyz="0 0 0.032" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="left_THtip_joint" type="fixed">
    <parent link="left_THdistal"/><child link="left_THtip"/>
    <origin xyz="0 0 0.0275" rpy="0 0 0"/>
  </joint>
  <joint name="left_grasp_joint" type="fixed">
    <parent link="left_palm"/><child link="left_grasp"/>
    <origin xyz="-0 -0.05 0.05" rpy="0 -1.570796327 -1.570796327"/>
  </joint>
  <joint name="left_hand_mount" type="fixed">
    <parent link="left_flange"/><child link="left_forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
