# TALOS (PAL Robotics), from example-robot-data: two 7-DoF arms, the torso fixed.
# The default robot; its workspace frame is base_link, so task files written before robot
# profiles keep their meaning.
name: talos
description: PAL Robotics TALOS humanoid, arms only (base, legs, torso, head, grippers fixed)
model: {package: example-robot-data, urdf: robots/talos_data/robots/talos_reduced.urdf}
srdf: robots/talos_data/srdf/talos.srdf
arms:
  left: [arm_left_1_joint, arm_left_2_joint, arm_left_3_joint, arm_left_4_joint,
         arm_left_5_joint, arm_left_6_joint, arm_left_7_joint]
  right: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint,
          arm_right_5_joint, arm_right_6_joint, arm_right_7_joint]
# TCP 0.10 m along the gripper's approach axis (its -z); TCP x = approach (out of the palm),
# y = closing direction, so identity orientation in base_link is "hand pointing forward".
# The URDF's right gripper frame is the left one turned by pi about x.
tcp:
  left:
    link: gripper_left_base_link
    position: [0.0, 0.0, -0.10]
    rotation: [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]
  right:
    link: gripper_right_base_link
    position: [0.0, 0.0, -0.10]
    rotation: [[0.0, 0.0, -1.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]]
# elbows bent, TCPs at (0.40, +-0.22, 0.10) with identity orientation; found by IK from the
# mirrored seed (-0.6, 0.8, 0, -2.1, 0, 0, 0), chosen for the largest distance to the
# joint limits (0.40 rad, the elbow)
nominal:
  left: [0.030714522465551414, 0.44271972206728577, -0.7223779414914863, -1.9557258180761068,
         0.2541515106625694, 0.765476458742396, 0.10667759438698123]
  right: [-0.030714522467452585, -0.4427197220652707, 0.722377941491151, -1.9557258180753443,
          -0.2541515106743376, -0.7654764587408415, 0.10667759437850072]
workspace: {position: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
# The URDF efforts (44.6, 22.3, 17.9, 17.9, 3.0, 6.6, 6.6 Nm) cannot resist the paper's
# 100 N wrist push (it needs about 38 Nm at the elbow): we simulate a stronger TALOS.
limits:
  torque:
    arm_left_1_joint: 120.0
    arm_left_2_joint: 120.0
    arm_left_3_joint: 60.0
    arm_left_4_joint: 60.0
    arm_left_5_joint: 20.0
    arm_left_6_joint: 20.0
    arm_left_7_joint: 20.0
    arm_right_1_joint: 120.0
    arm_right_2_joint: 120.0
    arm_right_3_joint: 60.0
    arm_right_4_joint: 60.0
    arm_right_5_joint: 20.0
    arm_right_6_joint: 20.0
    arm_right_7_joint: 20.0
gains: {stiffness: 2500.0, damping: 170.0, rot_stiffness: 200.0, rot_damping: 5.0,
        nullspace_stiffness: 10.0, nullspace_damping: 1.0}
experiments: {push_N: 100.0}
