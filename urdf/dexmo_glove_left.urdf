<?xml version="1.0"?>
<!--
  telehand: Dexmo haptic glove modelled as a LEFT human hand. No public
  kinematic model of the glove exists (reference/allegro-hand.md); this is the
  project's own model, written from the numbers below.

  Exactly 11 revolute joints = the glove's 11 encoders:
    index/middle/ring/little: <finger>_split (MCP abduction, axis +x = palm
    normal), then <finger>_bend (MCP flexion, axis +y);
    thumb: thumb_cmc_abduction, thumb_cmc_flexion, thumb_mcp_bend.
  Frame convention as the Allegro model (palm frame base_link, fingers along
  +z, palm normal +x, flexion toward +x) but MIRRORED for a left hand: the
  index finger and the thumb are at -y. Origin: middle-finger MCP joint centre.

  Distal to each bend encoder the finger is rigid, held at a fixed nominal
  relaxed curl (assumed, not measured): PIP 0.35 rad, DIP 0.17 rad
  (fixed joints <finger>_pip, <finger>_dip); thumb IP 0.17 rad (thumb_ip).
  Fingertip frames <finger>_tip (index_tip, middle_tip, ring_tip, little_tip,
  thumb_tip) are massless links (no <inertial>) at the fingertip pad: the
  centre of a sphere of the distal segment's radius fitting the fingertip end
  (distal length minus that radius along the distal segment), like the
  Allegro's contact-sphere centres.

  Segment lengths: Buchholz B., Armstrong T.J., Goldstein S.A. (1992),
  "Anthropometric data for describing the kinematics of the human hand",
  Ergonomics 35(3):261-273, segment length / hand length coefficients
  (values as widely reproduced; transcribed from memory, not re-checked
  against the paper here), for a hand length HL = 0.19 m (wrist crease to
  middle fingertip, about a 50th-percentile adult hand; our choice):
    metacarpal / proximal / middle / distal
    index  (0.374, 0.245, 0.143, 0.097)   middle (0.373, 0.266, 0.17, 0.108)
    ring   (0.336, 0.244, 0.165, 0.107)   little (0.295, 0.204, 0.117, 0.093)
    thumb metacarpal / proximal / distal (0.251, 0.196, 0.158)
  Finger MCP joints lie on x = 0 at y = {'index': -0.022, 'middle': 0.0, 'ring': 0.02, 'little': 0.038} m; their z follows from the
  metacarpal lengths with all finger CMC joints on one row z = -0.07087 m
  (metacarpals parallel to z: a simplification). Thumb CMC at (0.005, -0.02, -0.058) m.

  Limits (rad; round physiological ranges in the span of common clinical
  range-of-motion norms; our choice): split index/ring +-0.35, middle +-0.26,
  little +-0.44; bend -0.35..1.57 (20 deg hyperextension .. 90 deg flexion);
  thumb_cmc_abduction -0.17..1.05, thumb_cmc_flexion -0.35..0.70,
  thumb_mcp_bend -0.17..0.87. effort 0.3 N m, velocity 10.0 rad/s on every
  encoder (nominal: the glove is a sensor; Dexmo's brake torque is not
  published here).

  INERTIA (estimate): tissue density 1100 kg/m^3; phalanges and the thumb
  metacarpal as solid cylinders along z (radii in the link comments), the palm
  as a solid box, the two massless-by-nature intermediate links between
  coincident encoder axes (<finger>_knuckle, thumb_cmc) as tissue spheres of
  radius 0.006 m so every moving link has mass. TOTAL 0.3384 kg
  (palm 0.1848 kg).
