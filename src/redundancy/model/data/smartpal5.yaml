# SmartPal5 (Yaskawa): the robot file (format 1, shared/spec/robot-file.md; the extensions
# drive, slot_names and real_joints are documented in docs/robots.md). Its q ports keep the
# layout of the specification (§2, q_ports below): vehicle x, y, θ; waist rx, ry, rz (rx and rz
# are dummy axes); right J1–J7; left J1–J7; neck J1–J3 (J3 a dummy).
format: 1
name: SmartPal5
urdf: smartpal5.urdf

# The URDF models the planar vehicle itself: x, y (prismatic) and θ (continuous) from the
# odometry frame. Published maxima (Yaskawa setVelocity): 1000 mm/s (norm of x, y), 100 deg/s.
base:
  kind: holonomic
  max_speed: 1.0            # m/s
  max_yaw_rate: 100         # deg/s
  joints: {x: vehicle_x_joint, y: vehicle_y_joint, theta: vehicle_theta_joint}
  names: [vehicle_x, vehicle_y, vehicle_theta]
  drive:
    kind: omni4             # four omni wheels in an X layout (our choice; not published)
    wheel_radius: 0.06      # m
    wheels: [odv_j1_joint, odv_j2_joint, odv_j3_joint, odv_j4_joint]

# The waist: a coupled pitch ry (lower joint = −ry/3, upper joint = 4·ry/3) between the dummy
# axes rx and rz of the specification.
torso:
  - {name: waist_rx, joints: {}}
  - {name: waist_ry, joints: {lumbar_lower_joint: -1/3, lumbar_upper_joint: 4/3}}
  - {name: waist_rz, joints: {}}

# Arms: J1–J7 root to tip; the swivel angle's S, E, W are the origins of J1, J4 and J6; the
# control point is Yaskawa's tool point with the hand-frame orientation rule.
arms:
  right:
    joints: [r_arm_j1_joint, r_arm_j2_joint, r_arm_j3_joint, r_arm_j4_joint, r_arm_j5_joint,
             r_arm_j6_joint, r_arm_j7_joint]
    hand: r_hand_link
    swivel: {shoulder: r_arm_j1_joint, elbow: r_arm_j4_joint, wrist: r_arm_j6_joint}
  left:
    joints: [l_arm_j1_joint, l_arm_j2_joint, l_arm_j3_joint, l_arm_j4_joint, l_arm_j5_joint,
             l_arm_j6_joint, l_arm_j7_joint]
    hand: l_hand_link
    swivel: {shoulder: l_arm_j1_joint, elbow: l_arm_j4_joint, wrist: l_arm_j6_joint}

# The trunk (upper body) frame and its downward direction in that frame (swivel-angle zero).
trunk: {frame: lumbar_upper_link, down: [0, 1, 0]}

# The neck's pan and tilt are carried in the q ports and never moved.
passthrough: [neck_j1_joint, neck_j2_joint]

# The comfortable pose: both arms J1 = 20°, J2 = −10°, J4 = 60° (rad); the rest 0.
home:
  r_arm_j1_joint: 0.3490658503988659
  r_arm_j2_joint: -0.17453292519943295
  r_arm_j4_joint: 1.0471975511965976
  l_arm_j1_joint: 0.3490658503988659
  l_arm_j2_joint: -0.17453292519943295
  l_arm_j4_joint: 1.0471975511965976

q_ports: [vehicle_x, vehicle_y, vehicle_theta, waist_rx, waist_ry, waist_rz,
          right_j1, right_j2, right_j3, right_j4, right_j5, right_j6, right_j7,
          left_j1, left_j2, left_j3, left_j4, left_j5, left_j6, left_j7,
          neck_j1, neck_j2, neck_j3]

# Port names of the URDF joints (the specification's names).
slot_names:
  r_arm_j1_joint: right_j1
  r_arm_j2_joint: right_j2
  r_arm_j3_joint: right_j3
  r_arm_j4_joint: right_j4
  r_arm_j5_joint: right_j5
  r_arm_j6_joint: right_j6
  r_arm_j7_joint: right_j7
  l_arm_j1_joint: left_j1
  l_arm_j2_joint: left_j2
  l_arm_j3_joint: left_j3
  l_arm_j4_joint: left_j4
  l_arm_j5_joint: left_j5
  l_arm_j6_joint: left_j6
  l_arm_j7_joint: left_j7
  neck_j1_joint: neck_j1
  neck_j2_joint: neck_j2

