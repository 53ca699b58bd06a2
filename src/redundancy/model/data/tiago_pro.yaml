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
