<?xml version="1.0"?>
<!--
  omni_car: the four-wheel X-configured omni robot of the report.

  All wheel geometry comes from ../config/geometry.yaml (the one geometry shared with the
  simulator's contact model and the kinematics): wheel radius r, rim joint origins, the inset of
  the wheel mid-plane along the axle, base_link height, wheel angles gamma.

  Frames: base_footprint (on the floor) -> base_link (body centre) -> the four <wheel>_rim links
  (continuous <wheel>_rim_joint, axis z of the rim frame pointing to the robot centre; positive
  spin drives the hub along (-sin g, cos g) at position angle g), 8 passive rollers per wheel,
  sensor_lidar / sensor_cam / sensor_imu (fixed, original poses), and the 2-DOF turret
  de_link -> joint_1_link (yaw) -> 1_link -> joint_2_link (pitch) -> 2_link.

  Contact model: each rim's collision is ONE sphere of radius r centred on the wheel mid-plane
  (offset `inset` along +z of the rim frame). The simulator gives it anisotropic friction (full
  along the rolling direction, zero along the axle), which is what the free rollers do; the
  rollers are visual only (no collision), their joints are animated from the contact kinematics.

  Masses and inertias: solid primitives, I = standard formulas (listed at each link). Every
  inertial origin is unrotated (pybullet applies anisotropic friction in the inertial frame).
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="omni_car">
  <xacro:property name="geo" value="${load_yaml('../config/geometry.yaml')}"/>
  <xacro:property name="r_wheel" value="${geo['wheel_radius']}"/>
  <xacro:property name="w_wheel" value="${geo['wheel_width']}"/>
  <xacro:property name="inset" value="${geo['wheel_inset']}"/>
  <xacro:property name="h_base" value="${geo['base_link_height']}"/>

  <!-- Masses [kg]. The original's 1 kg base with I=diag(0.047,0.047,0.094) is about 7x too
       large for a 25 cm plate; its 0.08 kg rollers (x32 = 2.56 kg) are heavier than the body. -->
  <xacro:property name="m_base" value="1.2"/>     <!-- 0.25 x 0.25 x 0.05 m body, plates + battery -->
  <xacro:property name="m_rim" value="0.1"/>      <!-- hub + two side plates, as the original -->
  <xacro:property name="m_roller" value="0.015"/> <!-- r 10 mm x 30 mm rubber roller (~1.2 g/cm3) -->
  <xacro:property name="m_sensor" value="0.02"/>
  <xacro:property name="r_rim" value="0.0355"/>
  <xacro:property name="r_roller" value="0.010"/>
  <xacro:property name="l_roller" value="0.030"/>
  <xacro:property name="roller_offset" value="0.0275"/>  <!-- roller centre from the axle [m] -->
  <xacro:property name="roller_row" value="0.007"/>      <!-- half distance of the two rows [m] -->

  <material name="body"><color rgba="0.15 0.35 0.75 1"/></material>
  <material name="rim"><color rgba="0.75 0.75 0.78 1"/></material>
  <material name="roller"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="sensor"><color rgba="0.9 0.45 0.1 1"/></material>
  <material name="turret"><color rgba="0.3 0.5 0.3 1"/></material>

  <!-- Solid box m, size (x y z): Ixx = m/12 (y^2+z^2), Iyy = m/12 (x^2+z^2), Izz = m/12 (x^2+y^2). -->
  <xacro:macro name="box_inertial" params="m x y z *origin">
    <inertial>
      <xacro:insert_block name="origin"/>
      <mass value="${m}"/>
      <inertia ixx="${m / 12.0 * (y * y + z * z)}" ixy="0" ixz="0"
               iyy="${m / 12.0 * (x * x + z * z)}" iyz="0" izz="${m / 12.0 * (x * x + y * y)}"/>
    </inertial>
  </xacro:macro>
  <!-- Solid cylinder m, radius r, length l along z: Izz = m r^2/2, Ixx = Iyy = m (3 r^2 + l^2)/12. -->
  <xacro:macro name="cylinder_inertial" params="m r l *origin">
    <inertial>
      <xacro:insert_block name="origin"/>
      <mass value="${m}"/>
      <inertia ixx="${m * (3.0 * r * r + l * l) / 12.0}" ixy="0" ixz="0"
               iyy="${m * (3.0 * r * r + l * l) / 12.0}" iyz="0" izz="${m * r * r / 2.0}"/>
    </inertial>
  </xacro:macro>

  <link name="base_footprint"/>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 ${h_base}" rpy="0 0 0"/>
  </joint>

  <!-- Body: a 25 x 25 x 5 cm plate with its four corners cut out for the wheels (two crossed
       boxes). Inertia of the full solid box 0.25 x 0.25 x 0.05, 1.2 kg:
       Ixx = Iyy = 1.2/12 (0.25^2 + 0.05^2) = 0.0065, Izz = 1.2/12 (2 * 0.25^2) = 0.0125 kg m^2. -->
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.13 0.05"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.13 0.25 0.05"/></geometry>
      <material name="body"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.13 0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.13 0.25 0.05"/></geometry>
    </collision>
    <xacro:box_inertial m="${m_base}" x="0.25" y="0.25" z="0.05">
      <origin xyz="0 0 0" rpy="0 0 0"/>
    </xacro:box_inertial>
  </link>

  <!-- One passive roller k (0..7) of a wheel: two staggered rows of four, axis tangent to the
       rim circle (90-degree rollers). Roller frame z = roller axis. -->
  <xacro:macro name="rollers" params="wheel k">
    <xacro:if value="${k &lt; 8}">
      <xacro:property name="phi" value="${k * pi / 4.0}"/>
      <xacro:property name="zrow" value="${inset - roller_row if k % 2 == 0 else inset + roller_row}"/>
      <joint name="${wheel}_roller_${k}_joint" type="continuous">
        <parent link="${wheel}_rim"/>
        <child link="${wheel}_roller_${k}"/>
        <origin xyz="${roller_offset * cos(phi)} ${roller_offset * sin(phi)} ${zrow}"
                rpy="${-pi / 2.0} 0 ${phi}"/>
        <axis xyz="0 0 1"/>
      </joint>
      <link name="${wheel}_roller_${k}">
        <visual>
          <origin xyz="0 0 0" rpy="0 0 0"/>
          <geometry><cylinder radius="${r_roller}" length="${l_roller}"/></geometry>
          <material name="roller"/>
        </visual>
        <xacro:cylinder_inertial m="${m_roller}" r="${r_roller}" l="${l_roller}">
          <origin xyz="0 0 0" rpy="0 0 0"/>
        </xacro:cylinder_inertial>
      </link>
      <xacro:rollers wheel="${wheel}" k="${k + 1}"/>
    </xacro:if>
  </xacro:macro>

  <!-- A wheel at position angle g [deg]: rim joint at the original origin, rpy (pi/2, 0, g - 90 deg)
       so the joint axis z points to the centre. Rim: cylinder r_rim x w_wheel, 0.1 kg, about its
       mid-plane. Collision: the contact sphere (radius r) on the mid-plane. -->
  <xacro:macro name="wheels" params="ws">
    <xacro:if value="${ws != []}">
      <xacro:property name="name" value="${ws[0]['name']}"/>
      <xacro:property name="g" value="${radians(ws[0]['angle_deg'])}"/>
      <joint name="${name}_rim_joint" type="continuous">
        <parent link="base_link"/>
        <child link="${name}_rim"/>
        <origin xyz="${copysign(geo['wheel_joint_x'], cos(g))} ${copysign(geo['wheel_joint_y'], sin(g))} ${geo['wheel_joint_z']}"
                rpy="${pi / 2.0} 0 ${atan2(sin(g - pi / 2.0), cos(g - pi / 2.0))}"/>
        <axis xyz="0 0 1"/>
        <limit effort="1.5" velocity="30.0"/>
        <dynamics damping="0.0" friction="0.0"/>
      </joint>
      <link name="${name}_rim">
        <visual>
          <origin xyz="0 0 ${inset}" rpy="0 0 0"/>
          <geometry><cylinder radius="${r_rim - 0.012}" length="${w_wheel}"/></geometry>
          <material name="rim"/>
        </visual>
        <visual>
          <origin xyz="0 0 ${inset - w_wheel / 2.0 + 0.002}" rpy="0 0 0"/>
          <geometry><cylinder radius="${r_rim}" length="0.004"/></geometry>
          <material name="rim"/>
        </visual>
        <visual>
          <origin xyz="0 0 ${inset + w_wheel / 2.0 - 0.002}" rpy="0 0 0"/>
          <geometry><cylinder radius="${r_rim}" length="0.004"/></geometry>
          <material name="rim"/>
        </visual>
        <collision>
          <origin xyz="0 0 ${inset}" rpy="0 0 0"/>
          <geometry><sphere radius="${r_wheel}"/></geometry>
        </collision>
        <xacro:cylinder_inertial m="${m_rim}" r="${r_rim}" l="${w_wheel}">
          <origin xyz="0 0 ${inset}" rpy="0 0 0"/>
        </xacro:cylinder_inertial>
      </link>
      <xacro:rollers wheel="${name}" k="0"/>
      <xacro:wheels ws="${ws[1:]}"/>
    </xacro:if>
  </xacro:macro>
  <xacro:wheels ws="${geo['wheels']}"/>

  <!-- Sensors (fixed, original poses). Solid box 0.02 kg each; no collision (the lidar's rays
       must not see the robot). -->
  <xacro:macro name="sensor" params="name xyz size">
    <joint name="${name}_joint" type="fixed">
      <parent link="base_link"/>
      <child link="${name}"/>
      <origin xyz="${xyz}" rpy="0 0 0"/>
    </joint>
    <link name="${name}">
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry><box size="${size} ${size} ${size}"/></geometry>
        <material name="sensor"/>
      </visual>
      <xacro:box_inertial m="${m_sensor}" x="${size}" y="${size}" z="${size}">
        <origin xyz="0 0 0" rpy="0 0 0"/>
      </xacro:box_inertial>
    </link>
  </xacro:macro>
  <!-- sensor_lidar: the beam origin, 0.109 m above the floor; drawn as a cylinder below it. -->
  <joint name="sensor_lidar_joint" type="fixed">
    <parent link="base_link"/>
    <child link="sensor_lidar"/>
    <origin xyz="-0.0071105 0 0.04625" rpy="0 0 0"/>
  </joint>
  <link name="sensor_lidar">
    <visual>
      <origin xyz="0 0 -0.008" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.025"/></geometry>
      <material name="sensor"/>
    </visual>
    <xacro:cylinder_inertial m="0.1" r="0.035" l="0.025">
      <origin xyz="0 0 -0.008" rpy="0 0 0"/>
    </xacro:cylinder_inertial>
  </link>
  <xacro:sensor name="sensor_cam" xyz="0.11939 0.0017162 0.089" size="0.02"/>
  <xacro:sensor name="sensor_imu" xyz="-0.10189 0.00012301 0.028139" size="0.01"/>
  <!-- The camera sits on a post above the body top (z 0.025 in base_link). -->
  <joint name="sensor_cam_post_joint" type="fixed">
    <parent link="base_link"/>
    <child link="sensor_cam_post"/>
    <origin xyz="0.11939 0 0.0555" rpy="0 0 0"/>
  </joint>
  <link name="sensor_cam_post">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.004" length="0.061"/></geometry>
      <material name="sensor"/>
    </visual>
    <xacro:cylinder_inertial m="0.005" r="0.004" l="0.061">
      <origin xyz="0 0 0" rpy="0 0 0"/>
    </xacro:cylinder_inertial>
  </link>

  <!-- Turret ("gun"): fixed base de_link on the body top, yaw joint_1_link about z, pitch
       joint_2_link about y (positive pitches the barrel down, right-hand rule about +y).
       No collision (visual only, the lidar looks across it). -->
  <joint name="de_joint" type="fixed">
    <parent link="base_link"/>
    <child link="de_link"/>
    <origin xyz="0.06 0 0.03" rpy="0 0 0"/>
  </joint>
  <link name="de_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.01"/></geometry>
      <material name="turret"/>
    </visual>
    <xacro:cylinder_inertial m="0.03" r="0.025" l="0.01">
      <origin xyz="0 0 0" rpy="0 0 0"/>
    </xacro:cylinder_inertial>
  </link>
  <joint name="joint_1_link" type="revolute">
    <parent link="de_link"/>
    <child link="1_link"/>
    <origin xyz="0 0 0.005" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="${-pi}" upper="${pi}" effort="1.0" velocity="3.0"/>
  </joint>
  <link name="1_link">
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.03"/></geometry>
      <material name="turret"/>
    </visual>
    <xacro:box_inertial m="0.04" x="0.04" y="0.04" z="0.03">
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
    </xacro:box_inertial>
  </link>
  <joint name="joint_2_link" type="revolute">
    <parent link="1_link"/>
    <child link="2_link"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="1.2" effort="1.0" velocity="3.0"/>
  </joint>
  <link name="2_link">
    <visual>
      <origin xyz="0.04 0 0" rpy="0 ${pi / 2.0} 0"/>
      <geometry><cylinder radius="0.006" length="0.08"/></geometry>
      <material name="turret"/>
    </visual>
    <!-- barrel 0.02 kg, treated as a 0.08 x 0.012 x 0.012 box along x -->
    <xacro:box_inertial m="0.02" x="0.08" y="0.012" z="0.012">
      <origin xyz="0.04 0 0" rpy="0 0 0"/>
    </xacro:box_inertial>
  </link>
</robot>
