<?xml version="1.0"?>
<!-- Shadow Dexterous Hand (right): a simulation test fixture authored for ambidex.sim from the public
     dimensions in shared/REFERENCE.md (sr_common): knuckles, segment lengths, thumb base, wrist offsets, limits.
     Palm frame: z along the fingers, the palm faces -y, positive J3/J2/J1 flex towards the palm.
     Collision shapes are simple cylinders/boxes/spheres with sphere fingertips; masses are rough.
     The cell uses config/robots/shadow_hand_*.urdf (the robot-models issue's); this fixture is what
     the simulation's power-grasp test is placed for (tests/hand_grasp.rs). -->
<robot name="shadow_hand_right">
  <link name="rh_forearm">
    <collision><origin xyz="0 0 0.0900"/><geometry><cylinder radius="0.04" length="0.12"/></geometry></collision>
  </link>
  <link name="rh_wrist">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="rh_WRJ2" type="revolute">
    <parent link="rh_forearm"/><child link="rh_wrist"/>
    <origin xyz="0.00000 0.00000 0.21300" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 1 0"/>
    <limit lower="-0.523599" upper="0.174533" effort="5" velocity="1.0"/>
  </joint>
  <link name="rh_palm">
    <inertial><origin xyz="0 0 0"/><mass value="0.3"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0.0000 0.0000 0.0475"/><geometry><box size="0.092 0.022 0.095"/></geometry></collision>
  </link>
  <joint name="rh_WRJ1" type="revolute">
    <parent link="rh_wrist"/><child link="rh_palm"/>
    <origin xyz="0.00000 0.00000 0.03400" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="-0.698132" upper="0.488692" effort="5" velocity="1.0"/>
  </joint>
  <link name="rh_ffknuckle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="rh_FFJ4" type="revolute">
    <parent link="rh_palm"/><child link="rh_ffknuckle"/>
    <origin xyz="0.03300 0.00000 0.09500" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 -1.0 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_ffproximal">
    <inertial><origin xyz="0 0 0"/><mass value="0.012"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.0095" length="0.045"/></geometry></collision>
  </link>
  <joint name="rh_FFJ3" type="revolute">
    <parent link="rh_ffknuckle"/><child link="rh_ffproximal"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_ffmiddle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <joint name="rh_FFJ2" type="revolute">
    <parent link="rh_ffproximal"/><child link="rh_ffmiddle"/>
    <origin xyz="0.00000 0.00000 0.04500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_ffdistal">
    <inertial><origin xyz="0 0 0"/><mass value="0.006"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0090"/><geometry><cylinder radius="0.0085" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175"/><geometry><sphere radius="0.0085"/></geometry></collision>
  </link>
  <joint name="rh_FFJ1" type="revolute">
    <parent link="rh_ffmiddle"/><child link="rh_ffdistal"/>
    <origin xyz="0.00000 0.00000 0.02500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_mfknuckle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="rh_MFJ4" type="revolute">
    <parent link="rh_palm"/><child link="rh_mfknuckle"/>
    <origin xyz="0.01100 0.00000 0.09900" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 -1.0 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_mfproximal">
    <inertial><origin xyz="0 0 0"/><mass value="0.012"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.0095" length="0.045"/></geometry></collision>
  </link>
  <joint name="rh_MFJ3" type="revolute">
    <parent link="rh_mfknuckle"/><child link="rh_mfproximal"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_mfmiddle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <joint name="rh_MFJ2" type="revolute">
    <parent link="rh_mfproximal"/><child link="rh_mfmiddle"/>
    <origin xyz="0.00000 0.00000 0.04500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_mfdistal">
    <inertial><origin xyz="0 0 0"/><mass value="0.006"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0090"/><geometry><cylinder radius="0.0085" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175"/><geometry><sphere radius="0.0085"/></geometry></collision>
  </link>
  <joint name="rh_MFJ1" type="revolute">
    <parent link="rh_mfmiddle"/><child link="rh_mfdistal"/>
    <origin xyz="0.00000 0.00000 0.02500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_rfknuckle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="rh_RFJ4" type="revolute">
    <parent link="rh_palm"/><child link="rh_rfknuckle"/>
    <origin xyz="-0.01100 0.00000 0.09500" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 -1.0 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_rfproximal">
    <inertial><origin xyz="0 0 0"/><mass value="0.012"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.0095" length="0.045"/></geometry></collision>
  </link>
  <joint name="rh_RFJ3" type="revolute">
    <parent link="rh_rfknuckle"/><child link="rh_rfproximal"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_rfmiddle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <joint name="rh_RFJ2" type="revolute">
    <parent link="rh_rfproximal"/><child link="rh_rfmiddle"/>
    <origin xyz="0.00000 0.00000 0.04500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_rfdistal">
    <inertial><origin xyz="0 0 0"/><mass value="0.006"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0090"/><geometry><cylinder radius="0.0085" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175"/><geometry><sphere radius="0.0085"/></geometry></collision>
  </link>
  <joint name="rh_RFJ1" type="revolute">
    <parent link="rh_rfmiddle"/><child link="rh_rfdistal"/>
    <origin xyz="0.00000 0.00000 0.02500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_lfmetacarpal">
    <inertial><origin xyz="0 0 0"/><mass value="0.02"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="rh_LFJ5" type="revolute">
    <parent link="rh_palm"/><child link="rh_lfmetacarpal"/>
    <origin xyz="-0.03300 0.00000 0.02071" rpy="0.00000 0.00000 0.00000"/><axis xyz="0.5736 0 0.8192"/>
    <limit lower="0.000000" upper="0.785398" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_lfknuckle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="rh_LFJ4" type="revolute">
    <parent link="rh_lfmetacarpal"/><child link="rh_lfknuckle"/>
    <origin xyz="0.00000 0.00000 0.06579" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 -1.0 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_lfproximal">
    <inertial><origin xyz="0 0 0"/><mass value="0.012"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.0095" length="0.045"/></geometry></collision>
  </link>
  <joint name="rh_LFJ3" type="revolute">
    <parent link="rh_lfknuckle"/><child link="rh_lfproximal"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_lfmiddle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <joint name="rh_LFJ2" type="revolute">
    <parent link="rh_lfproximal"/><child link="rh_lfmiddle"/>
    <origin xyz="0.00000 0.00000 0.04500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_lfdistal">
    <inertial><origin xyz="0 0 0"/><mass value="0.006"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0090"/><geometry><cylinder radius="0.0085" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175"/><geometry><sphere radius="0.0085"/></geometry></collision>
  </link>
  <joint name="rh_LFJ1" type="revolute">
    <parent link="rh_lfmiddle"/><child link="rh_lfdistal"/>
    <origin xyz="0.00000 0.00000 0.02500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_thbase">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="rh_THJ5" type="revolute">
    <parent link="rh_palm"/><child link="rh_thbase"/>
    <origin xyz="0.03400 -0.00850 0.02900" rpy="0.00000 0.78540 0.00000"/><axis xyz="0 0 -1.0"/>
    <limit lower="-1.047198" upper="1.047198" effort="1.0" velocity="2.0"/>
  </joint>
  <link name="rh_thproximal">
    <inertial><origin xyz="0 0 0"/><mass value="0.012"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0190"/><geometry><cylinder radius="0.0105" length="0.038"/></geometry></collision>
  </link>
  <joint name="rh_THJ4" type="revolute">
    <parent link="rh_thbase"/><child link="rh_thproximal"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="1.0 0 0"/>
    <limit lower="0.000000" upper="1.221730" effort="1.0" velocity="2.0"/>
  </joint>
  <link name="rh_thhub">
    <inertial><origin xyz="0 0 0"/><mass value="0.004"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="rh_THJ3" type="revolute">
    <parent link="rh_thproximal"/><child link="rh_thhub"/>
    <origin xyz="0.00000 0.00000 0.03800" rpy="0.00000 0.00000 0.00000"/><axis xyz="1.0 0 0"/>
    <limit lower="-0.209440" upper="0.209440" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_thmiddle">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0160"/><geometry><cylinder radius="0.0095" length="0.032"/></geometry></collision>
  </link>
  <joint name="rh_THJ2" type="revolute">
    <parent link="rh_thhub"/><child link="rh_thmiddle"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 -1.0 0"/>
    <limit lower="-0.698132" upper="0.698132" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="rh_thdistal">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0100"/><geometry><cylinder radius="0.009" length="0.02"/></geometry></collision>
    <collision><origin xyz="0 0 0.0185"/><geometry><sphere radius="0.009"/></geometry></collision>
  </link>
  <joint name="rh_THJ1" type="revolute">
    <parent link="rh_thmiddle"/><child link="rh_thdistal"/>
    <origin xyz="0.00000 0.00000 0.03200" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 -1.0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
</robot>
