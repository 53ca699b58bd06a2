# TIAGo Pro (PAL Robotics): the robot file (format 1; docs/robots.md). URDF from the PyPI
# package example-robot-data (never copied). A holonomic (mecanum) base, a prismatic torso
# lift, two 7-joint arms with the control points at the arms' tool links; the head is carried
# in the q ports and never moved.
format: 1
name: TIAGo Pro
urdf: package://example-robot-data/robots/tiago_pro_description/robots/tiago_pro.urdf
base:
  kind: holonomic
  max_speed: 1.0            # m/s (our choice; the URDF has no base limits)
  max_yaw_rate: 90          # deg/s
torso:
  - {name: torso_lift, joints: {torso_lift_joint: 1}}
arms:
  right:
    joints: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint,
             arm_right_5_joint, arm_right_6_joint, arm_right_7_joint]
    hand: arm_right_tool_link
  left:
    joints: [arm_left_1_joint, arm_left_2_joint, arm_left_3_joint, arm_left_4_joint,
             arm_left_5_joint, arm_left_6_joint, arm_left_7_joint]
    hand: arm_left_tool_link
trunk: {frame: torso_lift_link, down: [0, 0, -1]}
passthrough: [head_1_joint, head_2_joint]
# A comfortable start (elbows bent, hands about 0.55 m in front of the base, ±0.25 m to the
# sides; far from the limits and the wrist singularity; rad, m).
home:
  torso_lift_joint: 0.15
  arm_right_1_joint: -0.955
  arm_right_2_joint: -0.461
  arm_right_3_joint: 0.248
  arm_right_4_joint: -1.907
  arm_right_5_joint: 0.359
  arm_right_6_joint: -1.019
  arm_right_7_joint: -0.0
  arm_left_1_joint: 0.954
  arm_left_2_joint: -0.46
  arm_left_3_joint: -0.247
  arm_left_4_joint: -1.907
  arm_left_5_joint: -0.354
  arm_left_6_joint: -1.02
  arm_left_7_joint: -0.0

