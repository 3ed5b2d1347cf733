<?xml version="1.0"?>
<!--
  Franka Emika Panda, simplified description written for mjbench.

  Kinematics: Franka's published modified-DH table (Craig convention,
  T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(q_i) TransZ(d_i)).  Joint i
  (parent link i-1, child link i) therefore has
    origin xyz = (a_{i-1}, -sin(alpha_{i-1}) d_i, cos(alpha_{i-1}) d_i)
    origin rpy = (alpha_{i-1}, 0, 0), axis = 0 0 1.
  Joint limits, velocity and effort limits are Franka's datasheet values.
  The flange (panda_link8) is 0.107 m along link7's z axis; the hand is
  rotated -45 deg about the flange z axis.

  Tool point: panda_tcp is 0.082 m past the flange along the hand z axis,
  chosen to match RLBench's measured gripper tip pose (not Franka's
  nominal 0.1034 m TCP).

  Geometry: URDF primitives only (box, cylinder, sphere), no meshes.  Each
  link's shapes are expressed in that link's own frame (z = its joint axis)
  and bridge its joint to the next joint origin.  Collision shapes are
  slightly enlarged versions of the visual shapes.  Masses are Panda-like;
  inertias are diagonal, from solid cylinder / box approximations.
  No <dynamics> tags: the loader chooses joint gains and damping.
