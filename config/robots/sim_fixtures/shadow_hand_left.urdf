<?xml version="1.0"?>
<!-- Shadow Dexterous Hand (left): a simulation test fixture authored for ambidex.sim from the public
     dimensions in shared/REFERENCE.md (sr_common): knuckles, segment lengths, thumb base, wrist offsets, limits.
     Palm frame: z along the fingers, the palm faces -y, positive J3/J2/J1 flex towards the palm.
     Collision shapes are simple cylinders/boxes/spheres with sphere fingertips; masses are rough.
     The cell uses config/robots/shadow_hand_*.urdf (the robot-models issue's); this fixture is what
     the simulation's power-grasp test is placed for (tests/hand_grasp.rs). -->
<robot name="shadow_hand_left">
  <link name="lh_forearm">
    <collision><origin xyz="0 0 0.0900"/><geometry><cylinder radius="0.04" length="0.12"/></geometry></collision>
  </link>
  <link name="lh_wrist">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="lh_WRJ2" type="revolute">
    <parent link="lh_forearm"/><child link="lh_wrist"/>
    <origin xyz="0.00000 0.00000 0.21300" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 1 0"/>
    <limit lower="-0.523599" upper="0.174533" effort="5" velocity="1.0"/>
  </joint>
  <link name="lh_palm">
    <inertial><origin xyz="0 0 0"/><mass value="0.3"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0.0000 0.0000 0.0475"/><geometry><box size="0.092 0.022 0.095"/></geometry></collision>
  </link>
  <joint name="lh_WRJ1" type="revolute">
    <parent link="lh_wrist"/><child link="lh_palm"/>
    <origin xyz="0.00000 0.00000 0.03400" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="-0.698132" upper="0.488692" effort="5" velocity="1.0"/>
  </joint>
  <link name="lh_ffknuckle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="lh_FFJ4" type="revolute">
    <parent link="lh_palm"/><child link="lh_ffknuckle"/>
    <origin xyz="-0.03300 0.00000 0.09500" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 1.0 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_ffproximal">
    <inertial><origin xyz="0 0 0"/><mass value="0.012"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.0095" length="0.045"/></geometry></collision>
  </link>
  <joint name="lh_FFJ3" type="revolute">
    <parent link="lh_ffknuckle"/><child link="lh_ffproximal"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_ffmiddle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <joint name="lh_FFJ2" type="revolute">
    <parent link="lh_ffproximal"/><child link="lh_ffmiddle"/>
    <origin xyz="0.00000 0.00000 0.04500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_ffdistal">
    <inertial><origin xyz="0 0 0"/><mass value="0.006"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0090"/><geometry><cylinder radius="0.0085" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175"/><geometry><sphere radius="0.0085"/></geometry></collision>
  </link>
  <joint name="lh_FFJ1" type="revolute">
    <parent link="lh_ffmiddle"/><child link="lh_ffdistal"/>
    <origin xyz="0.00000 0.00000 0.02500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_mfknuckle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="lh_MFJ4" type="revolute">
    <parent link="lh_palm"/><child link="lh_mfknuckle"/>
    <origin xyz="-0.01100 0.00000 0.09900" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 1.0 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_mfproximal">
    <inertial><origin xyz="0 0 0"/><mass value="0.012"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.0095" length="0.045"/></geometry></collision>
  </link>
  <joint name="lh_MFJ3" type="revolute">
    <parent link="lh_mfknuckle"/><child link="lh_mfproximal"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_mfmiddle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <joint name="lh_MFJ2" type="revolute">
    <parent link="lh_mfproximal"/><child link="lh_mfmiddle"/>
    <origin xyz="0.00000 0.00000 0.04500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_mfdistal">
    <inertial><origin xyz="0 0 0"/><mass value="0.006"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0090"/><geometry><cylinder radius="0.0085" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175"/><geometry><sphere radius="0.0085"/></geometry></collision>
  </link>
  <joint name="lh_MFJ1" type="revolute">
    <parent link="lh_mfmiddle"/><child link="lh_mfdistal"/>
    <origin xyz="0.00000 0.00000 0.02500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_rfknuckle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="lh_RFJ4" type="revolute">
    <parent link="lh_palm"/><child link="lh_rfknuckle"/>
    <origin xyz="0.01100 0.00000 0.09500" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 1.0 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_rfproximal">
    <inertial><origin xyz="0 0 0"/><mass value="0.012"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.0095" length="0.045"/></geometry></collision>
  </link>
  <joint name="lh_RFJ3" type="revolute">
    <parent link="lh_rfknuckle"/><child link="lh_rfproximal"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_rfmiddle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <joint name="lh_RFJ2" type="revolute">
    <parent link="lh_rfproximal"/><child link="lh_rfmiddle"/>
    <origin xyz="0.00000 0.00000 0.04500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_rfdistal">
    <inertial><origin xyz="0 0 0"/><mass value="0.006"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0090"/><geometry><cylinder radius="0.0085" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175"/><geometry><sphere radius="0.0085"/></geometry></collision>
  </link>
  <joint name="lh_RFJ1" type="revolute">
    <parent link="lh_rfmiddle"/><child link="lh_rfdistal"/>
    <origin xyz="0.00000 0.00000 0.02500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_lfmetacarpal">
    <inertial><origin xyz="0 0 0"/><mass value="0.02"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="lh_LFJ5" type="revolute">
    <parent link="lh_palm"/><child link="lh_lfmetacarpal"/>
    <origin xyz="0.03300 0.00000 0.02071" rpy="0.00000 0.00000 0.00000"/><axis xyz="-0.5736 0 0.8192"/>
    <limit lower="0.000000" upper="0.785398" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_lfknuckle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="lh_LFJ4" type="revolute">
    <parent link="lh_lfmetacarpal"/><child link="lh_lfknuckle"/>
    <origin xyz="0.00000 0.00000 0.06579" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 1.0 0"/>
    <limit lower="-0.349066" upper="0.349066" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_lfproximal">
    <inertial><origin xyz="0 0 0"/><mass value="0.012"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.0095" length="0.045"/></geometry></collision>
  </link>
  <joint name="lh_LFJ3" type="revolute">
    <parent link="lh_lfknuckle"/><child link="lh_lfproximal"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_lfmiddle">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.009" length="0.025"/></geometry></collision>
  </link>
  <joint name="lh_LFJ2" type="revolute">
    <parent link="lh_lfproximal"/><child link="lh_lfmiddle"/>
    <origin xyz="0.00000 0.00000 0.04500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_lfdistal">
    <inertial><origin xyz="0 0 0"/><mass value="0.006"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0090"/><geometry><cylinder radius="0.0085" length="0.018"/></geometry></collision>
    <collision><origin xyz="0 0 0.0175"/><geometry><sphere radius="0.0085"/></geometry></collision>
  </link>
  <joint name="lh_LFJ1" type="revolute">
    <parent link="lh_lfmiddle"/><child link="lh_lfdistal"/>
    <origin xyz="0.00000 0.00000 0.02500" rpy="0.00000 0.00000 0.00000"/><axis xyz="1 0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_thbase">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="lh_THJ5" type="revolute">
    <parent link="lh_palm"/><child link="lh_thbase"/>
    <origin xyz="-0.03400 -0.00850 0.02900" rpy="0.00000 -0.78540 0.00000"/><axis xyz="0 0 1.0"/>
    <limit lower="-1.047198" upper="1.047198" effort="1.0" velocity="2.0"/>
  </joint>
  <link name="lh_thproximal">
    <inertial><origin xyz="0 0 0"/><mass value="0.012"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0190"/><geometry><cylinder radius="0.0105" length="0.038"/></geometry></collision>
  </link>
  <joint name="lh_THJ4" type="revolute">
    <parent link="lh_thbase"/><child link="lh_thproximal"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="-1.0 0 0"/>
    <limit lower="0.000000" upper="1.221730" effort="1.0" velocity="2.0"/>
  </joint>
  <link name="lh_thhub">
    <inertial><origin xyz="0 0 0"/><mass value="0.004"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="lh_THJ3" type="revolute">
    <parent link="lh_thproximal"/><child link="lh_thhub"/>
    <origin xyz="0.00000 0.00000 0.03800" rpy="0.00000 0.00000 0.00000"/><axis xyz="-1.0 0 0"/>
    <limit lower="-0.209440" upper="0.209440" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_thmiddle">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0160"/><geometry><cylinder radius="0.0095" length="0.032"/></geometry></collision>
  </link>
  <joint name="lh_THJ2" type="revolute">
    <parent link="lh_thhub"/><child link="lh_thmiddle"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 1.0 0"/>
    <limit lower="-0.698132" upper="0.698132" effort="0.6" velocity="2.0"/>
  </joint>
  <link name="lh_thdistal">
    <inertial><origin xyz="0 0 0"/><mass value="0.008"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0 0.0100"/><geometry><cylinder radius="0.009" length="0.02"/></geometry></collision>
    <collision><origin xyz="0 0 0.0185"/><geometry><sphere radius="0.009"/></geometry></collision>
  </link>
  <joint name="lh_THJ1" type="revolute">
    <parent link="lh_thmiddle"/><child link="lh_thdistal"/>
    <origin xyz="0.00000 0.00000 0.03200" rpy="0.00000 0.00000 0.00000"/><axis xyz="0 1.0 0"/>
    <limit lower="0.000000" upper="1.570796" effort="0.6" velocity="2.0"/>
  </joint>
</robot>
