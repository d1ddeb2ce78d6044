<?xml version="1.0"?>
<!--
  industrial_quadruped.urdf: kestrel's own description of a 30 kg-class industrial quadruped,
  written for kestrel (not derived from any vendor's files). Dimensions, masses and actuator
  figures are in the range published for robots of the ANYmal C / Spot class: about 31 kg,
  0.60 m x 0.30 m body, 0.30 m thigh and shank (hips about 0.55 m up in a bent stance),
  12 revolute leg joints (HAA abduction, HFE hip flexion, KFE knee) of 80-90 N m and
  10-12 rad/s, capsule legs and spherical feet.

  It is written in the idioms real ROS descriptions use, which kestrel must load by default:
  - a massless root link `base` carrying the body's geometry, with the body's mass on the
    child `base_inertia` fixed to it (the KDL idiom: "KDL cannot have inertia on the base
    link");
  - massless sensor frames on fixed joints (`imu_link`, `front_camera`, `lidar_frame`), one
    with an all-zero <inertial>;
  - joint limits of +-1e16, the Gazebo/SDF spelling of "unlimited": on the continuous rotor
    joints, and on the lidar turret, a revolute joint so written by SDF converters;
  - motor-rotor leaf links on continuous joints, with a rotor inertia but mass 0 and no
    geometry (`*_rotor`), which kestrel folds into their parents;
  - a <gazebo> element, which kestrel skips as ROS tools do.
-->
<robot name="kestrel_industrial_quadruped">

  <!-- Body: geometry on the massless root, mass on a child fixed to it (KDL idiom). -->
  <link name="base">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.60 0.30 0.16"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.60 0.30 0.16"/></geometry>
    </collision>
  </link>
  <joint name="base_to_base_inertia" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="base_inertia"/>
  </joint>
  <link name="base_inertia">
    <inertial>
      <origin xyz="0.0 0.0 0.01" rpy="0 0 0"/>
      <mass value="14.0"/>
      <inertia ixx="0.1349" ixy="0.0" ixz="0.0012" iyy="0.4499" iyz="0.0" izz="0.5250"/>
    </inertial>
  </link>

  <!-- Sensor frames: no mass. -->
  <link name="imu_link"/>
  <joint name="imu_joint" type="fixed">
    <origin xyz="0.05 0 0.03" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="imu_link"/>
  </joint>
  <link name="front_camera">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0.0" ixz="0.0" iyy="0" iyz="0.0" izz="0"/>
    </inertial>
  </link>
  <joint name="front_camera_joint" type="fixed">
    <origin xyz="0.31 0 0.02" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="front_camera"/>
  </joint>

  <!-- Lidar turret: turns without limit, written the SDF way (a revolute joint of +-1e16). -->
  <link name="lidar_head">
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00062" ixy="0.0" ixz="0.0" iyy="0.00062" iyz="0.0" izz="0.00075"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.07"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.07"/></geometry>
    </collision>
  </link>
  <joint name="lidar_spin" type="revolute">
    <origin xyz="-0.15 0 0.08" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="lidar_head"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e16" upper="1e16" effort="2" velocity="20"/>
  </joint>
  <link name="lidar_frame"/>
  <joint name="lidar_frame_joint" type="fixed">
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <parent link="lidar_head"/>
    <child link="lidar_frame"/>
  </joint>

  <!-- LF leg: HAA (abduction, about x), HFE (hip, about y), KFE (knee, about y). -->
  <joint name="LF_HAA" type="revolute">
    <origin xyz="0.30 0.10 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="LF_HIP"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.72" upper="0.49" effort="80" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="LF_HIP">
    <inertial>
      <origin xyz="0 0.05 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001805" ixy="0.0" ixz="0.0" iyy="0.002118" iyz="0.0" izz="0.001805"/>
    </inertial>
    <visual>
      <origin xyz="0 0.05 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.05 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="LF_HAA_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="LF_HAA_rotor_joint" type="continuous">
    <origin xyz="0.22 0.10 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="LF_HAA_rotor"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <joint name="LF_HFE" type="revolute">
    <origin xyz="0 0.09 0" rpy="0 0 0"/>
    <parent link="LF_HIP"/>
    <child link="LF_THIGH"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="80" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="LF_THIGH">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0158" ixy="0.0" ixz="0.0" iyy="0.0158" iyz="0.0" izz="0.0016"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.04" length="0.22"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.04" length="0.22"/></geometry>
    </collision>
  </link>
  <link name="LF_HFE_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="LF_HFE_rotor_joint" type="continuous">
    <origin xyz="0 0.04 0" rpy="0 0 0"/>
    <parent link="LF_HIP"/>
    <child link="LF_HFE_rotor"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <joint name="LF_KFE" type="revolute">
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <parent link="LF_THIGH"/>
    <child link="LF_SHANK"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="0.05" effort="90" velocity="12"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="LF_KFE_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="LF_KFE_rotor_joint" type="continuous">
    <origin xyz="0 0.03 -0.02" rpy="0 0 0"/>
    <parent link="LF_THIGH"/>
    <child link="LF_KFE_rotor"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <link name="LF_SHANK">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="0.55"/>
      <inertia ixx="0.004211" ixy="0.0" ixz="0.0" iyy="0.004211" iyz="0.0" izz="0.000172"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.025" length="0.24"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.025" length="0.24"/></geometry>
    </collision>
  </link>
  <joint name="LF_shank_to_foot" type="fixed">
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <parent link="LF_SHANK"/>
    <child link="LF_FOOT"/>
  </joint>
  <link name="LF_FOOT">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-5" ixy="0.0" ixz="0.0" iyy="3.6e-5" iyz="0.0" izz="3.6e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>

  <!-- RF leg: HAA (abduction, about x), HFE (hip, about y), KFE (knee, about y). -->
  <joint name="RF_HAA" type="revolute">
    <origin xyz="0.30 -0.10 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RF_HIP"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.49" upper="0.72" effort="80" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="RF_HIP">
    <inertial>
      <origin xyz="0 -0.05 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001805" ixy="0.0" ixz="0.0" iyy="0.002118" iyz="0.0" izz="0.001805"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.05 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.05 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="RF_HAA_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="RF_HAA_rotor_joint" type="continuous">
    <origin xyz="0.22 -0.10 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RF_HAA_rotor"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <joint name="RF_HFE" type="revolute">
    <origin xyz="0 -0.09 0" rpy="0 0 0"/>
    <parent link="RF_HIP"/>
    <child link="RF_THIGH"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="80" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="RF_THIGH">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0158" ixy="0.0" ixz="0.0" iyy="0.0158" iyz="0.0" izz="0.0016"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.04" length="0.22"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.04" length="0.22"/></geometry>
    </collision>
  </link>
  <link name="RF_HFE_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="RF_HFE_rotor_joint" type="continuous">
    <origin xyz="0 -0.04 0" rpy="0 0 0"/>
    <parent link="RF_HIP"/>
    <child link="RF_HFE_rotor"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <joint name="RF_KFE" type="revolute">
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <parent link="RF_THIGH"/>
    <child link="RF_SHANK"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="0.05" effort="90" velocity="12"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="RF_KFE_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="RF_KFE_rotor_joint" type="continuous">
    <origin xyz="0 -0.03 -0.02" rpy="0 0 0"/>
    <parent link="RF_THIGH"/>
    <child link="RF_KFE_rotor"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <link name="RF_SHANK">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="0.55"/>
      <inertia ixx="0.004211" ixy="0.0" ixz="0.0" iyy="0.004211" iyz="0.0" izz="0.000172"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.025" length="0.24"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.025" length="0.24"/></geometry>
    </collision>
  </link>
  <joint name="RF_shank_to_foot" type="fixed">
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <parent link="RF_SHANK"/>
    <child link="RF_FOOT"/>
  </joint>
  <link name="RF_FOOT">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-5" ixy="0.0" ixz="0.0" iyy="3.6e-5" iyz="0.0" izz="3.6e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>

  <!-- LH leg: HAA (abduction, about x), HFE (hip, about y), KFE (knee, about y). -->
  <joint name="LH_HAA" type="revolute">
    <origin xyz="-0.30 0.10 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="LH_HIP"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.72" upper="0.49" effort="80" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="LH_HIP">
    <inertial>
      <origin xyz="0 0.05 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001805" ixy="0.0" ixz="0.0" iyy="0.002118" iyz="0.0" izz="0.001805"/>
    </inertial>
    <visual>
      <origin xyz="0 0.05 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.05 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="LH_HAA_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="LH_HAA_rotor_joint" type="continuous">
    <origin xyz="-0.22 0.10 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="LH_HAA_rotor"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <joint name="LH_HFE" type="revolute">
    <origin xyz="0 0.09 0" rpy="0 0 0"/>
    <parent link="LH_HIP"/>
    <child link="LH_THIGH"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="80" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="LH_THIGH">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0158" ixy="0.0" ixz="0.0" iyy="0.0158" iyz="0.0" izz="0.0016"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.04" length="0.22"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.04" length="0.22"/></geometry>
    </collision>
  </link>
  <link name="LH_HFE_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="LH_HFE_rotor_joint" type="continuous">
    <origin xyz="0 0.04 0" rpy="0 0 0"/>
    <parent link="LH_HIP"/>
    <child link="LH_HFE_rotor"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <joint name="LH_KFE" type="revolute">
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <parent link="LH_THIGH"/>
    <child link="LH_SHANK"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="0.05" effort="90" velocity="12"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="LH_KFE_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="LH_KFE_rotor_joint" type="continuous">
    <origin xyz="0 0.03 -0.02" rpy="0 0 0"/>
    <parent link="LH_THIGH"/>
    <child link="LH_KFE_rotor"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <link name="LH_SHANK">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="0.55"/>
      <inertia ixx="0.004211" ixy="0.0" ixz="0.0" iyy="0.004211" iyz="0.0" izz="0.000172"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.025" length="0.24"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.025" length="0.24"/></geometry>
    </collision>
  </link>
  <joint name="LH_shank_to_foot" type="fixed">
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <parent link="LH_SHANK"/>
    <child link="LH_FOOT"/>
  </joint>
  <link name="LH_FOOT">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-5" ixy="0.0" ixz="0.0" iyy="3.6e-5" iyz="0.0" izz="3.6e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>

  <!-- RH leg: HAA (abduction, about x), HFE (hip, about y), KFE (knee, about y). -->
  <joint name="RH_HAA" type="revolute">
    <origin xyz="-0.30 -0.10 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RH_HIP"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.49" upper="0.72" effort="80" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="RH_HIP">
    <inertial>
      <origin xyz="0 -0.05 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001805" ixy="0.0" ixz="0.0" iyy="0.002118" iyz="0.0" izz="0.001805"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.05 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.05 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="RH_HAA_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="RH_HAA_rotor_joint" type="continuous">
    <origin xyz="-0.22 -0.10 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RH_HAA_rotor"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <joint name="RH_HFE" type="revolute">
    <origin xyz="0 -0.09 0" rpy="0 0 0"/>
    <parent link="RH_HIP"/>
    <child link="RH_THIGH"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="80" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="RH_THIGH">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0158" ixy="0.0" ixz="0.0" iyy="0.0158" iyz="0.0" izz="0.0016"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.04" length="0.22"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.04" length="0.22"/></geometry>
    </collision>
  </link>
  <link name="RH_HFE_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="RH_HFE_rotor_joint" type="continuous">
    <origin xyz="0 -0.04 0" rpy="0 0 0"/>
    <parent link="RH_HIP"/>
    <child link="RH_HFE_rotor"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <joint name="RH_KFE" type="revolute">
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <parent link="RH_THIGH"/>
    <child link="RH_SHANK"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="0.05" effort="90" velocity="12"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="RH_KFE_rotor">
    <!-- the rotor inertia as a motor datasheet gives it; the mass is counted in the housing -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="2.0e-5" ixy="0.0" ixz="0.0" iyy="2.0e-5" iyz="0.0" izz="3.5e-5"/>
    </inertial>
  </link>
  <joint name="RH_KFE_rotor_joint" type="continuous">
    <origin xyz="0 -0.03 -0.02" rpy="0 0 0"/>
    <parent link="RH_THIGH"/>
    <child link="RH_KFE_rotor"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1e16" upper="1e16" effort="0" velocity="0"/>
  </joint>
  <link name="RH_SHANK">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="0.55"/>
      <inertia ixx="0.004211" ixy="0.0" ixz="0.0" iyy="0.004211" iyz="0.0" izz="0.000172"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.025" length="0.24"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><capsule radius="0.025" length="0.24"/></geometry>
    </collision>
  </link>
  <joint name="RH_shank_to_foot" type="fixed">
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <parent link="RH_SHANK"/>
    <child link="RH_FOOT"/>
  </joint>
  <link name="RH_FOOT">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-5" ixy="0.0" ixz="0.0" iyy="3.6e-5" iyz="0.0" izz="3.6e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>

  <!-- Simulator settings for Gazebo: not URDF, skipped by kestrel. -->
  <gazebo reference="LF_FOOT">
    <mu1>0.8</mu1>
    <mu2>0.8</mu2>
  </gazebo>
</robot>
