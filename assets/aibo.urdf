<?xml version="1.0"?>
<!--
  kestrel's Aibo ERS-210-style quadruped.

  Built from the published ERS-210 leg geometry (Tekkotsu Motion/OldKinematics.cc, from
  CMPack'02, as quoted in shared/spec/aibo-gait.md), in metres; x forward, y left, z up:
    body centre to shoulder   (+-0.0595, +-0.0592, 0)
    shoulder to knee          front (0.0128, +-0.0005, -0.0640); hind (-0.0128, +-0.0005, -0.0640)
    knee to foot              front (-0.01888, 0, -0.06600);     hind (0.02936, 0, -0.07088)
    joint limits              rotator +-117 deg; abductor -11..97 deg; knee -27..147 deg
  The zero configuration is the published one: every joint at 0 with the links as above.
  The 0.5 mm lateral shoulder-to-knee offset points outwards on both sides (mirrored).

  ASSUMPTIONS (not published; chosen to be plausible, stated here so they can be changed):
  - Masses: torso 0.80 kg, head 0.15 kg (a fixed mass, no neck joints), per leg
    rotator 0.02 + upper leg 0.07 + lower leg 0.04 + foot 0.01 kg: 1.51 kg in all
    (the ERS-210A weighs about 1.5 kg).
  - Every inertia is that of the link's collision primitive at the link's mass (uniform
    density): boxes m(b^2+c^2)/12, solid cylinders m(3r^2+L^2)/12 and mr^2/2, solid spheres
    2mr^2/5; the inertial frame is the primitive's frame (rpy given where it is tilted).
  - Collision shapes are primitives: a 0.16 x 0.09 x 0.07 m torso box, a 35 mm head sphere,
    cylinders along each leg segment, and a 10 mm foot sphere at each published foot point.
  - Axes: rotator = pitch about +y (positive swings the leg backwards); abductor = roll about
    +x on the left legs and -x on the right legs, so that positive is always outwards, which
    is what makes the published -11..97 deg range mean "slightly in to far out"; knee = pitch
    about +y on the front legs (their knees point forwards, positive folds the foot back up)
    and -y on the hind legs (knees point backwards), so positive always folds the leg.
  - Servos: small hobby-class servos, effort 1.2 N m and velocity 6 rad/s (no-load speed; the
    simulator's available torque falls linearly to zero at this speed), viscous damping
    0.02 N m s/rad and friction 0 in <dynamics>. Rotor armature is a simulator setting.
-->
<robot name="kestrel_aibo_ers210">
  <!-- Torso: box 0.16 x 0.09 x 0.07 m, 0.80 kg. -->
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000866667" ixy="0" ixz="0" iyy="0.00203333" iyz="0" izz="0.00224667"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.16 0.09 0.07"/></geometry>
    </collision>
  </link>
  <!-- Head: a fixed 0.15 kg sphere of radius 35 mm ahead of and above the torso. -->
  <link name="head">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="7.35e-05" ixy="0" ixz="0" iyy="7.35e-05" iyz="0" izz="7.35e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>
  <joint name="neck_fixed" type="fixed">
    <origin xyz="0.105 0 0.055" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="head"/>
  </joint>
  <!-- front left leg -->
  <link name="fl_shoulder">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1.79167e-06" ixy="0" ixz="0" iyy="1.79167e-06" iyz="0" izz="2.25e-06"/>
    </inertial>
  </link>
  <link name="fl_upper_leg">
    <inertial>
      <origin xyz="0.0064 0.00025 -0.032" rpy="0 -0.197396 0"/>
      <mass value="0.07"/>
      <inertia ixx="2.73705e-05" ixy="0" ixz="0" iyy="2.73705e-05" iyz="0" izz="5.04e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.0064 0.00025 -0.032" rpy="0 -0.197396 0"/>
      <geometry><cylinder radius="0.012" length="0.0652694"/></geometry>
    </collision>
  </link>
  <link name="fl_lower_leg">
    <inertial>
      <origin xyz="-0.00944 0 -0.033" rpy="0 0.27862 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.63482e-05" ixy="0" ixz="0" iyy="1.63482e-05" iyz="0" izz="1.28e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.00944 0 -0.033" rpy="0 0.27862 0"/>
      <geometry><cylinder radius="0.008" length="0.0686473"/></geometry>
    </collision>
  </link>
  <link name="fl_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="4e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>
  <joint name="fl_rotator" type="revolute">
    <origin xyz="0.0595 0.0592 0" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="fl_shoulder"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.04204" upper="2.04204" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="fl_abductor" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="fl_shoulder"/>
    <child link="fl_upper_leg"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.191986" upper="1.69297" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="fl_knee" type="revolute">
    <origin xyz="0.0128 0.0005 -0.064" rpy="0 0 0"/>
    <parent link="fl_upper_leg"/>
    <child link="fl_lower_leg"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.471239" upper="2.56563" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="fl_foot_fixed" type="fixed">
    <origin xyz="-0.01888 0 -0.066" rpy="0 0 0"/>
    <parent link="fl_lower_leg"/>
    <child link="fl_foot"/>
  </joint>
  <!-- front right leg -->
  <link name="fr_shoulder">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1.79167e-06" ixy="0" ixz="0" iyy="1.79167e-06" iyz="0" izz="2.25e-06"/>
    </inertial>
  </link>
  <link name="fr_upper_leg">
    <inertial>
      <origin xyz="0.0064 -0.00025 -0.032" rpy="0 -0.197396 0"/>
      <mass value="0.07"/>
      <inertia ixx="2.73705e-05" ixy="0" ixz="0" iyy="2.73705e-05" iyz="0" izz="5.04e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.0064 -0.00025 -0.032" rpy="0 -0.197396 0"/>
      <geometry><cylinder radius="0.012" length="0.0652694"/></geometry>
    </collision>
  </link>
  <link name="fr_lower_leg">
    <inertial>
      <origin xyz="-0.00944 0 -0.033" rpy="0 0.27862 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.63482e-05" ixy="0" ixz="0" iyy="1.63482e-05" iyz="0" izz="1.28e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.00944 0 -0.033" rpy="0 0.27862 0"/>
      <geometry><cylinder radius="0.008" length="0.0686473"/></geometry>
    </collision>
  </link>
  <link name="fr_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="4e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>
  <joint name="fr_rotator" type="revolute">
    <origin xyz="0.0595 -0.0592 0" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="fr_shoulder"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.04204" upper="2.04204" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="fr_abductor" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="fr_shoulder"/>
    <child link="fr_upper_leg"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.191986" upper="1.69297" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="fr_knee" type="revolute">
    <origin xyz="0.0128 -0.0005 -0.064" rpy="0 0 0"/>
    <parent link="fr_upper_leg"/>
    <child link="fr_lower_leg"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.471239" upper="2.56563" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="fr_foot_fixed" type="fixed">
    <origin xyz="-0.01888 0 -0.066" rpy="0 0 0"/>
    <parent link="fr_lower_leg"/>
    <child link="fr_foot"/>
  </joint>
  <!-- hind left leg -->
  <link name="hl_shoulder">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1.79167e-06" ixy="0" ixz="0" iyy="1.79167e-06" iyz="0" izz="2.25e-06"/>
    </inertial>
  </link>
  <link name="hl_upper_leg">
    <inertial>
      <origin xyz="-0.0064 0.00025 -0.032" rpy="0 0.197396 0"/>
      <mass value="0.07"/>
      <inertia ixx="2.73705e-05" ixy="0" ixz="0" iyy="2.73705e-05" iyz="0" izz="5.04e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.0064 0.00025 -0.032" rpy="0 0.197396 0"/>
      <geometry><cylinder radius="0.012" length="0.0652694"/></geometry>
    </collision>
  </link>
  <link name="hl_lower_leg">
    <inertial>
      <origin xyz="0.01468 0 -0.03544" rpy="0 -0.392706 0"/>
      <mass value="0.04"/>
      <inertia ixx="2.02599e-05" ixy="0" ixz="0" iyy="2.02599e-05" iyz="0" izz="1.28e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.01468 0 -0.03544" rpy="0 -0.392706 0"/>
      <geometry><cylinder radius="0.008" length="0.0767202"/></geometry>
    </collision>
  </link>
  <link name="hl_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="4e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>
  <joint name="hl_rotator" type="revolute">
    <origin xyz="-0.0595 0.0592 0" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="hl_shoulder"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.04204" upper="2.04204" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="hl_abductor" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="hl_shoulder"/>
    <child link="hl_upper_leg"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.191986" upper="1.69297" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="hl_knee" type="revolute">
    <origin xyz="-0.0128 0.0005 -0.064" rpy="0 0 0"/>
    <parent link="hl_upper_leg"/>
    <child link="hl_lower_leg"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.471239" upper="2.56563" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="hl_foot_fixed" type="fixed">
    <origin xyz="0.02936 0 -0.07088" rpy="0 0 0"/>
    <parent link="hl_lower_leg"/>
    <child link="hl_foot"/>
  </joint>
  <!-- hind right leg -->
  <link name="hr_shoulder">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1.79167e-06" ixy="0" ixz="0" iyy="1.79167e-06" iyz="0" izz="2.25e-06"/>
    </inertial>
  </link>
  <link name="hr_upper_leg">
    <inertial>
      <origin xyz="-0.0064 -0.00025 -0.032" rpy="0 0.197396 0"/>
      <mass value="0.07"/>
      <inertia ixx="2.73705e-05" ixy="0" ixz="0" iyy="2.73705e-05" iyz="0" izz="5.04e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.0064 -0.00025 -0.032" rpy="0 0.197396 0"/>
      <geometry><cylinder radius="0.012" length="0.0652694"/></geometry>
    </collision>
  </link>
  <link name="hr_lower_leg">
    <inertial>
      <origin xyz="0.01468 0 -0.03544" rpy="0 -0.392706 0"/>
      <mass value="0.04"/>
      <inertia ixx="2.02599e-05" ixy="0" ixz="0" iyy="2.02599e-05" iyz="0" izz="1.28e-06"/>
    </inertial>
    <collision>
      <origin xyz="0.01468 0 -0.03544" rpy="0 -0.392706 0"/>
      <geometry><cylinder radius="0.008" length="0.0767202"/></geometry>
    </collision>
  </link>
  <link name="hr_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="4e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>
  <joint name="hr_rotator" type="revolute">
    <origin xyz="-0.0595 -0.0592 0" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="hr_shoulder"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.04204" upper="2.04204" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="hr_abductor" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="hr_shoulder"/>
    <child link="hr_upper_leg"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.191986" upper="1.69297" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="hr_knee" type="revolute">
    <origin xyz="-0.0128 -0.0005 -0.064" rpy="0 0 0"/>
    <parent link="hr_upper_leg"/>
    <child link="hr_lower_leg"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.471239" upper="2.56563" effort="1.2" velocity="6.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <joint name="hr_foot_fixed" type="fixed">
    <origin xyz="0.02936 0 -0.07088" rpy="0 0 0"/>
    <parent link="hr_lower_leg"/>
    <child link="hr_foot"/>
  </joint>
</robot>
