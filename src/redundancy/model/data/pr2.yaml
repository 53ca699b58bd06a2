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
