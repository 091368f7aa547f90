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
# Pushes act on the wrist roll links (the wrist housing at the end of the forearm), not on
# the default wrist yaw link: the wrist pitch and yaw joints have 5 Nm, so a push of more
# than about 75 N on the yaw link (0.07 m from the pitch axis) flips the hand over and
# spins the wrist past 50 rad/s, which the runner reports as diverged.
wrist: {left: left_wrist_roll_link, right: right_wrist_roll_link}
# Task coordinates: the workspace frame sits 0.06 m behind and 0.08 m above the pelvis
# origin, so the bundled tasks' hands (x 0.36-0.49, y +-0.15-0.25, z 0-0.18) lie in front
# of G1's shorter arms (shoulder to TCP about 0.48 m). Found by a grid search over offsets
# for the largest distance to the joint limits over every bundled task's waypoints by IK,
# then checked with the feasibility check (at (-0.08, 0, 0.05) it finds the right upper arm
# touching the torso in the stirring scenario).
workspace: {position: [-0.06, 0.0, 0.08], rpy: [0.0, 0.0, 0.0]}
# TCPs at (0.40, +-0.22, 0.10) in the task frame with identity orientation (as TALOS's);
# found by controller.robot_model.inverse_kinematics from the seed
# (-0.3, +-0.2, 0, 0.8, 0, 0, 0). G1's elbow zero already bends the forearm forward by 90
# degrees, so elbow -0.25 is a bent elbow; the closest joint limit is 0.80 rad away (the
# elbow).
nominal:
  left: [-0.22886559756706296, 0.22766368790635738, 0.24958471184564904,
         -0.24594291047195813, -0.19183991697428818, 0.5125514492855643,
         -0.13943793820619688]
  right: [-0.22886754990205108, -0.2276863036927927, -0.24961598180836145,
          -0.2459191807009842, 0.1918527330265346, 0.5125402628392492,
          0.13946966927701415]
# The URDF's limits (25 Nm shoulder, elbow, wrist roll; 5 Nm wrist pitch and yaw; 22-37
# rad/s) are usable as they are: no overrides.
# G1's hands are light (0.25 kg, rotational inertia about 2e-4 kg m^2): TALOS's rotational
# damping (5 Nms/rad) makes the wrists oscillate at 1 kHz. Measured with ArmLoop (hold 1 s,
# then 40 N on the left wrist yaw link for 1 s): rotational damping 0.5 holds, 0.8
# limit-cycles; rotational stiffness 300 holds, 600 limit-cycles; 100/0.3 is used (the
# pushed hand turns 2 degrees; with 10 Nm/rad it turned 20, which moves a relative follower
# 0.44 m away by centimetres). As on TALOS, the translational stiffness is chosen so that
# the experiments' push moves the hand about 40 mm (past the 30 mm pause threshold):
# 1000 N/m against 50 N gives 43 mm; 2000 N/m holds as well. The damping (100 Ns/m) is what
# keeps a compliant (free) arm below 50 rad/s under the robustness sweep's 150 N push; with
# 60 Ns/m the push swings it to 51 rad/s, which the runner reports as diverged.
gains: {stiffness: 1000.0, damping: 100.0, rot_stiffness: 100.0, rot_damping: 0.3,
        nullspace_stiffness: 2.0, nullspace_damping: 0.2}
# The push: holding 50 N on a wrist at the nominal posture takes 44 % of a joint's torque
# limit (gravity included); the controller's torques peak at 58 % and the hand moves 43 mm.
# 100 N would take 75 % statically, but at its onset the controller's torques exceed the
# limits (peak 106 %) and the hand turns 7.4 degrees: too much for G1.
experiments: {push_N: 50.0}