# The real model's joints, in the order of the controller's and simulator's ports (rad; spec
# §5). The single gripper slot drives both thumbs; the controller drives it to its gripper_deg.
real_joints:
  - {name: waist_lower, joints: [lumbar_lower_joint]}
  - {name: waist_upper, joints: [lumbar_upper_joint]}
  - {name: right_j1, joints: [r_arm_j1_joint]}
  - {name: right_j2, joints: [r_arm_j2_joint]}
  - {name: right_j3, joints: [r_arm_j3_joint]}
  - {name: right_j4, joints: [r_arm_j4_joint]}
  - {name: right_j5, joints: [r_arm_j5_joint]}
  - {name: right_j6, joints: [r_arm_j6_joint]}
  - {name: right_j7, joints: [r_arm_j7_joint]}
  - {name: left_j1, joints: [l_arm_j1_joint]}
  - {name: left_j2, joints: [l_arm_j2_joint]}
  - {name: left_j3, joints: [l_arm_j3_joint]}
  - {name: left_j4, joints: [l_arm_j4_joint]}
  - {name: left_j5, joints: [l_arm_j5_joint]}
  - {name: left_j6, joints: [l_arm_j6_joint]}
  - {name: left_j7, joints: [l_arm_j7_joint]}
  - {name: odv_j1, joints: [odv_j1_joint]}
  - {name: odv_j2, joints: [odv_j2_joint]}
  - {name: odv_j3, joints: [odv_j3_joint]}
  - {name: odv_j4, joints: [odv_j4_joint]}
  - {name: gripper, joints: [r_gripper_thumb_joint, l_gripper_thumb_joint], gripper: true}
  - {name: neck_j1, joints: [neck_j1_joint]}
  - {name: neck_j2, joints: [neck_j2_joint]}

# Self-collision geometry (docs/robots.md, docs/algorithms.md §14), in the link frames, m; the
# URDF's visuals are the same boxes, spheres and cylinders. Fact sheet: the vehicle shell
# x −0.376 … 0.237, y ±0.2775, z 0.030 … 0.545 (base_link); the torso shell x −0.125 … 0.060,
# lateral ±0.124, 0.6788 above the upper waist axis (trunk frame: x forward, y down, z left);
# the gripper 0.087 × 0.1706 × 0.098 below gripper_link (0 … 0.1706 along the hand, 0.051
# medial … 0.036 outward, −0.045 … 0.053 fore-aft). The arms' radii are ours (the fact sheet
# has none): 30 mm upper arm and forearm, 33 mm elbow, 35 mm wrist — a hanging arm is then 46 mm
# from the torso's side (the shoulders are 0.2 m off the midline). The thumbs (held at home in the model) lie
# inside the gripper box; the neck's pan unit inside the torso's and the camera's shapes.
collision:
  shapes:
    base_link:
      - box: {size: [0.613, 0.555, 0.515], xyz: [-0.0695, 0, 0.2875]}
    lumbar_lower_link:
      - box: {size: [0.16, 0.25, 0.26], xyz: [0, -0.105, 0]}
    lumbar_upper_link:
      - box: {size: [0.185, 0.6788, 0.248], xyz: [-0.0325, -0.3394, 0]}
    camera_link:
      - box: {size: [0.05, 0.15, 0.05]}
    r_arm_j1_link:
      - sphere: {center: [0, 0, 0], radius: 0.065}
    r_arm_j3_link:
      - capsule: {from: [0, 0, 0.065], to: [0, 0, 0.25], radius: 0.03}
    r_arm_j4_link:
      - sphere: {center: [-0.01, 0, 0], radius: 0.033}
    r_arm_j5_link:
      - capsule: {from: [0, 0, 0], to: [0, 0, 0.28], radius: 0.03}
    r_arm_j6_link:
      - sphere: {center: [0, 0, 0], radius: 0.035}
    r_gripper_link:
      - box: {size: [0.1706, 0.087, 0.098], xyz: [0.0853, 0.0075, 0.004]}
    l_arm_j1_link:
      - sphere: {center: [0, 0, 0], radius: 0.065}
    l_arm_j3_link:
      - capsule: {from: [0, 0, 0.065], to: [0, 0, 0.25], radius: 0.03}
    l_arm_j4_link:
      - sphere: {center: [-0.01, 0, 0], radius: 0.033}
    l_arm_j5_link:
      - capsule: {from: [0, 0, 0], to: [0, 0, 0.28], radius: 0.03}
    l_arm_j6_link:
      - sphere: {center: [0, 0, 0], radius: 0.035}
    l_gripper_link:
      - box: {size: [0.087, 0.1706, 0.098], xyz: [0.0075, 0.0853, 0.004]}
  disable:
    # always touching: the upper arm and the forearm meet at the elbow, the forearm and the
    # gripper at the wrist
    - [r_arm_j3_link, r_arm_j5_link]
    - [r_arm_j5_link, r_gripper_link]
    - [l_arm_j3_link, l_arm_j5_link]
    - [l_arm_j5_link, l_gripper_link]
    # cannot meet: the torso pivots above the shell (its lowest point, 0.06 below the upper
    # waist axis at 90° of pitch, stays 40 mm above it); the camera stays above the shell
    - [base_link, lumbar_upper_link]
    - [base_link, camera_link]
    - [lumbar_lower_link, camera_link]