# Self-collision geometry (docs/robots.md): capsules and boxes fitted to the URDF's collision meshes
# (python -m redundancy.model.collision_fit tiago_pro box:base_link), the URDF's good primitive
# shapes (urdf:), the pairs that always touch (found over 300 random configurations) disabled.
collision:
  urdf: [base_link]
  shapes:
    torso_base_link:
      - capsule: {from: [0.0706, -0.0019, 0.0136], to: [0.0245, -0.0019, 0.3712], radius: 0.2259}
    torso_lift_link:
      - capsule: {from: [-0.0561, 0.0008, -0.2227], to: [-0.0560, -0.0005, -0.0716], radius: 0.2483}
      - box: {size: [0.3022, 0.2429, 0.0062], xyz: [-0.2523, 0.0000, 0.0082], rpy: [3.1411, 0.0003, 1.6280]}
    arm_left_1_link:
      - capsule: {from: [-0.0203, 0.0280, 0.1756], to: [0.0140, -0.0143, 0.0386], radius: 0.0716}
    arm_left_2_link:
      - capsule: {from: [-0.0051, -0.0088, 0.0052], to: [0.0216, -0.1251, -0.0381], radius: 0.0553}
    arm_left_3_link:
      - capsule: {from: [0.0280, 0.0203, 0.1555], to: [-0.0143, -0.0140, 0.0185], radius: 0.0716}
    arm_left_4_link:
      - capsule: {from: [0.0051, 0.0088, 0.0052], to: [-0.0216, 0.1251, -0.0381], radius: 0.0553}
    arm_left_5_link:
      - capsule: {from: [-0.0001, -0.0527, 0.1580], to: [-0.0001, 0.0003, -0.0070], radius: 0.0445}
    arm_left_6_link:
      - capsule: {from: [0.0607, -0.0007, -0.0275], to: [0.0180, 0.0010, -0.0417], radius: 0.0688}
    gripper_left_base_link:
      - capsule: {from: [-0.0014, -0.0007, 0.0073], to: [0.0036, 0.0009, 0.0844], radius: 0.0396}
    gripper_left_outer_finger_left_link:
      - capsule: {from: [-0.0019, 0.0417, -0.0000], to: [-0.0060, -0.0094, 0.0001], radius: 0.0141}
    gripper_left_inner_finger_left_link:
      - box: {size: [0.0380, 0.0609, 0.0119], xyz: [0.0000, 0.0245, -0.0000], rpy: [0.0002, 1.5707, -3.1414]}
    gripper_left_fingertip_left_link:
      - capsule: {from: [0.0044, 0.0009, 0.0001], to: [-0.0064, 0.0316, 0.0001], radius: 0.0184}
    gripper_left_inner_finger_right_link:
      - box: {size: [0.0380, 0.0609, 0.0119], xyz: [0.0000, 0.0245, -0.0000], rpy: [0.0002, 1.5707, -3.1414]}
    gripper_left_fingertip_right_link:
      - capsule: {from: [0.0044, 0.0009, 0.0001], to: [-0.0064, 0.0316, 0.0001], radius: 0.0184}
    gripper_left_outer_finger_right_link:
      - capsule: {from: [-0.0019, 0.0417, -0.0000], to: [-0.0060, -0.0094, 0.0001], radius: 0.0141}
    arm_right_1_link:
      - capsule: {from: [-0.0203, 0.0280, 0.1756], to: [0.0140, -0.0143, 0.0386], radius: 0.0716}
    arm_right_2_link:
      - capsule: {from: [-0.0051, -0.0088, 0.0052], to: [0.0216, -0.1251, -0.0381], radius: 0.0553}
    arm_right_3_link:
      - capsule: {from: [0.0280, 0.0203, 0.1555], to: [-0.0143, -0.0140, 0.0185], radius: 0.0716}
    arm_right_4_link:
      - capsule: {from: [0.0051, 0.0088, 0.0052], to: [-0.0216, 0.1251, -0.0381], radius: 0.0553}
    arm_right_5_link:
      - capsule: {from: [-0.0001, -0.0527, 0.1580], to: [-0.0001, 0.0003, -0.0070], radius: 0.0445}
    arm_right_6_link:
      - capsule: {from: [0.0607, -0.0007, -0.0275], to: [0.0180, 0.0010, -0.0417], radius: 0.0688}
    gripper_right_base_link:
      - capsule: {from: [-0.0014, -0.0007, 0.0073], to: [0.0036, 0.0009, 0.0844], radius: 0.0396}
    gripper_right_outer_finger_left_link:
      - capsule: {from: [-0.0019, 0.0417, -0.0000], to: [-0.0060, -0.0094, 0.0001], radius: 0.0141}
    gripper_right_inner_finger_left_link:
      - box: {size: [0.0380, 0.0609, 0.0119], xyz: [0.0000, 0.0245, -0.0000], rpy: [0.0002, 1.5707, -3.1414]}
    gripper_right_fingertip_left_link:
      - capsule: {from: [0.0044, 0.0009, 0.0001], to: [-0.0064, 0.0316, 0.0001], radius: 0.0184}
    gripper_right_inner_finger_right_link:
      - box: {size: [0.0380, 0.0609, 0.0119], xyz: [0.0000, 0.0245, -0.0000], rpy: [0.0002, 1.5707, -3.1414]}
    gripper_right_fingertip_right_link:
      - capsule: {from: [0.0044, 0.0009, 0.0001], to: [-0.0064, 0.0316, 0.0001], radius: 0.0184}
    gripper_right_outer_finger_right_link:
      - capsule: {from: [-0.0019, 0.0417, -0.0000], to: [-0.0060, -0.0094, 0.0001], radius: 0.0141}
    head_1_link:
      - capsule: {from: [0.0063, 0.0002, 0.0823], to: [-0.0131, 0.0013, 0.1155], radius: 0.0837}
    head_2_link:
      - box: {size: [0.2817, 0.2424, 0.1954], xyz: [-0.0188, 0.1013, 0.0003], rpy: [-0.2169, 1.5656, 0.1316]}
  disable:
    - [torso_base_link, arm_left_1_link]
    - [torso_base_link, arm_right_1_link]
    - [torso_lift_link, head_2_link]

    # the shoulders ride on the lift, beside the fixed column inside it: they cannot meet it
    - [torso_base_link, arm_left_2_link]
    - [torso_base_link, arm_right_2_link]
