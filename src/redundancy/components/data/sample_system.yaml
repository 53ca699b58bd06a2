# The sample system of spec §5: the redundancy module, the SmartPal5 controller, the trajectory
# module, the planner and the MuJoCo simulator (OpenHRP3 in the original), in one process.
# `redundancy run` loads this file, sets the scenario, the period and the initial configuration,
# and runs it. docs/sample-system.md explains the wiring and the one-cycle delays.
name: sample
description: >-
  The sample simulation of any robot (default SmartPal5): Planner -> TrajectoryCalculation ->
  RedundancySolutionCore -> SmartPalController -> Simulator, and back.
transport: inproc

# The robot: a shipped name or the path of a robot file (`redundancy run --robot` sets it).
parameters:
  robot: smartpal5

components:
  - name: Simulator
    type: Simulator
    config: {robot: "${robot}", mode: high_gain, period_s: 0.01}
  - name: SmartPalController
    type: SmartPalController
    config: {robot: "${robot}"}
  - name: Planner
    type: Planner
    config: {robot: "${robot}"}
  - name: TrajectoryCalculation
    type: TrajectoryCalculation
    config: {robot: "${robot}"}
  - name: RedundancySolutionCore
    type: RedundancySolutionCore
    config: {robot: "${robot}", period_s: 0.01}

data_connections:
  # spec §5.3, the connection table of RT System Editor
  - from: SmartPalController.q_cur_out
    to: RedundancySolutionCore.q_cur_in
  - from: RedundancySolutionCore.q_ref_out
    to: SmartPalController.q_arm_ref_in
  - from: RedundancySolutionCore.xyzR_out
    to: TrajectoryCalculation.xyzR_cur_in
  - from: RedundancySolutionCore.redun_cur_out
    to: TrajectoryCalculation.redun_cur_in
  - from: TrajectoryCalculation.xyzR_ref_out
    to: RedundancySolutionCore.xyzR_in
  - from: TrajectoryCalculation.redun_ref_out
    to: RedundancySolutionCore.redun_ref_in
  - from: TrajectoryCalculation.plan_flag_out
    to: Planner.flag_arm_in
  - from: Planner.plan_rarm_out
    to: TrajectoryCalculation.xyzR_R_final_in
  - from: Planner.plan_larm_out
    to: TrajectoryCalculation.xyzR_L_final_in
  - from: Planner.plan_odv_out
    to: TrajectoryCalculation.odv_final_in
  - from: Planner.plan_relbow_out
    to: TrajectoryCalculation.relbow_final_in
  - from: Planner.plan_lelbow_out
    to: TrajectoryCalculation.lelbow_final_in
  - from: Planner.plan_waist_out
    to: TrajectoryCalculation.waist_final_in
  # the simulator's links (GrxUI's ControllerBridge in the original)
  - from: SmartPalController.q_ref_out
    to: Simulator.q_ref_in
  - from: SmartPalController.dq_ref_out
    to: Simulator.dq_ref_in
  - from: SmartPalController.ddq_ref_out
    to: Simulator.ddq_ref_in
  - from: Simulator.q_cur_out
    to: SmartPalController.q_cur_in

service_connections:
  - consumer: Planner.toRedundancy
    provider: RedundancySolutionCore.toRedundancy

execution:
  context: stepped
  period_s: 0.01
  # Simulator first: the controller reads this cycle's simulated state and the core this cycle's
  # virtual state. Planner before TrajectoryCalculation and the core: a phase's service calls and
  # final targets take effect in the cycle the planner issues them. The core's command reaches
  # the simulator two cycles later (controller next cycle, simulator the cycle after): a loop
  # through the controller in both directions always has two one-cycle delays.
  order: [Simulator, SmartPalController, Planner, TrajectoryCalculation, RedundancySolutionCore]
