# uni_l: only the left hand acts (global trajectory and goal); the right hand is
# unspecified, stays compliant and carries no waypoints (Table II defaults).
version: 1
name: uni-l
start:
  left:  {position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
segments:
  - name: wipe table left
    category: uni_l
    duration: 4.0
    left:
      waypoints:
        - {t: 2.0, position: [0.47, 0.22, 0.05], rpy: [0, 0, 0]}
        - {t: 4.0, position: [0.42, 0.24, 0.08], rpy: [0, 0, 0]}
