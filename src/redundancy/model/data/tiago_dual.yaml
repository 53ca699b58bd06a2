# TIAGo++ (PAL Robotics): the robot file (format 1; docs/robots.md). URDF from the PyPI package
# example-robot-data (never copied). A differential base (no sideways motion), a prismatic torso
# lift, two 7-joint arms with the control points at the arms' tool links; the head is carried
# in the q ports and never moved; the hands' finger joints are in no port (held at home).
format: 1
name: TIAGo++
urdf: package://example-robot-data/robots/tiago_description/robots/tiago_dual.urdf
base:
  kind: differential
  max_speed: 1.0            # m/s (our choice; the URDF has no base limits)
  max_yaw_rate: 60          # deg/s
torso:
  - {name: torso_lift, joints: {torso_lift_joint: 1}}
arms:
  right:
    joints: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint,
             arm_right_5_joint, arm_right_6_joint, arm_right_7_joint]
    hand: arm_right_tool_link
    swivel: {shoulder: arm_right_2_joint, elbow: arm_right_4_joint, wrist: arm_right_6_joint}
  left:
    joints: [arm_left_1_joint, arm_left_2_joint, arm_left_3_joint, arm_left_4_joint,
             arm_left_5_joint, arm_left_6_joint, arm_left_7_joint]
    hand: arm_left_tool_link
    swivel: {shoulder: arm_left_2_joint, elbow: arm_left_4_joint, wrist: arm_left_6_joint}
trunk: {frame: torso_lift_link, down: [0, 0, -1]}
passthrough: [head_1_joint, head_2_joint]
# A comfortable start (elbows bent, hands about 0.55 m in front of the base, ±0.25 m to the
# sides; far from the limits and the wrist singularity; rad, m).
home:
  torso_lift_joint: 0.15
  arm_right_1_joint: 0.839
  arm_right_2_joint: 0.169
  arm_right_3_joint: 1.358
  arm_right_4_joint: 1.504
  arm_right_5_joint: 1.012
  arm_right_6_joint: -0.287
  arm_right_7_joint: -0.0
  arm_left_1_joint: 0.832
  arm_left_2_joint: 0.168
  arm_left_3_joint: 1.36
  arm_left_4_joint: 1.511
  arm_left_5_joint: 1.012
  arm_left_6_joint: -0.288
  arm_left_7_joint: 0.0

