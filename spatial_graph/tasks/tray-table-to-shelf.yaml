# Pick the tray from the table with both hands, carry it and put it on the shelf. The tray
# rests on the table (`at`) until the hands arrive at its grasp points (the grasp offsets,
# in the tray's frame); both hands then hold it (`sym`: the internal force between them is
# regulated at `squeeze_N`), lift it, carry it forward over the shelf and lower it; after
# the release it is left to the physics on the shelf. Written from docs/objects.md.
# World frame: TALOS base_link (x forward, y left, z up), metres, seconds, kilograms,
# newtons. Feasible on talos and pr2; g1's arms do not reach the shelf.
version: 1
name: tray-table-to-shelf
# Both hands start 14 cm above their grasp points, pointing forward (the TCP's identity
# orientation), on either side of the tray.
start:
  left:  {position: [0.36, 0.20, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.36, -0.20, 0.10], rpy: [0, 0, 0]}
# The table and the shelf are fixed boxes (centre, half-extents along the world axes),
# narrower than the tray (y half-extent 0.09 against the tray's 0.20), so the grippers
# reach its short edges beside them, not above them.
scene:
  table: {position: [0.40, 0.0, -0.07], size: [0.14, 0.09, 0.02]}     # top at z = -0.05
  boxes:
    - {name: shelf, position: [0.58, 0.0, 0.09], size: [0.10, 0.09, 0.02]} # top at z = 0.11
objects:
  - name: tray
    shape: box
    size: [0.08, 0.20, 0.01]                               # half-extents [m], lying flat
    mass: 0.4
    max_force: 30                                          # the grasp slips above 30 N
    squeeze_N: 3                                           # internal force held [N]
    at: {position: [0.36, 0.0, -0.04], rpy: [0, 0, 0]}     # on the table's top
    grasp:                                                 # TCP poses in the tray's frame:
      left:  {position: [0, 0.20, 0], rpy: [0, 0, 0]}      # its +y edge
      right: {position: [0, -0.20, 0], rpy: [0, 0, 0]}     # its -y edge
segments:
  # Each hand goes down to its grasp point on its own; a hand must arrive within 20 mm
  # (and 0.35 rad) of it, or the run stalls with `grasp missed`.
  - name: reach tray
    category: uncoord_bi
    duration: 2.5
    left:
      waypoints:
        - {t: 2.5, position: [0.36, 0.20, -0.04], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 2.5, position: [0.36, -0.20, -0.04], rpy: [0, 0, 0]}
  # Both hands hold the tray (`hold`) and keep their relative pose (`sym`): lift it
  # 21 cm, clear of the shelf's top.
  - name: lift
    category: sym
    grounding: leader-switch
    duration: 2.0
    hold: {left: tray, right: tray}
    left:
      waypoints:
        - {t: 2.0, position: [0.36, 0.20, 0.17], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 2.0, position: [0.36, -0.20, 0.17], rpy: [0, 0, 0]}
  # Carry it forward over the shelf.
  - name: carry to shelf
    category: sym
    grounding: leader-switch
    duration: 2.5
    hold: {left: tray, right: tray}
    left:
      waypoints:
        - {t: 2.5, position: [0.54, 0.20, 0.17], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 2.5, position: [0.54, -0.20, 0.17], rpy: [0, 0, 0]}
  # Lower it onto the shelf: its centre 1 cm above the shelf's top (z = 0.11), its
  # half-thickness.
  - name: put down
    category: sym
    grounding: leader-switch
    duration: 2.0
    hold: {left: tray, right: tray}
    left:
      waypoints:
        - {t: 2.0, position: [0.54, 0.20, 0.12], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 2.0, position: [0.54, -0.20, 0.12], rpy: [0, 0, 0]}
  # No hold: both hands let go at the start of this segment, open outwards and move back.
  # The summary says where the tray ended against where the task put it.
  - name: release and retreat
    category: uncoord_bi
    duration: 2.5
    left:
      waypoints:
        - {t: 1.0, position: [0.54, 0.24, 0.15], rpy: [0, 0, 0]}
        - {t: 2.5, position: [0.40, 0.22, 0.15], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 1.0, position: [0.54, -0.24, 0.15], rpy: [0, 0, 0]}
        - {t: 2.5, position: [0.40, -0.22, 0.15], rpy: [0, 0, 0]}