-->
<robot name="dexmo_glove_left">
  <link name="base_link">
    <!-- palm: solid box 0.03 x 0.079 x 0.07087 m (thickness x breadth x middle-metacarpal length) -->
    <inertial>
      <origin xyz="0 0.0075 -0.035435" rpy="0 0 0"/>
      <mass value="1.847581e-01"/>
      <inertia ixx="1.734194e-04" ixy="0" ixz="0" iyy="9.118669e-05" iyz="0" izz="1.099465e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0075 -0.035435" rpy="0 0 0"/>
      <geometry><box size="0.03 0.079 0.07087"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.0075 -0.035435" rpy="0 0 0"/>
      <geometry><box size="0.03 0.079 0.07087"/></geometry>
    </collision>
  </link>

  <!-- ===== index: MCP at (0, -0.022, 0.00019); proximal 0.04655 m, middle 0.02717 m, distal 0.01843 m ===== -->
  <joint name="index_split" type="revolute">
    <!-- encoder: MCP abduction about the palm normal; + = toward the thumb (-y) -->
    <parent link="base_link"/>
    <child link="index_knuckle"/>
    <origin xyz="0 -0.022 0.00019" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.35" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="index_knuckle">
    <!-- MCP knuckle between split and bend: tissue sphere r = 0.006 m -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="9.952566e-04"/>
      <inertia ixx="1.433169e-08" ixy="0" ixz="0" iyy="1.433169e-08" iyz="0" izz="1.433169e-08"/>
    </inertial>
  </link>
  <joint name="index_bend" type="revolute">
    <!-- encoder: MCP flexion; + = flexion toward the palm side (+x) -->
    <parent link="index_knuckle"/>
    <child link="index_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.35" upper="1.57" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="index_proximal">
    <!-- proximal phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.023275" rpy="0 0 0"/>
      <mass value="1.451809e-02"/>
      <inertia ixx="2.949171e-06" ixy="0" ixz="0" iyy="2.949171e-06" iyz="0" izz="6.551288e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.023275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0095" length="0.04655"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.023275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0095" length="0.04655"/></geometry>
    </collision>
  </link>
  <joint name="index_pip" type="fixed">
    <parent link="index_proximal"/>
    <child link="index_middle"/>
    <origin xyz="0 0 0.04655" rpy="0 0.35 0"/>
  </joint>
  <link name="index_middle">
    <!-- middle phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.013585" rpy="0 0 0"/>
      <mass value="6.783753e-03"/>
      <inertia ixx="5.398505e-07" ixy="0" ixz="0" iyy="5.398505e-07" iyz="0" izz="2.450631e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.013585" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0085" length="0.02717"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.013585" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0085" length="0.02717"/></geometry>
    </collision>
  </link>
  <joint name="index_dip" type="fixed">
    <parent link="index_middle"/>
    <child link="index_distal"/>
    <origin xyz="0 0 0.02717" rpy="0 0.17 0"/>
  </joint>
  <link name="index_distal">
    <!-- distal phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.009215" rpy="0 0 0"/>
      <mass value="3.582535e-03"/>
      <inertia ixx="1.517845e-07" ixy="0" ixz="0" iyy="1.517845e-07" iyz="0" izz="1.007588e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.009215" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.01843"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.009215" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.01843"/></geometry>
    </collision>
  </link>
  <joint name="index_tip_joint" type="fixed">
    <parent link="index_distal"/>
    <child link="index_tip"/>
    <origin xyz="0 0 0.01093" rpy="0 0 0"/>
  </joint>
  <link name="index_tip">
    <!-- massless fingertip-pad frame (no <inertial>), centre of a sphere of radius 0.0075 m -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0075"/></geometry>
    </collision>
  </link>

  <!-- ===== middle: MCP at (0, 0.0, 0); proximal 0.05054 m, middle 0.0323 m, distal 0.02052 m ===== -->
  <joint name="middle_split" type="revolute">
    <!-- encoder: MCP abduction about the palm normal; + = toward the thumb (-y) -->
    <parent link="base_link"/>
    <child link="middle_knuckle"/>
    <origin xyz="0 0.0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.26" upper="0.26" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="middle_knuckle">
    <!-- MCP knuckle between split and bend: tissue sphere r = 0.006 m -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="9.952566e-04"/>
      <inertia ixx="1.433169e-08" ixy="0" ixz="0" iyy="1.433169e-08" iyz="0" izz="1.433169e-08"/>
    </inertial>
  </link>
  <joint name="middle_bend" type="revolute">
    <!-- encoder: MCP flexion; + = flexion toward the palm side (+x) -->
    <parent link="middle_knuckle"/>
    <child link="middle_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.35" upper="1.57" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="middle_proximal">
    <!-- proximal phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.02527" rpy="0 0 0"/>
      <mass value="1.746537e-02"/>
      <inertia ixx="4.154272e-06" ixy="0" ixz="0" iyy="4.154272e-06" iyz="0" izz="8.732685e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.02527" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.05054"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.02527" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.05054"/></geometry>
    </collision>
  </link>
  <joint name="middle_pip" type="fixed">
    <parent link="middle_proximal"/>
    <child link="middle_middle"/>
    <origin xyz="0 0 0.05054" rpy="0 0.35 0"/>
  </joint>
  <link name="middle_middle">
    <!-- middle phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.01615" rpy="0 0 0"/>
      <mass value="9.041284e-03"/>
      <inertia ixx="9.691427e-07" ixy="0" ixz="0" iyy="9.691427e-07" iyz="0" izz="3.661720e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01615" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.0323"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.01615" rpy="0 0 0"/>
      <geometry><cylinder radius="0.009" length="0.0323"/></geometry>
    </collision>
  </link>
  <joint name="middle_dip" type="fixed">
    <parent link="middle_middle"/>
    <child link="middle_distal"/>
    <origin xyz="0 0 0.0323" rpy="0 0.17 0"/>
  </joint>
  <link name="middle_distal">
    <!-- distal phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.01026" rpy="0 0 0"/>
      <mass value="4.538370e-03"/>
      <inertia ixx="2.318617e-07" ixy="0" ixz="0" iyy="2.318617e-07" iyz="0" izz="1.452278e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01026" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.02052"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.01026" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.02052"/></geometry>
    </collision>
  </link>
  <joint name="middle_tip_joint" type="fixed">
    <parent link="middle_distal"/>
    <child link="middle_tip"/>
    <origin xyz="0 0 0.01252" rpy="0 0 0"/>
  </joint>
  <link name="middle_tip">
    <!-- massless fingertip-pad frame (no <inertial>), centre of a sphere of radius 0.008 m -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
  </link>

  <!-- ===== ring: MCP at (0, 0.02, -0.00703); proximal 0.04636 m, middle 0.03135 m, distal 0.02033 m ===== -->
  <joint name="ring_split" type="revolute">
    <!-- encoder: MCP abduction about the palm normal; + = toward the thumb (-y) -->
    <parent link="base_link"/>
    <child link="ring_knuckle"/>
    <origin xyz="0 0.02 -0.00703" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.35" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="ring_knuckle">
    <!-- MCP knuckle between split and bend: tissue sphere r = 0.006 m -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="9.952566e-04"/>
      <inertia ixx="1.433169e-08" ixy="0" ixz="0" iyy="1.433169e-08" iyz="0" izz="1.433169e-08"/>
    </inertial>
  </link>
  <joint name="ring_bend" type="revolute">
    <!-- encoder: MCP flexion; + = flexion toward the palm side (+x) -->
    <parent link="ring_knuckle"/>
    <child link="ring_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.35" upper="1.57" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="ring_proximal">
    <!-- proximal phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.02318" rpy="0 0 0"/>
      <mass value="1.445883e-02"/>
      <inertia ixx="2.915864e-06" ixy="0" ixz="0" iyy="2.915864e-06" iyz="0" izz="6.524548e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.02318" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0095" length="0.04636"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.02318" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0095" length="0.04636"/></geometry>
    </collision>
  </link>
  <joint name="ring_pip" type="fixed">
    <parent link="ring_proximal"/>
    <child link="ring_middle"/>
    <origin xyz="0 0 0.04636" rpy="0 0.35 0"/>
  </joint>
  <link name="ring_middle">
    <!-- middle phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.015675" rpy="0 0 0"/>
      <mass value="7.827408e-03"/>
      <inertia ixx="7.824619e-07" ixy="0" ixz="0" iyy="7.824619e-07" iyz="0" izz="2.827651e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.015675" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0085" length="0.03135"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.015675" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0085" length="0.03135"/></geometry>
    </collision>
  </link>
  <joint name="ring_dip" type="fixed">
    <parent link="ring_middle"/>
    <child link="ring_distal"/>
    <origin xyz="0 0 0.03135" rpy="0 0.17 0"/>
  </joint>
  <link name="ring_distal">
    <!-- distal phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.010165" rpy="0 0 0"/>
      <mass value="3.951868e-03"/>
      <inertia ixx="1.916850e-07" ixy="0" ixz="0" iyy="1.916850e-07" iyz="0" izz="1.111463e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.010165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.02033"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.010165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.02033"/></geometry>
    </collision>
  </link>
  <joint name="ring_tip_joint" type="fixed">
    <parent link="ring_distal"/>
    <child link="ring_tip"/>
    <origin xyz="0 0 0.01283" rpy="0 0 0"/>
  </joint>
  <link name="ring_tip">
    <!-- massless fingertip-pad frame (no <inertial>), centre of a sphere of radius 0.0075 m -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0075"/></geometry>
    </collision>
  </link>

  <!-- ===== little: MCP at (0, 0.038, -0.01482); proximal 0.03876 m, middle 0.02223 m, distal 0.01767 m ===== -->
  <joint name="little_split" type="revolute">
    <!-- encoder: MCP abduction about the palm normal; + = toward the thumb (-y) -->
    <parent link="base_link"/>
    <child link="little_knuckle"/>
    <origin xyz="0 0.038 -0.01482" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.44" upper="0.44" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="little_knuckle">
    <!-- MCP knuckle between split and bend: tissue sphere r = 0.006 m -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="9.952566e-04"/>
      <inertia ixx="1.433169e-08" ixy="0" ixz="0" iyy="1.433169e-08" iyz="0" izz="1.433169e-08"/>
    </inertial>
  </link>
  <joint name="little_bend" type="revolute">
    <!-- encoder: MCP flexion; + = flexion toward the palm side (+x) -->
    <parent link="little_knuckle"/>
    <child link="little_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.35" upper="1.57" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="little_proximal">
    <!-- proximal phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.01938" rpy="0 0 0"/>
      <mass value="9.677522e-03"/>
      <inertia ixx="1.386376e-06" ixy="0" ixz="0" iyy="1.386376e-06" iyz="0" izz="3.496005e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01938" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0085" length="0.03876"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.01938" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0085" length="0.03876"/></geometry>
    </collision>
  </link>
  <joint name="little_pip" type="fixed">
    <parent link="little_proximal"/>
    <child link="little_middle"/>
    <origin xyz="0 0 0.03876" rpy="0 0.35 0"/>
  </joint>
  <link name="little_middle">
    <!-- middle phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.011115" rpy="0 0 0"/>
      <mass value="4.321202e-03"/>
      <inertia ixx="2.387186e-07" ixy="0" ixz="0" iyy="2.387186e-07" iyz="0" izz="1.215338e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.011115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.02223"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.011115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0075" length="0.02223"/></geometry>
    </collision>
  </link>
  <joint name="little_dip" type="fixed">
    <parent link="little_middle"/>
    <child link="little_distal"/>
    <origin xyz="0 0 0.02223" rpy="0 0.17 0"/>
  </joint>
  <link name="little_distal">
    <!-- distal phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.008835" rpy="0 0 0"/>
      <mass value="2.823559e-03"/>
      <inertia ixx="1.061068e-07" ixy="0" ixz="0" iyy="1.061068e-07" iyz="0" izz="6.528069e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.008835" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0068" length="0.01767"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.008835" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0068" length="0.01767"/></geometry>
    </collision>
  </link>
  <joint name="little_tip_joint" type="fixed">
    <parent link="little_distal"/>
    <child link="little_tip"/>
    <origin xyz="0 0 0.01087" rpy="0 0 0"/>
  </joint>
  <link name="little_tip">
    <!-- massless fingertip-pad frame (no <inertial>), centre of a sphere of radius 0.0068 m -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0068"/></geometry>
    </collision>
  </link>

  <!-- ===== thumb: CMC at (0.005, -0.02, -0.058); metacarpal 0.04769 m, proximal 0.03724 m, distal 0.03002 m ===== -->
  <joint name="thumb_cmc_abduction" type="revolute">
    <!-- encoder: CMC palmar abduction. Fixed rpy roll 0.7 rad spreads the rest thumb toward -y in the palm plane; + = out of the palm plane toward +x -->
    <parent link="base_link"/>
    <child link="thumb_cmc"/>
    <origin xyz="0.005 -0.02 -0.058" rpy="0.7 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.17" upper="1.05" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="thumb_cmc">
    <!-- CMC between the two CMC encoders: tissue sphere r = 0.006 m -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="9.952566e-04"/>
      <inertia ixx="1.433169e-08" ixy="0" ixz="0" iyy="1.433169e-08" iyz="0" izz="1.433169e-08"/>
    </inertial>
  </link>
  <joint name="thumb_cmc_flexion" type="revolute">
    <!-- encoder: CMC flexion; + = across the palm toward the little finger (+y) -->
    <parent link="thumb_cmc"/>
    <child link="thumb_metacarpal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.35" upper="0.7" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="thumb_metacarpal">
    <!-- thumb metacarpal: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.023845" rpy="0 0 0"/>
      <mass value="2.373189e-02"/>
      <inertia ixx="5.352206e-06" ixy="0" ixz="0" iyy="5.352206e-06" iyz="0" izz="1.708696e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.023845" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.04769"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.023845" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.04769"/></geometry>
    </collision>
  </link>
  <joint name="thumb_mcp_bend" type="revolute">
    <!-- encoder: thumb MCP flexion, parallel to the CMC flexion axis at q = 0 -->
    <parent link="thumb_metacarpal"/>
    <child link="thumb_proximal"/>
    <origin xyz="0 0 0.04769" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.17" upper="0.87" effort="0.3" velocity="10.0"/>
  </joint>
  <link name="thumb_proximal">
    <!-- thumb proximal phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.01862" rpy="0 0 0"/>
      <mass value="1.557176e-02"/>
      <inertia ixx="2.270644e-06" ixy="0" ixz="0" iyy="2.270644e-06" iyz="0" izz="9.420913e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01862" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.03724"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.01862" rpy="0 0 0"/>
      <geometry><cylinder radius="0.011" length="0.03724"/></geometry>
    </collision>
  </link>
  <joint name="thumb_ip" type="fixed">
    <parent link="thumb_proximal"/>
    <child link="thumb_distal"/>
    <origin xyz="0 0 0.03724" rpy="-0.17 0 0"/>
  </joint>
  <link name="thumb_distal">
    <!-- thumb distal phalanx: tissue cylinder -->
    <inertial>
      <origin xyz="0 0 0.01501" rpy="0 0 0"/>
      <mass value="1.037417e-02"/>
      <inertia ixx="1.038454e-06" ixy="0" ixz="0" iyy="1.038454e-06" iyz="0" izz="5.187084e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01501" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.03002"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.01501" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.03002"/></geometry>
    </collision>
  </link>
  <joint name="thumb_tip_joint" type="fixed">
    <parent link="thumb_distal"/>
    <child link="thumb_tip"/>
    <origin xyz="0 0 0.02002" rpy="0 0 0"/>
  </joint>
  <link name="thumb_tip">
    <!-- massless fingertip-pad frame (no <inertial>), centre of a sphere of radius 0.01 m -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>
</robot>