-->
<robot name="panda">

  <material name="panda_white">
    <color rgba="0.95 0.95 0.95 1"/>
  </material>
  <material name="panda_dark">
    <color rgba="0.25 0.25 0.27 1"/>
  </material>

  <!-- ============================ base ============================ -->
  <link name="panda_link0">
    <inertial>
      <origin xyz="-0.02 0 0.09" rpy="0 0 0"/>
      <mass value="2.9"/>
      <inertia ixx="0.0155392" ixy="0" ixz="0" iyy="0.0155392" iyz="0" izz="0.011745"/>
    </inertial>
    <!-- plinth -->
    <visual>
      <origin xyz="-0.04 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.28 0.22 0.03"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <!-- base column, z 0 .. 0.2 -->
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.2"/></geometry>
      <material name="panda_white"/>
    </visual>
    <collision>
      <origin xyz="-0.04 0 0.015" rpy="0 0 0"/>
      <geometry><box size="0.28 0.22 0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.095" length="0.2"/></geometry>
    </collision>
  </link>

  <!-- ============================ joint 1 ============================ -->
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.1750" effort="87"/>
  </joint>

  <!-- link1: vertical column from z -0.2 up to the shoulder (joint2) at its origin -->
  <link name="panda_link1">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.01143" ixy="0" ixz="0" iyy="0.01143" iyz="0" izz="0.00486"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="panda_white"/>
    </visual>
    <!-- joint1 collar just above the base column -->
    <visual>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.063" length="0.02"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="panda_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
  </link>

  <!-- ============================ joint 2 ============================ -->
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.1750" effort="87"/>
  </joint>

  <!-- link2: shoulder cap on z, upper arm runs along -y towards joint3 at (0, -0.316, 0) -->
  <link name="panda_link2">
    <inertial>
      <origin xyz="0 -0.07 0" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.01143" ixy="0" ixz="0" iyy="0.00486" iyz="0" izz="0.01143"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <visual>
      <origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.16"/></geometry>
      <material name="panda_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.13"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.065" length="0.16"/></geometry>
    </collision>
  </link>

  <!-- ============================ joint 3 ============================ -->
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.1750" effort="87"/>
  </joint>

  <!-- link3: rest of the upper arm (z -0.156 .. 0) plus the knuckle out to joint4 at (0.0825, 0, 0) -->
  <link name="panda_link3">
    <inertial>
      <origin xyz="0.03 0 -0.06" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00846667" ixy="0" ixz="0" iyy="0.00846667" iyz="0" izz="0.0036"/>
    </inertial>
    <!-- joint3 band where link2 meets link3 -->
    <visual>
      <origin xyz="0 0 -0.146" rpy="0 0 0"/>
      <geometry><cylinder radius="0.063" length="0.02"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.078" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.156"/></geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin xyz="0.04125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.0825"/></geometry>
      <material name="panda_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.078" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.156"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.04125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.065" length="0.0825"/></geometry>
    </collision>
  </link>

  <!-- ============================ joint 4 ============================ -->
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.1750" effort="87"/>
  </joint>

  <!-- link4: elbow cap on z, back over by -0.0825 in x, then the start of the
       forearm along +y (joint5 is at (-0.0825, 0.384, 0)) -->
  <link name="panda_link4">
    <inertial>
      <origin xyz="-0.04 0.04 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0072" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0072"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <visual>
      <origin xyz="-0.04125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.055" length="0.0825"/></geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin xyz="-0.0825 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin xyz="-0.0825 0.05 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.1"/></geometry>
      <material name="panda_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.13"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.04125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.0825"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.0825 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.0825 0.05 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1"/></geometry>
    </collision>
  </link>

  <!-- ============================ joint 5 ============================ -->
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.6100" effort="12"/>
  </joint>

  <!-- link5: forearm column z -0.284 .. 0, wrist (joint6) at its origin -->
  <link name="panda_link5">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0206406" ixy="0" ixz="0" iyy="0.0206406" iyz="0" izz="0.00378125"/>
    </inertial>
    <!-- joint5 band where link4 meets link5 -->
    <visual>
      <origin xyz="0 0 -0.274" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.02"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.142" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.284"/></geometry>
      <material name="panda_white"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="panda_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.142" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.284"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>

  <!-- ============================ joint 6 ============================ -->
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.6100" effort="12"/>
  </joint>

  <!-- link6: wrist cap on z, arm out along +x to joint7 at (0.088, 0, 0) -->
  <link name="panda_link6">
    <inertial>
      <origin xyz="0.04 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.001875" ixy="0" ixz="0" iyy="0.00375" iyz="0" izz="0.00375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.11"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <visual>
      <origin xyz="0.044 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.088"/></geometry>
      <material name="panda_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.044 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.055" length="0.088"/></geometry>
    </collision>
  </link>

  <!-- ============================ joint 7 ============================ -->
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.6100" effort="12"/>
  </joint>

  <!-- link7: short cylinder along z from -0.05 to the flange at z 0.107 -->
  <link name="panda_link7">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00125" ixy="0" ixz="0" iyy="0.00125" iyz="0" izz="0.000625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0185" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.137"/></geometry>
      <material name="panda_white"/>
    </visual>
    <!-- flange disc, z 0.087 .. 0.107 -->
    <visual>
      <origin xyz="0 0 0.097" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0285" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.157"/></geometry>
    </collision>
  </link>

  <!-- ============================ flange ============================ -->
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>

  <link name="panda_link8">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>

  <!-- ============================ hand ============================ -->
  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>

  <!-- hand: body box long along y (finger sliding direction), z 0.005 .. 0.045,
       slim in x so that the wrist camera mostly sees past it,
       plus a short coupling cylinder z 0 .. 0.012 against the flange (radius 0.03
       so that it stays out of the wrist camera's field of view) -->
  <link name="panda_hand">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.00247917" ixy="0" ixz="0" iyy="0.000291667" iyz="0" izz="0.00247917"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.006" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.012"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.035 0.2 0.04"/></geometry>
      <material name="panda_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.006" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.012"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.04 0.205 0.045"/></geometry>
    </collision>
  </link>

  <!-- ============================ fingers ============================
       Both finger frames sit at z 0.045 in the hand frame with the hand's
       orientation.  Each pad is 0.012 thick in y with its inner face on its
       frame's y = 0 plane, so at opening 0 the pads meet on the hand's y = 0
       plane and at 0.04 each they are 0.08 apart. -->
  <joint name="panda_finger_joint1" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>

  <link name="panda_leftfinger">
    <inertial>
      <origin xyz="0 0.006 0.025" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="3.305e-6" ixy="0" ixz="0" iyy="3.625e-6" iyz="0" izz="6.8e-7"/>
    </inertial>
    <visual>
      <origin xyz="0 0.006 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.05"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0.006 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.05"/></geometry>
    </collision>
  </link>

  <joint name="panda_finger_joint2" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="panda_finger_joint1" multiplier="1" offset="0"/>
  </joint>

  <link name="panda_rightfinger">
    <inertial>
      <origin xyz="0 -0.006 0.025" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="3.305e-6" ixy="0" ixz="0" iyy="3.625e-6" iyz="0" izz="6.8e-7"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.006 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.05"/></geometry>
      <material name="panda_dark"/>
    </visual>
    <collision>
      <origin xyz="0 -0.006 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.05"/></geometry>
    </collision>
  </link>

  <!-- ============================ tool point ============================ -->
  <!-- Turned half a revolution about z so that its axes match RLBench's Panda_tip frame
       (x pointing back towards the robot at the home configuration). -->
  <joint name="panda_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_tcp"/>
    <origin xyz="0 0 0.082" rpy="0 0 3.141592653589793"/>
  </joint>

  <link name="panda_tcp">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>

</robot>
