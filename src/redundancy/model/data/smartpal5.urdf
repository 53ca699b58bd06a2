<?xml version="1.0"?>
<!--
  Yaskawa SmartPal5 (SmartPal V), written for the `redundancy` project from the facts collected in
  shared/data/smartpal5-kinematics.md (published geometry of irvs/ros_tms smartpal5_standalone.urdf,
  limits of Yaskawa's 2008 OpenHRP VRML, i.e. Yaskawa's soft limits).

  * Exact pi/2 = 1.5707963267948966 and pi = 3.141592653589793 (the published file rounds them).
  * Mirror-symmetric arms with Yaskawa's joint directions (axes of the current published description).
  * Vehicle: planar x (prismatic), y (prismatic), theta (continuous: Pinocchio stores it as cos/sin).
  * Waist: two parallel pitch joints; the virtual model drives them by lower = -ry/3, upper = 4 ry/3.
  * Neck: pan/tilt (neck_j1, neck_j2) carrying the camera at the published camera mount
    (the published robot has a fixed camera there; the pan/tilt unit is ours).
  * ODV drive: four omni wheels in an X layout (not published; our choice, see docs/robot-model.md).
  * Masses are the published placeholders; inertias are those of the first visual boxes/cylinders.
  * The visuals are the self-collision shapes of smartpal5.yaml (collision:): vehicle, torso and
    gripper boxes of the fact sheet, arms of 30 mm radius (ours; the fact sheet gives none).
  * Hand frames r_hand_link / l_hand_link: Yaskawa's tool point (56 mm beyond the wrist centre, the
    *_gripper_link origin) with the project's hand-frame rule: at q = 0, x forward, z down the hand,
    y = z x x, for both arms.