# Self-collision geometry (docs/robots.md): capsules and boxes fitted to the URDF's collision meshes
# (python -m redundancy.model.collision_fit tiago_dual box:base_link), the URDF's good primitive
# shapes (urdf:), the pairs that always touch (found over 300 random configurations) disabled.
collision:
  urdf: [torso_fixed_column_link, torso_fixed_link]
  shapes:
    # the hands: a capsule in place of the URDF's safety box (0.2 × 0.115 × 0.18 m; two boxes
    # meeting face to face give a distance gradient that jumps between corners)
    hand_right_safety_box:
      - capsule: {from: [-0.03, 0, 0], to: [0.03, 0, 0], radius: 0.085}
    hand_left_safety_box:
      - capsule: {from: [-0.03, 0, 0], to: [0.03, 0, 0], radius: 0.085}
    base_link:
      - box: {size: [0.5374, 0.4998, 0.3510], xyz: [-0.0000, 0.0000, 0.0639], rpy: [3.1405, -0.1599, -3.1396]}
    torso_lift_link:
      - box: {size: [0.5271, 0.3357, 0.3511], xyz: [-0.0009, -0.0005, -0.2269], rpy: [-3.1258, -1.2902, 3.1244]}
      - capsule: {from: [0.0231, 0.1831, -0.1912], to: [0.0231, 0.1856, -0.2833], radius: 0.0553}
      - capsule: {from: [0.0231, -0.1769, -0.1912], to: [0.0231, -0.1744, -0.2833], radius: 0.0553}
      - box: {size: [0.1344, 0.1779, 0.1203], xyz: [0.1615, -0.0001, -0.0476], rpy: [0.2597, -0.0054, -1.5515]}
    arm_left_1_link:
      - capsule: {from: [0.1219, -0.0433, 0.0297], to: [0.0108, 0.0012, -0.0007], radius: 0.0643}
    arm_left_2_link:
      - capsule: {from: [0.0454, -0.0031, -0.0036], to: [0.0113, 0.0022, -0.0234], radius: 0.0680}
    arm_left_3_link:
      - capsule: {from: [-0.0162, 0.0096, 0.2154], to: [-0.0047, -0.0031, 0.0353], radius: 0.0705}
    arm_left_4_link:
      - capsule: {from: [0.1457, -0.0170, -0.0294], to: [0.0031, -0.0032, -0.0192], radius: 0.0694}
    arm_left_5_link:
      - capsule: {from: [0.0068, 0.0052, -0.1428], to: [0.0014, 0.0001, -0.0244], radius: 0.0664}
    arm_left_6_link:
      - capsule: {from: [0.0026, -0.0000, -0.0001], to: [-0.0131, 0.0000, -0.0000], radius: 0.0420}
    hand_left_palm_link:
      - capsule: {from: [0.0418, -0.0051, -0.0041], to: [0.1061, -0.0093, -0.0013], radius: 0.0518}
    arm_right_1_link:
      - capsule: {from: [0.1219, -0.0433, -0.0297], to: [0.0108, 0.0012, 0.0007], radius: 0.0643}
    arm_right_2_link:
      - capsule: {from: [0.0454, -0.0031, 0.0036], to: [0.0113, 0.0022, 0.0234], radius: 0.0680}
    arm_right_3_link:
      - capsule: {from: [-0.0162, 0.0096, -0.2154], to: [-0.0047, -0.0031, -0.0353], radius: 0.0705}
    arm_right_4_link:
      - capsule: {from: [-0.1457, 0.0170, 0.0294], to: [-0.0031, 0.0032, 0.0192], radius: 0.0694}
    arm_right_5_link:
      - capsule: {from: [-0.0068, -0.0052, 0.1428], to: [-0.0014, -0.0001, 0.0244], radius: 0.0664}
    arm_right_6_link:
      - capsule: {from: [-0.0026, -0.0000, -0.0001], to: [0.0131, 0.0000, -0.0000], radius: 0.0420}
    hand_right_palm_link:
      - capsule: {from: [0.0418, -0.0051, 0.0041], to: [0.1061, -0.0093, 0.0013], radius: 0.0518}
    head_1_link:
      - box: {size: [0.1600, 0.1724, 0.0860], xyz: [0.0111, -0.0000, 0.0872], rpy: [-1.5707, -0.1011, -0.0001]}
    head_2_link:
      - capsule: {from: [0.0165, 0.0402, 0.0590], to: [0.0200, 0.0434, -0.0597], radius: 0.1247}
  disable:
    - [arm_left_1_link, arm_left_3_link]
    - [arm_left_5_link, hand_left_palm_link]
    - [arm_left_5_link, hand_left_safety_box]
    - [arm_right_1_link, arm_right_3_link]
    - [arm_right_5_link, hand_right_palm_link]
    - [arm_right_5_link, hand_right_safety_box]
    - [torso_lift_link, arm_left_2_link]
    - [torso_lift_link, arm_right_2_link]
    - [torso_lift_link, head_2_link]

    # the shoulders ride on the lift, beside the fixed column inside it: they cannot meet it
    - [arm_left_1_link, torso_fixed_column_link]
    - [arm_left_2_link, torso_fixed_column_link]
    - [arm_right_1_link, torso_fixed_column_link]
    - [arm_right_2_link, torso_fixed_column_link]
    - [arm_left_1_link, torso_fixed_link]
    - [arm_right_1_link, torso_fixed_link]
