<?xml version="1.0"?>
<!--
  kestrel's hover helicopter: an XCell Tempest-class model helicopter, the airframe the
  published hover model (helicopter-hover.md) was identified on.

  This file gives kestrel the body's mass, inertia and collision shapes. The simulator merges
  every link joined by fixed joints into ONE rapier rigid body (the published model treats
  the helicopter as a single rigid body; rotor and tail dynamics are inside its identified
  coefficients), so only the combined mass, centre of mass and inertia matter for flight.

  Frames: this file follows the URDF / ROS REP 103 convention (x forward, y left, z up).
  kestrel converts to the model's body frame (x forward, y right, z down) at one boundary,
  in kestrel_sim::helicopter::body.

  Stated assumptions (masses are typical of the class, not measured on a specific airframe):
    fuselage    4.00 kg  box 0.70 x 0.22 x 0.30 m (frame, engine, fuel, avionics)
    tail_boom   0.35 kg  cylinder r 0.025 m, length 0.90 m
    rotor_disc  0.60 kg  main blades as a thin disc r 0.90 m, 0.02 m thick, 0.35 m above the
                         fuselage centre (collision shape: the rotor's swept disc)
    tail_rotor  0.05 kg  disc r 0.12 m, 0.01 m thick, on the right of the boom's end
    total       5.00 kg
  Inertias are those of the stated uniform solids about their own centres (box:
  m (b^2 + c^2) / 12; cylinder: m r^2 / 2 about the axis, m (3 r^2 + L^2) / 12 across).
-->
<robot name="kestrel_xcell_helicopter">
  <link name="fuselage">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.046133" ixy="0" ixz="0" iyy="0.193333" iyz="0" izz="0.179467"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.70 0.22 0.30"/></geometry>
    </collision>
  </link>

  <link name="tail_boom">
    <!-- The link frame has its x axis along the boom; URDF cylinders lie along z, so the
         shape and its inertia are turned by 90 degrees about y. -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.000109" ixy="0" ixz="0" iyy="0.023680" iyz="0" izz="0.023680"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.025" length="0.90"/></geometry>
    </collision>
  </link>

  <link name="rotor_disc">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.60"/>
      <inertia ixx="0.121520" ixy="0" ixz="0" iyy="0.121520" iyz="0" izz="0.243000"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.90" length="0.02"/></geometry>
    </collision>
  </link>

  <link name="tail_rotor">
    <!-- The tail rotor spins about the boom's lateral (y) axis. -->
    <inertial>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.000180" ixy="0" ixz="0" iyy="0.000180" iyz="0" izz="0.000360"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.12" length="0.01"/></geometry>
    </collision>
  </link>

  <joint name="fuselage_to_tail_boom" type="fixed">
    <parent link="fuselage"/>
    <child link="tail_boom"/>
    <origin xyz="-0.80 0 0.05" rpy="0 0 0"/>
  </joint>

  <joint name="fuselage_to_rotor" type="fixed">
    <parent link="fuselage"/>
    <child link="rotor_disc"/>
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
  </joint>

  <joint name="tail_boom_to_tail_rotor" type="fixed">
    <parent link="tail_boom"/>
    <child link="tail_rotor"/>
    <origin xyz="-0.45 -0.05 0.05" rpy="0 0 0"/>
  </joint>
</robot>
