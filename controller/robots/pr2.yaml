# Willow Garage PR2, from example-robot-data: two 7-DoF arms; the base, the torso lift (at
# its lowest), the head and the grippers are fixed. The forearm and wrist rolls are
# continuous joints, read as revolute +-2 pi.
name: pr2
description: Willow Garage PR2, arms only (base, torso lift, head, grippers fixed)
model: {package: example-robot-data, urdf: robots/pr2_description/urdf/pr2.urdf}
srdf: robots/pr2_description/srdf/pr2.srdf
# one link's inertia violates the triangle inequality; MuJoCo's compiler balances it
balance_inertia: true
arms:
  left: [l_shoulder_pan_joint, l_shoulder_lift_joint, l_upper_arm_roll_joint,
         l_elbow_flex_joint, l_forearm_roll_joint, l_wrist_flex_joint, l_wrist_roll_joint]
  right: [r_shoulder_pan_joint, r_shoulder_lift_joint, r_upper_arm_roll_joint,
          r_elbow_flex_joint, r_forearm_roll_joint, r_wrist_flex_joint, r_wrist_roll_joint]
# The URDF's gripper tool frames (between the fingertips): x = approach, y = closing
# direction, aligned with the base at zero, so identity is "hand pointing forward".
tcp:
  left: {link: l_gripper_tool_frame}
  right: {link: r_gripper_tool_frame}
# Task coordinates: the workspace frame sits 0.25 m ahead of and 0.45 m above
# base_footprint (the floor), so the bundled tasks' hands are at table height in front of
# the shoulders (x 0.61-0.74, z 0.45-0.63 in base_footprint); found by a grid search over
# offsets for the largest distance to the joint limits over every bundled task by IK.
workspace: {position: [0.25, 0.0, 0.45], rpy: [0.0, 0.0, 0.0]}
# TCPs at (0.40, +-0.22, 0.10) in the task frame with identity orientation (as TALOS's),
# elbows out to the side (the PR2 way); found by controller.robot_model.inverse_kinematics
# from the seed (+-0.6, 0.22, +-2.08, -1.55, -+2.64, -1.13, +-1.01); closest joint limit
# 0.70 rad away (the elbow).
nominal:
  left: [0.625602263926793, 0.22464948916237593, 2.0889956562417265, -1.6165435645439037,
         -2.6366679080328717, -1.1780943718893695, 1.0343527530822283]
  right: [-0.625602263926793, 0.22464948916237604, -2.0889956562417265,
          -1.6165435645439037, 2.6366679080328717, -1.1780943718893697,
          -1.0343527530822283]
# The URDF's 30 Nm shoulder lift effort is the motor's share: the real PR2 carries its
# arm's weight with a spring counterbalance the URDF does not model, so gravity alone
# needs 38 Nm at the nominal posture. We give the shoulder lift 70 Nm (motor plus the
# counterbalance's share); every other limit is the URDF's.
limits:
  torque:
    l_shoulder_lift_joint: 70.0
    r_shoulder_lift_joint: 70.0
# TALOS's gains hold the PR2 arms (ArmLoop: 0.03 mm drift in 1 s, no MuJoCo warning). As on
# TALOS, the translational stiffness is chosen so that the experiments' push moves the hand
# about 40 mm (past the 30 mm pause threshold): 1000 N/m against 40 N gives 40 mm, with the
# damping scaled by the square root of the stiffness (170 -> 107 Ns/m).
gains: {stiffness: 1000.0, damping: 107.0, rot_stiffness: 200.0, rot_damping: 5.0,
        nullspace_stiffness: 10.0, nullspace_damping: 1.0}
# The push: holding 40 N on a wrist at the nominal posture takes 73 % of a joint's torque
# limit (gravity included; the controller's torques peak at 77 %); 100 N would take 127 %.
experiments: {push_N: 40.0}
