# PR2 (Willow Garage): the robot file (format 1; docs/robots.md). URDF from the PyPI package
# example-robot-data (never copied). A holonomic base (casters), a prismatic torso lift, two
# 7-joint arms whose forearm and wrist rolls are continuous, the control points at the gripper
# tool frames; the head is carried in the q ports and never moved.
format: 1
name: PR2
urdf: package://example-robot-data/robots/pr2_description/urdf/pr2.urdf
base:
  kind: holonomic
  max_speed: 1.0            # m/s (our choice; the URDF has no base limits)
  max_yaw_rate: 90          # deg/s
torso:
  - {name: torso_lift, joints: {torso_lift_joint: 1}}
arms:
  right:
    joints: [r_shoulder_pan_joint, r_shoulder_lift_joint, r_upper_arm_roll_joint,
             r_elbow_flex_joint, r_forearm_roll_joint, r_wrist_flex_joint, r_wrist_roll_joint]
    hand: r_gripper_tool_frame
  left:
    joints: [l_shoulder_pan_joint, l_shoulder_lift_joint, l_upper_arm_roll_joint,
             l_elbow_flex_joint, l_forearm_roll_joint, l_wrist_flex_joint, l_wrist_roll_joint]
    hand: l_gripper_tool_frame
trunk: {frame: torso_lift_link, down: [0, 0, -1]}
passthrough: [head_pan_joint, head_tilt_joint]
# A comfortable start (elbows bent, hands about 0.55 m in front of the base, ±0.25 m to the
# sides; far from the limits and the wrist singularity; rad, m).
home:
  torso_lift_joint: 0.15
  r_shoulder_pan_joint: -0.917
  r_shoulder_lift_joint: 0.497
  r_upper_arm_roll_joint: -1.499
  r_elbow_flex_joint: -1.347
  r_forearm_roll_joint: -0.036
  r_wrist_flex_joint: -1.017
  r_wrist_roll_joint: -0.0
  l_shoulder_pan_joint: 0.917
  l_shoulder_lift_joint: 0.497
  l_upper_arm_roll_joint: 1.499
  l_elbow_flex_joint: -1.347
  l_forearm_roll_joint: 0.036
  l_wrist_flex_joint: -1.017
  l_wrist_roll_joint: 0.0

