# A jar stands on the table with its lid on. The left hand takes the jar low, from the
# back-left, and holds it still; the right hand takes the lid from the back-right, turns it
# a quarter turn about the jar's axis (unscrewing it), lifts it off and puts it down on a
# small stand beside the jar; both hands let go and retreat. Written from docs/objects.md.
# World frame: TALOS base_link (x forward, y left, z up), metres, seconds, kilograms.
# Feasible on talos only: the turn takes the g1 and pr2 wrists past their limits.
version: 1
name: jar-lid
# Start poses: the left hand 8 cm behind its grasp on the jar, pointing along it (yaw -45
# degrees: forward and to the right); the right hand beside the lid, yaw +17 degrees.
start:
  left:  {position: [0.403, 0.057, 0.08], rpy: [0, 0, -0.7854]}
  right: {position: [0.40, -0.15, 0.15], rpy: [0, 0, 0.3]}
# The table's top is at z = 0 (centre -0.02, half-height 0.02). The stand is a post on
# the table's right edge, narrower than the lid, its top at z = 0.10: the right gripper
# can put the lid on it without touching the table.
scene:
  table: {position: [0.46, 0.0, -0.02], size: [0.10, 0.10, 0.02]}
  boxes:
    - {name: stand, position: [0.44, -0.12, 0.05], size: [0.015, 0.015, 0.05]}
# Both objects rest in the scene (`at`): the jar on the table, the lid on the jar. Resting
# objects collide with each other, so the lid stays on the jar until the right hand takes
# it. Each hand's grasp offset is its TCP pose in the object's frame.
objects:
  - name: jar
    shape: cylinder
    size: [0.035, 0.10]                                     # radius, half-length: 20 cm tall
    mass: 0.3
    max_force: 30
    at: {position: [0.46, 0.0, 0.10], rpy: [0, 0, 0]}       # on the table's top
    grasp:
      left: {position: [0, 0, -0.02], rpy: [0, 0, -0.7854]} # 2 cm below its middle
  - name: lid
    shape: cylinder
    size: [0.04, 0.012]
    mass: 0.05
    max_force: 20
    at: {position: [0.46, 0.0, 0.212], rpy: [0, 0, 0]}      # on the jar's top (z = 0.20)
    grasp:
      right: {position: [0, 0, 0], rpy: [0, 0, 0.3]}        # at its centre, the rim in the fingers
segments:
  # Each hand goes to its grasp point; a hand must arrive within 20 mm (and 0.35 rad) of
  # it, or the run stalls with `grasp missed`. The TCPs end 13 cm apart, one above the
  # other: the left gripper comes from the back-left, the right one from the back-right.
  - name: reach jar and lid
    category: uncoord_bi
    duration: 2.5
    left:
      waypoints:
        - {t: 2.5, position: [0.46, 0.0, 0.08], rpy: [0, 0, -0.7854]}
    right:
      waypoints:
        - {t: 2.5, position: [0.46, 0.0, 0.212], rpy: [0, 0, 0.3]}
  # The turn (asym_r_dom): the left hand leads and holds the jar still (global); the
  # dominant right hand turns the lid relative to it, a yaw of 90 degrees about the jar's
  # axis in 3 s.
  - name: turn lid
    category: asym_r_dom
    duration: 3.0
    hold: {left: jar, right: lid}
    left:
      waypoints:
        - {t: 3.0, position: [0.46, 0.0, 0.08], rpy: [0, 0, -0.7854]}
    right:
      waypoints:
        - {t: 1.5, position: [0.46, 0.0, 0.212], rpy: [0, 0, 1.0854]}
        - {t: 3.0, position: [0.46, 0.0, 0.212], rpy: [0, 0, 1.8708]}
  # The right hand lifts the lid off, still relative to the jar the left hand holds.
  - name: lift lid off
    category: asym_r_dom
    duration: 1.5
    hold: {left: jar, right: lid}
    left:
      waypoints:
        - {t: 1.5, position: [0.46, 0.0, 0.08], rpy: [0, 0, -0.7854]}
    right:
      waypoints:
        - {t: 1.5, position: [0.46, 0.0, 0.25], rpy: [0, 0, 1.8708]}
  # The right hand carries the lid to the stand and puts it down there (its own goal); the
  # left hand keeps the jar on the table.
  - name: put lid on stand
    category: uncoord_bi
    duration: 3.0
    hold: {left: jar, right: lid}
    left:
      waypoints:
        - {t: 3.0, position: [0.46, 0.0, 0.08], rpy: [0, 0, -0.7854]}
    right:
      waypoints:
        - {t: 1.8, position: [0.44, -0.12, 0.17], rpy: [0, 0, 0.3]}
        - {t: 3.0, position: [0.44, -0.12, 0.113], rpy: [0, 0, 0.3]}
  # Both hands let go (the jar stays on the table, the lid on the stand) and move back.
  - name: release and retreat
    category: uncoord_bi
    duration: 2.5
    left:
      waypoints:
        - {t: 2.5, position: [0.403, 0.057, 0.08], rpy: [0, 0, -0.7854]}
    right:
      waypoints:
        - {t: 2.5, position: [0.40, -0.16, 0.16], rpy: [0, 0, 0.3]}
