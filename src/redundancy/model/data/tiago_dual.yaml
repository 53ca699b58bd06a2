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
