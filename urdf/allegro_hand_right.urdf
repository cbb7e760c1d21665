<?xml version="1.0"?>
<!--
  telehand: Allegro Hand V4, RIGHT hand, 16 revolute joints (joint_0 .. joint_15).

  Kinematics (joint origins, rpy, axes, position limits) are typed in from the
  table in reference/allegro-hand.md (SimLab Allegro description, BSD-2, 2016;
  Wonik V4 notes). This file was written for telehand from those numbers; no
  file was copied. Frame convention: palm frame base_link, fingers along +z,
  palm normal +x, index finger at +y. Joint 12 keeps the reference rpy
  (0, -1.65806278845, -1.5707963259) verbatim (yaw is -pi/2 to ~1e-9, as given)
  and axis -x.

  Fingertip frames index_tip / middle_tip / ring_tip / thumb_tip are massless
  links (NO <inertial> element) on fixed joints at the centres of the
  r = 0.012 m contact spheres (0 0 0.0267 on link_3/7/11, 0 0 0.0423 on link_15).

  INERTIA (estimate, not measured): every link is a uniform solid box equal to
  its collision box, density 800 kg/m^3 (the density the MuJoCo Menagerie
  Allegro model uses on its meshes), COM at the box centre, principal axes along
  the link frame. The fingertip sphere (r = 0.012 m, same density,
  5.791 g) is lumped into the distal link (link_3/7/11/15): combined mass,
  COM and parallel-axis inertia.
  Resulting masses: palm (base_link) 0.3504 kg; one finger
  (link_0..3) 0.0642 kg; thumb (link_12..15) 0.0981 kg;
  TOTAL 0.6412 kg (of which 0.2908 kg on moving links).
  Not calibrated: the real V4 is usually quoted around 1.0-1.5 kg (no source
  checked here), so these masses are low. All dynamics scale linearly with a
  uniform density, so a later calibration is one factor.

  effort (N m), our assignment inside Wonik's 0.225..0.562 range (not Wonik's
  per-joint table): 1st and 2nd joint of each chain (abduction/rotation and
  proximal; thumb j12, j13) 0.562; 3rd joint (j2, j6, j10, j14) 0.3935;
  4th joint (j3, j7, j11, j15) 0.225. velocity 7 rad/s (Wonik MoveIt cap).
  dynamics: damping 0.01 N m s/rad, friction 0.01 N m on every joint
  (small stated estimates, not identified).