-->
<robot name="smartpal5">
  <material name="shell"><color rgba="0.85 0.85 0.88 1"/></material>
  <material name="dark"><color rgba="0.25 0.25 0.28 1"/></material>
  <material name="arm"><color rgba="0.70 0.72 0.78 1"/></material>
  <material name="accent"><color rgba="0.10 0.35 0.75 1"/></material>
  <material name="rubber"><color rgba="0.08 0.08 0.08 1"/></material>

  <link name="odom"/>

  <!-- ===================== vehicle: planar x, y, theta ===================== -->
  <joint name="vehicle_x_joint" type="prismatic">
    <parent link="odom"/><child link="vehicle_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-10.0" upper="10.0" effort="1000" velocity="1.0"/>
  </joint>
  <link name="vehicle_x_link">
    <inertial><mass value="0.01"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="vehicle_y_joint" type="prismatic">
    <parent link="vehicle_x_link"/><child link="vehicle_y_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-10.0" upper="10.0" effort="1000" velocity="1.0"/>
  </joint>
  <link name="vehicle_y_link">
    <inertial><mass value="0.01"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="vehicle_theta_joint" type="continuous">
    <parent link="vehicle_y_link"/><child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="1000" velocity="1.7453292519943295"/>
  </joint>

  <!-- base_link: vehicle frame, on the floor below the waist axes; x forward, y left, z up.
       Shell: x -0.376 .. 0.237, y +-0.2775, z 0.030 .. 0.545. -->
  <link name="base_link">
    <inertial>
      <origin xyz="-0.0695 0 0.0375"/><mass value="27.0"/>
      <inertia ixx="1.29" iyy="1.44" izz="1.54" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="-0.0695 0 0.2875" rpy="0 0 0"/>
      <geometry><box size="0.613 0.555 0.515"/></geometry><material name="shell"/>
    </visual>
    <visual>
      <origin xyz="0.2 0 0.35" rpy="0 0 0"/>
      <geometry><box size="0.08 0.45 0.06"/></geometry><material name="accent"/>
    </visual>
    <collision>
      <origin xyz="-0.0695 0 0.2875" rpy="0 0 0"/>
      <geometry><box size="0.613 0.555 0.515"/></geometry>
    </collision>
  </link>

  <!-- ODV: four omni wheels at the corners of a 0.40 x 0.40 m square centred on the footprint
       centre (x = -0.0695); each axle points away from that centre (X layout), radius 0.06 m.
       Order = real-model ODV J1..J4: front-left, rear-left, rear-right, front-right. -->
  <joint name="odv_j1_joint" type="continuous">
    <parent link="base_link"/><child link="odv_j1_link"/>
    <origin xyz="0.1305 0.2 0.06" rpy="0 1.5707963267948966 0.7853981633974483"/><axis xyz="0 0 1"/>
    <limit effort="100" velocity="30.0"/>
  </joint>
  <link name="odv_j1_link">
    <inertial><mass value="1.0"/><inertia ixx="0.001" iyy="0.001" izz="0.0018" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.06" length="0.04"/></geometry><material name="rubber"/></visual>
  </link>
  <joint name="odv_j2_joint" type="continuous">
    <parent link="base_link"/><child link="odv_j2_link"/>
    <origin xyz="-0.2695 0.2 0.06" rpy="0 1.5707963267948966 2.356194490192345"/><axis xyz="0 0 1"/>
    <limit effort="100" velocity="30.0"/>
  </joint>
  <link name="odv_j2_link">
    <inertial><mass value="1.0"/><inertia ixx="0.001" iyy="0.001" izz="0.0018" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.06" length="0.04"/></geometry><material name="rubber"/></visual>
  </link>
  <joint name="odv_j3_joint" type="continuous">
    <parent link="base_link"/><child link="odv_j3_link"/>
    <origin xyz="-0.2695 -0.2 0.06" rpy="0 1.5707963267948966 -2.356194490192345"/><axis xyz="0 0 1"/>
    <limit effort="100" velocity="30.0"/>
  </joint>
  <link name="odv_j3_link">
    <inertial><mass value="1.0"/><inertia ixx="0.001" iyy="0.001" izz="0.0018" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.06" length="0.04"/></geometry><material name="rubber"/></visual>
  </link>
  <joint name="odv_j4_joint" type="continuous">
    <parent link="base_link"/><child link="odv_j4_link"/>
    <origin xyz="0.1305 -0.2 0.06" rpy="0 1.5707963267948966 -0.7853981633974483"/><axis xyz="0 0 1"/>
    <limit effort="100" velocity="30.0"/>
  </joint>
  <link name="odv_j4_link">
    <inertial><mass value="1.0"/><inertia ixx="0.001" iyy="0.001" izz="0.0018" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.06" length="0.04"/></geometry><material name="rubber"/></visual>
  </link>

  <!-- ===================== waist: two parallel pitch joints ===================== -->
  <!-- lumbar frames: x forward, y down, z left (base_link rotated by -pi/2 about x) -->
  <joint name="lumbar_lower_joint" type="revolute">
    <parent link="base_link"/><child link="lumbar_lower_link"/>
    <origin xyz="0 0 0.4365" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.008727" effort="100" velocity="1.0"/>
  </joint>
  <link name="lumbar_lower_link">
    <inertial>
      <origin xyz="0 -0.105 0"/><mass value="6.0"/>
      <inertia ixx="0.053" iyy="0.042" izz="0.033" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.105 0" rpy="0 0 0"/>
      <geometry><box size="0.16 0.25 0.26"/></geometry><material name="dark"/>
    </visual>
  </link>
  <joint name="lumbar_upper_joint" type="revolute">
    <parent link="lumbar_lower_link"/><child link="lumbar_upper_link"/>
    <origin xyz="0 -0.21 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.008727" upper="2.103122" effort="100" velocity="1.0"/>
  </joint>
  <!-- trunk frame; torso shell x -0.125 .. 0.060, lateral +-0.124, top 0.6788 above the axis -->
  <link name="lumbar_upper_link">
    <inertial>
      <origin xyz="0.11 -0.25 0"/><mass value="30.0"/>
      <inertia ixx="1.3" iyy="0.24" izz="1.24" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="-0.0325 -0.3394 0" rpy="0 0 0"/>
      <geometry><box size="0.185 0.6788 0.248"/></geometry><material name="shell"/>
    </visual>
    <visual>
      <origin xyz="0.062 -0.42 0" rpy="0 0 0"/>
      <geometry><box size="0.01 0.12 0.16"/></geometry><material name="accent"/>
    </visual>
    <collision>
      <origin xyz="-0.0325 -0.3394 0" rpy="0 0 0"/>
      <geometry><box size="0.185 0.6788 0.248"/></geometry>
    </collision>
  </link>

  <!-- ===================== neck (pan/tilt) and camera ===================== -->
  <joint name="neck_j1_joint" type="revolute">
    <parent link="lumbar_upper_link"/><child link="neck_j1_link"/>
    <origin xyz="0.02 -0.7 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="10" velocity="1.0"/>
  </joint>
  <link name="neck_j1_link">
    <inertial><mass value="0.2"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual>
      <origin xyz="0 0 -0.012" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.024"/></geometry><material name="dark"/>
    </visual>
  </link>
  <joint name="neck_j2_joint" type="revolute">
    <parent link="neck_j1_link"/><child link="camera_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.7853981633974483" upper="0.7853981633974483" effort="10" velocity="1.0"/>
  </joint>
  <link name="camera_link">
    <inertial><mass value="0.5"/><inertia ixx="1e-3" iyy="1e-4" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual>
      <geometry><box size="0.05 0.15 0.05"/></geometry><material name="rubber"/>
    </visual>
  </link>

  <!-- ===================== left arm ===================== -->
  <joint name="l_arm_j1_joint" type="revolute">
    <parent link="lumbar_upper_link"/><child link="l_arm_j1_link"/>
    <origin xyz="-0.025 -0.48 0.2" rpy="3.141592653589793 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.767945" upper="3.106686" effort="100" velocity="1.0"/>
  </joint>
  <link name="l_arm_j1_link">
    <inertial><mass value="0.6"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><sphere radius="0.065"/></geometry><material name="accent"/></visual>
  </link>
  <joint name="l_arm_j2_joint" type="revolute">
    <parent link="l_arm_j1_link"/><child link="l_arm_j2_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 3.141592653589793 1.5707963267948966"/><axis xyz="0 0 -1"/>
    <limit lower="-1.902409" upper="0.244346" effort="100" velocity="1.0"/>
  </joint>
  <link name="l_arm_j2_link">
    <inertial><mass value="0.6"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="l_arm_j3_joint" type="revolute">
    <parent link="l_arm_j2_link"/><child link="l_arm_j3_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 1.5707963267948966 1.5707963267948966"/><axis xyz="0 0 -1"/>
    <limit lower="-2.076942" upper="2.076942" effort="100" velocity="1.0"/>
  </joint>
  <link name="l_arm_j3_link">
    <inertial>
      <origin xyz="0 0 0.125"/><mass value="1.0"/>
      <inertia ixx="0.006" iyy="0.006" izz="0.001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.25"/></geometry><material name="arm"/>
    </visual>
  </link>
  <joint name="l_arm_j4_joint" type="revolute">
    <parent link="l_arm_j3_link"/><child link="l_arm_j4_link"/>
    <origin xyz="-0.02 0 0.25" rpy="-1.5707963267948966 0 3.141592653589793"/><axis xyz="0 0 1"/>
    <limit lower="-0.017453" upper="2.251475" effort="100" velocity="1.0"/>
  </joint>
  <link name="l_arm_j4_link">
    <inertial><mass value="0.6"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual>
      <origin xyz="-0.01 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.033"/></geometry><material name="accent"/>
    </visual>
  </link>
  <joint name="l_arm_j5_joint" type="revolute">
    <parent link="l_arm_j4_link"/><child link="l_arm_j5_link"/>
    <origin xyz="-0.02 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-2.076942" upper="2.076942" effort="100" velocity="1.0"/>
  </joint>
  <link name="l_arm_j5_link">
    <inertial>
      <origin xyz="0 0 0.14"/><mass value="0.4"/>
      <inertia ixx="0.003" iyy="0.003" izz="5e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.28"/></geometry><material name="arm"/>
    </visual>
  </link>
  <joint name="l_arm_j6_joint" type="revolute">
    <parent link="l_arm_j5_link"/><child link="l_arm_j6_link"/>
    <origin xyz="0 0 0.28" rpy="-1.5707963267948966 1.5707963267948966 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.261799" upper="0.750492" effort="100" velocity="1.0"/>
  </joint>
  <link name="l_arm_j6_link">
    <inertial><mass value="0.4"/><inertia ixx="5e-4" iyy="5e-4" izz="5e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><sphere radius="0.035"/></geometry><material name="accent"/></visual>
  </link>
  <joint name="l_arm_j7_joint" type="revolute">
    <parent link="l_arm_j6_link"/><child link="l_arm_j7_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 3.141592653589793 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.535890" upper="1.012291" effort="100" velocity="1.0"/>
  </joint>
  <link name="l_arm_j7_link">
    <inertial><mass value="0.4"/><inertia ixx="5e-4" iyy="5e-4" izz="5e-4" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="l_gripper_joint" type="fixed">
    <parent link="l_arm_j7_link"/><child link="l_gripper_link"/>
    <origin xyz="0.056 0 0" rpy="3.141592653589793 3.141592653589793 1.5707963267948966"/>
  </joint>
  <!-- l_gripper_link: x toward the midline, y down the hand, z forward (at q = 0) -->
  <link name="l_gripper_link">
    <inertial>
      <origin xyz="0.0075 0.0853 0.004"/><mass value="0.6"/>
      <inertia ixx="0.002" iyy="8e-4" izz="0.002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.0075 0.0853 0.004" rpy="0 0 0"/>
      <geometry><box size="0.087 0.1706 0.098"/></geometry><material name="dark"/>
    </visual>
  </link>
  <joint name="l_hand_joint" type="fixed">
    <parent link="l_gripper_link"/><child link="l_hand_link"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
  </joint>
  <link name="l_hand_link"/>
  <joint name="l_gripper_thumb_joint" type="revolute">
    <parent link="l_gripper_link"/><child link="l_gripper_thumb_link"/>
    <origin xyz="0.027 0.042 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.012291" upper="0.139626" effort="10" velocity="1.0"/>
  </joint>
  <link name="l_gripper_thumb_link">
    <inertial><mass value="0.4"/><inertia ixx="4e-4" iyy="1e-4" izz="4e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual>
      <origin xyz="0 0.0523 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.1046 0.04"/></geometry><material name="accent"/>
    </visual>
  </link>

  <!-- ===================== right arm ===================== -->
  <joint name="r_arm_j1_joint" type="revolute">
    <parent link="lumbar_upper_link"/><child link="r_arm_j1_link"/>
    <origin xyz="-0.025 -0.48 -0.2" rpy="3.141592653589793 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.767945" upper="3.106686" effort="100" velocity="1.0"/>
  </joint>
  <link name="r_arm_j1_link">
    <inertial><mass value="0.6"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><sphere radius="0.065"/></geometry><material name="accent"/></visual>
  </link>
  <joint name="r_arm_j2_joint" type="revolute">
    <parent link="r_arm_j1_link"/><child link="r_arm_j2_link"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/><axis xyz="0 0 1"/>
    <limit lower="-1.902409" upper="0.244346" effort="100" velocity="1.0"/>
  </joint>
  <link name="r_arm_j2_link">
    <inertial><mass value="0.6"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="r_arm_j3_joint" type="revolute">
    <parent link="r_arm_j2_link"/><child link="r_arm_j3_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 1.5707963267948966 1.5707963267948966"/><axis xyz="0 0 1"/>
    <limit lower="-2.076942" upper="2.076942" effort="100" velocity="1.0"/>
  </joint>
  <link name="r_arm_j3_link">
    <inertial>
      <origin xyz="0 0 0.125"/><mass value="1.0"/>
      <inertia ixx="0.006" iyy="0.006" izz="0.001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.25"/></geometry><material name="arm"/>
    </visual>
  </link>
  <joint name="r_arm_j4_joint" type="revolute">
    <parent link="r_arm_j3_link"/><child link="r_arm_j4_link"/>
    <origin xyz="-0.02 0 0.25" rpy="-1.5707963267948966 0 3.141592653589793"/><axis xyz="0 0 1"/>
    <limit lower="-0.017453" upper="2.251475" effort="100" velocity="1.0"/>
  </joint>
  <link name="r_arm_j4_link">
    <inertial><mass value="0.6"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual>
      <origin xyz="-0.01 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.033"/></geometry><material name="accent"/>
    </visual>
  </link>
  <joint name="r_arm_j5_joint" type="revolute">
    <parent link="r_arm_j4_link"/><child link="r_arm_j5_link"/>
    <origin xyz="-0.02 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.076942" upper="2.076942" effort="100" velocity="1.0"/>
  </joint>
  <link name="r_arm_j5_link">
    <inertial>
      <origin xyz="0 0 0.14"/><mass value="0.4"/>
      <inertia ixx="0.003" iyy="0.003" izz="5e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.28"/></geometry><material name="arm"/>
    </visual>
  </link>
  <joint name="r_arm_j6_joint" type="revolute">
    <parent link="r_arm_j5_link"/><child link="r_arm_j6_link"/>
    <origin xyz="0 0 0.28" rpy="-1.5707963267948966 1.5707963267948966 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.261799" upper="0.750492" effort="100" velocity="1.0"/>
  </joint>
  <link name="r_arm_j6_link">
    <inertial><mass value="0.4"/><inertia ixx="5e-4" iyy="5e-4" izz="5e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><sphere radius="0.035"/></geometry><material name="accent"/></visual>
  </link>
  <joint name="r_arm_j7_joint" type="revolute">
    <parent link="r_arm_j6_link"/><child link="r_arm_j7_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 3.141592653589793 0"/><axis xyz="0 0 -1"/>
    <limit lower="-1.535890" upper="1.012291" effort="100" velocity="1.0"/>
  </joint>
  <link name="r_arm_j7_link">
    <inertial><mass value="0.4"/><inertia ixx="5e-4" iyy="5e-4" izz="5e-4" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="r_gripper_joint" type="fixed">
    <parent link="r_arm_j7_link"/><child link="r_gripper_link"/>
    <origin xyz="0.056 0 0" rpy="3.141592653589793 3.141592653589793 3.141592653589793"/>
  </joint>
  <!-- r_gripper_link: x down the hand, y toward the midline, z forward (at q = 0) -->
  <link name="r_gripper_link">
    <inertial>
      <origin xyz="0.0853 0.0075 0.004"/><mass value="0.6"/>
      <inertia ixx="8e-4" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.0853 0.0075 0.004" rpy="0 0 0"/>
      <geometry><box size="0.1706 0.087 0.098"/></geometry><material name="dark"/>
    </visual>
  </link>
  <joint name="r_hand_joint" type="fixed">
    <parent link="r_gripper_link"/><child link="r_hand_link"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 3.141592653589793"/>
  </joint>
  <link name="r_hand_link"/>
  <joint name="r_gripper_thumb_joint" type="revolute">
    <parent link="r_gripper_link"/><child link="r_gripper_thumb_link"/>
    <origin xyz="0.042 0.027 0" rpy="0 0 -1.5707963267948966"/><axis xyz="0 0 -1"/>
    <limit lower="-1.012291" upper="0.139626" effort="10" velocity="1.0"/>
  </joint>
  <link name="r_gripper_thumb_link">
    <inertial><mass value="0.4"/><inertia ixx="4e-4" iyy="1e-4" izz="4e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual>
      <origin xyz="0 0.0523 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.1046 0.04"/></geometry><material name="accent"/>
    </visual>
  </link>
</robot>
