<?xml version="1.0"?>
<!-- Shadow Dexterous Hand (right), authored for ambidex from the public dimensions quoted in
     shared/REFERENCE.md (sr_common description and Shadow's documentation): 24 joints
     (WRJ2, WRJ1; FF/MF/RF J4..J1; LF J5..J1; TH J5..J1), knuckle positions, segment lengths and
     joint limits as listed there. Joint axis directions follow sr_common's convention as recalled
     (flexion about the palm x axis towards the palm, -y = palm normal); they are not copied from
     the original files. Coupling: J1 and J2 of each finger are driven by one tendon pair (Shadow's
     "J0" = J1 + J2, with J1 <= J2); modelled as <mimic> J1 = J2, i.e. the equal split of J0.
     The left hand is the mirror image of the right in the palm's x axis. Collision shapes are
     simple cylinders/boxes, the distal links capped by a sphere at the tip (a rounded pad: two
     cylinders side by side touch along a line, whose contact point the physics engine jumps
     along); "grasp" is the lid grasp frame used by the reachability map. -->
<robot name="shadow_hand_right">
  <link name="forearm">
    <collision><origin xyz="0 0 0.095" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.19"/></geometry></collision>
  </link>
  <link name="wrist"/>
  <link name="palm">
    <collision><origin xyz="0 -0.005 0.05" rpy="0 0 0"/><geometry><box size="0.09 0.03 0.1"/></geometry></collision>
  </link>
  <link name="FFknuckle"/>
  <link name="FFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="FFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="FFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="FFtip"/>
  <link name="MFknuckle"/>
  <link name="MFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="MFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="MFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="MFtip"/>
  <link name="RFknuckle"/>
  <link name="RFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="RFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="RFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="RFtip"/>
  <link name="LFmetacarpal"/>
  <link name="LFknuckle"/>
  <link name="LFproximal">
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
  </link>
  <link name="LFmiddle">
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <link name="LFdistal">
    <collision><origin xyz="0 0 0.009" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="LFtip"/>
  <link name="THbase"/>
  <link name="THproximal">
    <collision><origin xyz="0 0 0.019" rpy="0 0 0"/><geometry><cylinder radius="0.012" length="0.038"/></geometry></collision>
  </link>
  <link name="THhub"/>
  <link name="THmiddle">
    <collision><origin xyz="0 0 0.016" rpy="0 0 0"/><geometry><cylinder radius="0.011" length="0.032"/></geometry></collision>
  </link>
  <link name="THdistal">
    <collision><origin xyz="0 0 0.00875" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.0175"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <link name="THtip"/>
  <link name="grasp"/>
  <joint name="WRJ2" type="revolute">
    <parent link="forearm"/><child link="wrist"/>
    <origin xyz="0 0 0.213" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.523599" upper="0.174533" effort="2" velocity="2"/>
  </joint>
  <joint name="WRJ1" type="revolute">
    <parent link="wrist"/><child link="palm"/>
    <origin xyz="0 0 0.034" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.698132" upper="0.488692" effort="2" velocity="2"/>
  </joint>
  <joint name="FFJ4" type="revolute">
    <parent link="palm"/><child link="FFknuckle"/>
    <origin xyz="0.033 0 0.095" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="FFJ3" type="revolute">
    <parent link="FFknuckle"/><child link="FFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="FFJ2" type="revolute">
    <parent link="FFproximal"/><child link="FFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="FFJ1" type="revolute">
    <parent link="FFmiddle"/><child link="FFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="FFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="FFtip_joint" type="fixed">
    <parent link="FFdistal"/><child link="FFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="MFJ4" type="revolute">
    <parent link="palm"/><child link="MFknuckle"/>
    <origin xyz="0.011 0 0.099" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="MFJ3" type="revolute">
    <parent link="MFknuckle"/><child link="MFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="MFJ2" type="revolute">
    <parent link="MFproximal"/><child link="MFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="MFJ1" type="revolute">
    <parent link="MFmiddle"/><child link="MFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="MFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="MFtip_joint" type="fixed">
    <parent link="MFdistal"/><child link="MFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="RFJ4" type="revolute">
    <parent link="palm"/><child link="RFknuckle"/>
    <origin xyz="-0.011 0 0.095" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="RFJ3" type="revolute">
    <parent link="RFknuckle"/><child link="RFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="RFJ2" type="revolute">
    <parent link="RFproximal"/><child link="RFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="RFJ1" type="revolute">
    <parent link="RFmiddle"/><child link="RFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="RFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="RFtip_joint" type="fixed">
    <parent link="RFdistal"/><child link="RFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="LFJ5" type="revolute">
    <parent link="palm"/><child link="LFmetacarpal"/>
    <origin xyz="-0.033 0 0.02071" rpy="0 0 0"/><axis xyz="0.5736 0 0.8192"/>
    <limit lower="0.000000" upper="0.785398" effort="2" velocity="2"/>
  </joint>
  <joint name="LFJ4" type="revolute">
    <parent link="LFmetacarpal"/><child link="LFknuckle"/>
    <origin xyz="0 0 0.06579" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="2" velocity="2"/>
  </joint>
  <joint name="LFJ3" type="revolute">
    <parent link="LFknuckle"/><child link="LFproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="LFJ2" type="revolute">
    <parent link="LFproximal"/><child link="LFmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="LFJ1" type="revolute">
    <parent link="LFmiddle"/><child link="LFdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
    <mimic joint="LFJ2" multiplier="1" offset="0"/>
  </joint>
  <joint name="LFtip_joint" type="fixed">
    <parent link="LFdistal"/><child link="LFtip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <joint name="THJ5" type="revolute">
    <parent link="palm"/><child link="THbase"/>
    <origin xyz="0.034 -0.0085 0.029" rpy="0 0.7853981634 0"/><axis xyz="0 0 -1"/>
    <limit lower="-1.047198" upper="1.047198" effort="2" velocity="2"/>
  </joint>
  <joint name="THJ4" type="revolute">
    <parent link="THbase"/><child link="THproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.221730" effort="2" velocity="2"/>
  </joint>
  <joint name="THJ3" type="revolute">
    <parent link="THproximal"/><child link="THhub"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.209440" upper="0.209440" effort="2" velocity="2"/>
  </joint>
  <joint name="THJ2" type="revolute">
    <parent link="THhub"/><child link="THmiddle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.698132" upper="0.698132" effort="2" velocity="2"/>
  </joint>
  <joint name="THJ1" type="revolute">
    <parent link="THmiddle"/><child link="THdistal"/>
    <origin xyz="0 0 0.032" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0.000000" upper="1.570796" effort="2" velocity="2"/>
  </joint>
  <joint name="THtip_joint" type="fixed">
    <parent link="THdistal"/><child link="THtip"/>
    <origin xyz="0 0 0.0275" rpy="0 0 0"/>
  </joint>
  <joint name="grasp_joint" type="fixed">
    <parent link="palm"/><child link="grasp"/>
    <origin xyz="0 -0.05 0.05" rpy="0 -1.570796327 -1.570796327"/>
  </joint>
</robot>