# Self-collision geometry (docs/robots.md): capsules and boxes fitted to the URDF's collision meshes
# (python -m redundancy.model.collision_fit pr2 box:base_link), the URDF's good primitive
# shapes (urdf:), the pairs that always touch (found over 300 random configurations) disabled.
collision:
  srdf: package://example-robot-data/robots/pr2_description/srdf/pr2.srdf
  shapes:
    base_link:
      - box: {size: [0.8527, 0.6682, 0.6437], xyz: [-0.0346, 0.0000, 0.2333], rpy: [-3.1416, 0.3498, 0.0000]}
    torso_lift_link:
      - box: {size: [0.8769, 0.5273, 0.4988], xyz: [-0.1244, 0.0000, -0.0714], rpy: [-0.0000, 1.2233, 3.1416]}
    head_pan_link:
      - box: {size: [0.3211, 0.2647, 0.1515], xyz: [0.0129, 0.0005, -0.0043], rpy: [-3.0173, -0.0361, -1.5852]}
    head_tilt_link:
      - box: {size: [0.3173, 0.2904, 0.1231], xyz: [-0.0543, 0.0015, 0.1170], rpy: [0.1884, -0.0384, 1.6876]}
    l_shoulder_pan_link:
      - capsule: {from: [-0.0240, -0.0023, -0.3170], to: [0.0414, 0.0040, 0.0208], radius: 0.2196}
    l_shoulder_lift_link:
      - capsule: {from: [-0.0007, 0.0000, 0.0003], to: [0.0197, 0.0043, 0.0092], radius: 0.1487}
    l_upper_arm_roll_link:
      - box: {size: [0.1444, 0.1444, 0.0215], xyz: [0.1296, -0.0000, -0.0000], rpy: [-0.0886, 1.5708, 3.0529]}
    l_upper_arm_link:
      - capsule: {from: [0.4125, 0.0012, -0.0000], to: [0.0439, -0.0014, -0.0077], radius: 0.0973}
    l_elbow_flex_link:
      - capsule: {from: [0.0458, -0.0016, -0.0046], to: [-0.0080, -0.0026, 0.0003], radius: 0.0821}
    l_forearm_roll_link:
      - capsule: {from: [0.0692, -0.0060, 0.0085], to: [0.0144, -0.0143, -0.0362], radius: 0.0624}
    l_forearm_link:
      - capsule: {from: [0.3067, 0.0008, -0.0029], to: [0.1236, -0.0001, 0.0062], radius: 0.0710}
    l_wrist_flex_link:
      - capsule: {from: [0.0073, -0.0008, -0.0055], to: [-0.0010, 0.0001, 0.0009], radius: 0.0423}
    l_gripper_palm_link:
      - capsule: {from: [0.0789, 0.0002, 0.0000], to: [0.0818, -0.0001, 0.0001], radius: 0.0542}
    l_gripper_l_finger_link:
      - capsule: {from: [0.0555, 0.0070, -0.0025], to: [0.0078, 0.0207, 0.0012], radius: 0.0421}
    l_gripper_l_finger_tip_link:
      - capsule: {from: [-0.0186, 0.0138, 0.0003], to: [0.0146, -0.0104, 0.0003], radius: 0.0176}
    l_gripper_r_finger_link:
      - capsule: {from: [0.0555, -0.0070, 0.0025], to: [0.0078, -0.0207, -0.0012], radius: 0.0421}
    l_gripper_r_finger_tip_link:
      - capsule: {from: [-0.0186, -0.0138, -0.0003], to: [0.0146, 0.0104, -0.0003], radius: 0.0176}
    laser_tilt_mount_link:
      - capsule: {from: [0.0015, -0.0805, 0.0081], to: [0.0003, 0.0671, 0.0063], radius: 0.0667}
    r_shoulder_pan_link:
      - capsule: {from: [-0.0240, -0.0023, -0.3170], to: [0.0414, 0.0040, 0.0208], radius: 0.2196}
    r_shoulder_lift_link:
      - capsule: {from: [-0.0007, 0.0000, 0.0003], to: [0.0197, 0.0043, 0.0092], radius: 0.1487}
    r_upper_arm_roll_link:
      - box: {size: [0.1444, 0.1444, 0.0215], xyz: [0.1296, -0.0000, -0.0000], rpy: [-0.0886, 1.5708, 3.0529]}
    r_upper_arm_link:
      - capsule: {from: [0.4125, 0.0012, -0.0000], to: [0.0439, -0.0014, -0.0077], radius: 0.0973}
    r_elbow_flex_link:
      - capsule: {from: [0.0458, -0.0016, -0.0046], to: [-0.0080, -0.0026, 0.0003], radius: 0.0821}
    r_forearm_roll_link:
      - capsule: {from: [0.0692, -0.0060, 0.0085], to: [0.0144, -0.0143, -0.0362], radius: 0.0624}
    r_forearm_link:
      - capsule: {from: [0.3067, 0.0008, -0.0029], to: [0.1236, -0.0001, 0.0062], radius: 0.0710}
    r_wrist_flex_link:
      - capsule: {from: [0.0073, -0.0008, -0.0055], to: [-0.0010, 0.0001, 0.0009], radius: 0.0423}
    r_gripper_palm_link:
      - capsule: {from: [0.0789, 0.0002, 0.0000], to: [0.0818, -0.0001, 0.0001], radius: 0.0542}
    r_gripper_l_finger_link:
      - capsule: {from: [0.0555, 0.0070, -0.0025], to: [0.0078, 0.0207, 0.0012], radius: 0.0421}
    r_gripper_l_finger_tip_link:
      - capsule: {from: [-0.0186, 0.0138, 0.0003], to: [0.0146, -0.0104, 0.0003], radius: 0.0176}
    r_gripper_r_finger_link:
      - capsule: {from: [0.0555, -0.0070, 0.0025], to: [0.0078, -0.0207, -0.0012], radius: 0.0421}
    r_gripper_r_finger_tip_link:
      - capsule: {from: [-0.0186, -0.0138, -0.0003], to: [0.0146, 0.0104, -0.0003], radius: 0.0176}
  disable:
    - [l_shoulder_pan_link, r_shoulder_pan_link]

