# loosely, sync: end. No physical interaction between the hands; the left hand follows a
# global trajectory, the right hand a global trajectory towards a goal relative to the left
# hand (Table III, left B / right C). loosely has no Table II defaults: types are written.
version: 1
name: loosely-end
start:
  left:  {position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
segments:
  - name: hold cup, pour next to it
    category: loosely
    sync: end
    duration: 4.0
    left:
      trajectory: global
      goal: global
      waypoints:
        - {t: 4.0, position: [0.45, 0.21, 0.08], rpy: [0, 0, 0]}
    right:
      trajectory: global
      goal: relative
      waypoints:
        - {t: 2.0, position: [0.44, -0.20, 0.12], rpy: [0, 0, 0]}
        - {t: 4.0, position: [0.46, -0.20, 0.14], rpy: [0, 0, 0]}
