# The rolling-dough sequence of the paper (Sec. III-C, Fig. 6) with its objects and a table:
# the left hand pushes the bowl aside (uni_l, holding the bowl), both hands reach the rolling
# pin (uncoord_bi, holding nothing: the bowl is released), both roll the dough holding the
# pin (sym, leader-switch grounding), both release it and return to rest (uncoord_bi).
# The same task without objects is roll-dough.yaml. World frame: TALOS base_link (x forward,
# y left, z up), metres, seconds, kilograms, newtons.
version: 1
name: roll-dough-objects
start:
  left:  {position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
defaults:
  thresholds: {pause: 0.03, resume: 0.01, margin: 0.02}
scene:
  table: {position: [0.55, 0.0, -0.05], size: [0.25, 0.5, 0.02]}   # centre, half-extents [m]
objects:
  # cylinder size: [radius, half-length] [m]; max_force: internal load a grasp withstands [N]
  - {name: rolling-pin, shape: cylinder, size: [0.025, 0.30], mass: 0.8, max_force: 40}
  - {name: bowl, shape: cylinder, size: [0.07, 0.04], mass: 0.3, max_force: 30}
segments:
  - name: push bowl aside
    category: uni_l
    duration: 3.0
    hold: {left: bowl}
    left:
      waypoints:
        - {t: 1.5, position: [0.45, 0.23, 0.06], rpy: [0, 0, 0]}
        - {t: 3.0, position: [0.44, 0.25, 0.08], rpy: [0, 0, 0]}
  - name: reach rolling pin
    category: uncoord_bi
    duration: 3.0
    left:
      waypoints:
        - {t: 3.0, position: [0.42, 0.20, 0.05], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 3.0, position: [0.42, -0.20, 0.05], rpy: [0, 0, 0]}
  - name: roll dough
    category: sym
    grounding: leader-switch
    duration: 6.0
    hold: {left: rolling-pin, right: rolling-pin}
    # both hands hold the pin: the right hand stays 0.40 m to the right of the left hand
    left:
      trajectory: relative
      goal: relative
      waypoints:
        - {t: 2.0, position: [0.48, 0.20, 0.05], rpy: [0, 0, 0]}
        - {t: 4.0, position: [0.38, 0.20, 0.05], rpy: [0, 0, 0]}
        - {t: 6.0, position: [0.45, 0.20, 0.05], rpy: [0, 0, 0]}
    right:
      trajectory: relative
      goal: relative
      waypoints:
        - {t: 2.0, position: [0.48, -0.20, 0.05], rpy: [0, 0, 0]}
        - {t: 4.0, position: [0.38, -0.20, 0.05], rpy: [0, 0, 0]}
        - {t: 6.0, position: [0.45, -0.20, 0.05], rpy: [0, 0, 0]}
  - name: release and return
    category: uncoord_bi
    duration: 3.0
    left:
      waypoints:
        - {t: 1.5, position: [0.43, 0.21, 0.10], rpy: [0, 0, 0]}
        - {t: 3.0, position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 1.5, position: [0.43, -0.21, 0.10], rpy: [0, 0, 0]}
        - {t: 3.0, position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