-->
<robot name="allegro_hand_right">
  <link name="base_link">
    <!-- palm -->
    <inertial>
      <origin xyz="-0.0093 0 -0.0475" rpy="0 0 0"/>
      <mass value="3.503904e-01"/>
      <inertia ixx="6.363674e-04" ixy="0" ixz="0" iyy="3.121289e-04" iyz="0" izz="4.214507e-04"/>
    </inertial>
    <visual>
      <origin xyz="-0.0093 0.0 -0.0475" rpy="0 0 0"/>
      <geometry><box size="0.0408 0.113 0.095"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.0093 0.0 -0.0475" rpy="0 0 0"/>
      <geometry><box size="0.0408 0.113 0.095"/></geometry>
    </collision>
  </link>

  <!-- ===== index finger: joint_0..joint_3 ===== -->
  <joint name="joint_0" type="revolute">
    <parent link="base_link"/>
    <child link="link_0"/>
    <origin xyz="0 0.0435 -0.001542" rpy="-0.08726646255 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="0.562" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_0">
    <inertial>
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <mass value="7.071680e-03"/>
      <inertia ixx="6.041631e-07" ixy="0" ixz="0" iyy="3.848880e-07" iyz="0" izz="6.720512e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </collision>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="link_0"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.0164" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="0.562" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <mass value="2.328480e-02"/>
      <inertia ixx="7.125634e-06" ixy="0" ixz="0" iyy="6.403630e-06" iyz="0" izz="2.212852e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </collision>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.054" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="0.3935" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <mass value="1.655808e-02"/>
      <inertia ixx="3.078161e-06" ixy="0" ixz="0" iyy="2.564736e-06" iyz="0" izz="1.573583e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </collision>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.0384" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="0.225" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0 0 0.0178175" rpy="0 0 0"/>
      <mass value="1.730362e-02"/>
      <inertia ixx="2.429714e-06" ixy="0" ixz="0" iyy="2.072723e-06" iyz="0" izz="1.427670e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.01335" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0267"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.01335" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0267"/></geometry>
    </collision>
  </link>
  <link name="index_tip">
    <!-- massless frame at the contact-sphere centre: no <inertial>; the sphere mass is in link_3 -->
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.012"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.012"/></geometry>
    </collision>
  </link>
  <joint name="index_tip_joint" type="fixed">
    <parent link="link_3"/>
    <child link="index_tip"/>
    <origin xyz="0 0 0.0267" rpy="0 0 0"/>
  </joint>

  <!-- ===== middle finger: joint_4..joint_7 ===== -->
  <joint name="joint_4" type="revolute">
    <parent link="base_link"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.0007" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="0.562" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <mass value="7.071680e-03"/>
      <inertia ixx="6.041631e-07" ixy="0" ixz="0" iyy="3.848880e-07" iyz="0" izz="6.720512e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </collision>
  </link>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.0164" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="0.562" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <mass value="2.328480e-02"/>
      <inertia ixx="7.125634e-06" ixy="0" ixz="0" iyy="6.403630e-06" iyz="0" izz="2.212852e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </collision>
  </link>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.054" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="0.3935" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <mass value="1.655808e-02"/>
      <inertia ixx="3.078161e-06" ixy="0" ixz="0" iyy="2.564736e-06" iyz="0" izz="1.573583e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </collision>
  </link>
  <joint name="joint_7" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0 0.0384" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="0.225" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_7">
    <inertial>
      <origin xyz="0 0 0.0178175" rpy="0 0 0"/>
      <mass value="1.730362e-02"/>
      <inertia ixx="2.429714e-06" ixy="0" ixz="0" iyy="2.072723e-06" iyz="0" izz="1.427670e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.01335" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0267"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.01335" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0267"/></geometry>
    </collision>
  </link>
  <link name="middle_tip">
    <!-- massless frame at the contact-sphere centre: no <inertial>; the sphere mass is in link_7 -->
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.012"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.012"/></geometry>
    </collision>
  </link>
  <joint name="middle_tip_joint" type="fixed">
    <parent link="link_7"/>
    <child link="middle_tip"/>
    <origin xyz="0 0 0.0267" rpy="0 0 0"/>
  </joint>

  <!-- ===== ring finger: joint_8..joint_11 ===== -->
  <joint name="joint_8" type="revolute">
    <parent link="base_link"/>
    <child link="link_8"/>
    <origin xyz="0 -0.0435 -0.001542" rpy="0.08726646255 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="0.562" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_8">
    <inertial>
      <origin xyz="0 0 0.0082" rpy="0 0 0"/>
      <mass value="7.071680e-03"/>
      <inertia ixx="6.041631e-07" ixy="0" ixz="0" iyy="3.848880e-07" iyz="0" izz="6.720512e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0082" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0164"/></geometry>
    </collision>
  </link>
  <joint name="joint_9" type="revolute">
    <parent link="link_8"/>
    <child link="link_9"/>
    <origin xyz="0 0 0.0164" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="0.562" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_9">
    <inertial>
      <origin xyz="0 0 0.027" rpy="0 0 0"/>
      <mass value="2.328480e-02"/>
      <inertia ixx="7.125634e-06" ixy="0" ixz="0" iyy="6.403630e-06" iyz="0" izz="2.212852e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.027" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.054"/></geometry>
    </collision>
  </link>
  <joint name="joint_10" type="revolute">
    <parent link="link_9"/>
    <child link="link_10"/>
    <origin xyz="0 0 0.054" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="0.3935" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_10">
    <inertial>
      <origin xyz="0 0 0.0192" rpy="0 0 0"/>
      <mass value="1.655808e-02"/>
      <inertia ixx="3.078161e-06" ixy="0" ixz="0" iyy="2.564736e-06" iyz="0" izz="1.573583e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0192" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0384"/></geometry>
    </collision>
  </link>
  <joint name="joint_11" type="revolute">
    <parent link="link_10"/>
    <child link="link_11"/>
    <origin xyz="0 0 0.0384" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="0.225" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_11">
    <inertial>
      <origin xyz="0 0 0.0178175" rpy="0 0 0"/>
      <mass value="1.730362e-02"/>
      <inertia ixx="2.429714e-06" ixy="0" ixz="0" iyy="2.072723e-06" iyz="0" izz="1.427670e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.01335" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0267"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.01335" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0267"/></geometry>
    </collision>
  </link>
  <link name="ring_tip">
    <!-- massless frame at the contact-sphere centre: no <inertial>; the sphere mass is in link_11 -->
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.012"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.012"/></geometry>
    </collision>
  </link>
  <joint name="ring_tip_joint" type="fixed">
    <parent link="link_11"/>
    <child link="ring_tip"/>
    <origin xyz="0 0 0.0267" rpy="0 0 0"/>
  </joint>

  <!-- ===== thumb: joint_12..joint_15 ===== -->
  <joint name="joint_12" type="revolute">
    <parent link="base_link"/>
    <child link="link_12"/>
    <origin xyz="-0.0182 0.019333 -0.045987" rpy="0 -1.65806278845 -1.5707963259"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0.263" upper="1.396" effort="0.562" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_12">
    <inertial>
      <origin xyz="0.0091 -0.009 0.0145" rpy="0 0 0"/>
      <mass value="4.430608e-02"/>
      <inertia ixx="1.191187e-05" ixy="0" ixz="0" iyy="1.237576e-05" iyz="0" izz="9.000189e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0091 -0.009 0.0145" rpy="0 0 0"/>
      <geometry><box size="0.0358 0.034 0.0455"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0091 -0.009 0.0145" rpy="0 0 0"/>
      <geometry><box size="0.0358 0.034 0.0455"/></geometry>
    </collision>
  </link>
  <joint name="joint_13" type="revolute">
    <parent link="link_12"/>
    <child link="link_13"/>
    <origin xyz="-0.027 0.005 0.0399" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.105" upper="1.163" effort="0.562" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_13">
    <inertial>
      <origin xyz="0 0 0.00885" rpy="0 0 0"/>
      <mass value="7.632240e-03"/>
      <inertia ixx="6.802488e-07" ixy="0" ixz="0" iyy="4.435921e-07" iyz="0" izz="7.253236e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.00885" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0177"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.00885" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0177"/></geometry>
    </collision>
  </link>
  <joint name="joint_14" type="revolute">
    <parent link="link_13"/>
    <child link="link_14"/>
    <origin xyz="0 0 0.0177" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.189" upper="1.644" effort="0.3935" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_14">
    <inertial>
      <origin xyz="0 0 0.0257" rpy="0 0 0"/>
      <mass value="2.216368e-02"/>
      <inertia ixx="6.276403e-06" ixy="0" ixz="0" iyy="5.589163e-06" iyz="0" izz="2.106307e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0257" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0514"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0257" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0514"/></geometry>
    </collision>
  </link>
  <joint name="joint_15" type="revolute">
    <parent link="link_14"/>
    <child link="link_15"/>
    <origin xyz="0 0 0.0514" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.162" upper="1.719" effort="0.225" velocity="7.0"/>
    <dynamics damping="0.01" friction="0.01"/>
  </joint>
  <link name="link_15">
    <inertial>
      <origin xyz="0 0 0.0262465" rpy="0 0 0"/>
      <mass value="2.403034e-02"/>
      <inertia ixx="6.168792e-06" ixy="0" ixz="0" iyy="5.603223e-06" iyz="0" izz="2.066938e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.02115" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0423"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.02115" rpy="0 0 0"/>
      <geometry><box size="0.0196 0.0275 0.0423"/></geometry>
    </collision>
  </link>
  <link name="thumb_tip">
    <!-- massless frame at the contact-sphere centre: no <inertial>; the sphere mass is in link_15 -->
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.012"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.012"/></geometry>
    </collision>
  </link>
  <joint name="thumb_tip_joint" type="fixed">
    <parent link="link_15"/>
    <child link="thumb_tip"/>
    <origin xyz="0 0 0.0423" rpy="0 0 0"/>
  </joint>
</robot>
