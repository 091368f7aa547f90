# Unitree G1 (29 DoF, rev 1.0), from example-robot-data: two 7-DoF arms; the floating base,
# legs, waist and the rest are welded at zero (the pelvis is the fixed root).
name: g1
description: Unitree G1 humanoid (29 DoF, rev 1.0), arms only (base, legs, waist fixed)
model: {package: example-robot-data, urdf: robots/g1_description/urdf/g1_29dof_rev_1_0.urdf}
arms:
  left: [left_shoulder_pitch_joint, left_shoulder_roll_joint, left_shoulder_yaw_joint,
         left_elbow_joint, left_wrist_roll_joint, left_wrist_pitch_joint, left_wrist_yaw_joint]
  right: [right_shoulder_pitch_joint, right_shoulder_roll_joint, right_shoulder_yaw_joint,
          right_elbow_joint, right_wrist_roll_joint, right_wrist_pitch_joint,
          right_wrist_yaw_joint]
# TCP 0.07 m along the rubber hand's x (the forearm axis, out of the palm), in the middle
# of the hand; the hand frames of both sides are aligned with the pelvis at zero, so
# identity orientation in the task frame is "hand pointing forward" (x = approach).
tcp:
  left: {link: left_rubber_hand, position: [0.07, 0.0, 0.0]}
  right: {link: right_rubber_hand, position: [0.07, 0.0, 0.0]}
# Task coordinates: the workspace frame sits 0.08 m behind and 0.05 m above the pelvis
# origin, so the bundled tasks' hands (x 0.36-0.49, y +-0.15-0.25, z 0-0.18) lie in front
# of G1's shorter arms (shoulder to TCP about 0.48 m); found by a grid search over offsets
# for the largest distance to the joint limits over every bundled task's waypoints by IK.
workspace: {position: [-0.08, 0.0, 0.05], rpy: [0.0, 0.0, 0.0]}
# TCPs at (0.42, +-0.22, 0.10) in the task frame with identity orientation; found by
# controller.robot_model.inverse_kinematics from the seed (-0.3, +-0.2, 0, 0.8, 0, 0, 0).
# G1's elbow zero already bends the forearm forward by 90 degrees, so elbow -0.095 is a
# bent elbow; the closest joint limit is 0.95 rad away (the elbow).
nominal:
  left: [-0.1798436313898175, 0.2137885301901315, 0.21325506621103166, -0.09501326527420965,
         -0.1815320244102698, 0.3082659785879304, -0.1452891228453463]
  right: [-0.17984680427014646, -0.21381298110604097, -0.21328237437012063,
          -0.0949893184512427, 0.18154905695327464, 0.3082550319618703, 0.14531766682786593]
# The URDF's limits (25 Nm shoulder, elbow, wrist roll; 5 Nm wrist pitch and yaw; 22-37
# rad/s) are usable as they are: no overrides.
# G1's hands are light (0.25 kg, rotational inertia about 2e-4 kg m^2): TALOS's rotational
# gains (200 Nm/rad, 5 Nms/rad) make the wrists oscillate at 1 kHz. Measured with ArmLoop
# (hold 1 s, then 30 N on the left wrist for 1 s): rotational 20/0.5 holds, 40/1 limit-cycles;
# with rotational 10/0.25 the translational stiffness holds up to 2000 N/m (1500 is used).
gains: {stiffness: 1500.0, damping: 80.0, rot_stiffness: 10.0, rot_damping: 0.25,
        nullspace_stiffness: 2.0, nullspace_damping: 0.2}
# Held against 40 N on a wrist, the controller's torques peak at 73 % of a joint's limit
# (29 mm deflection); against 100 N they would need 23 times the limits.
experiments: {push_N: 40.0}
