# A tray resting on a table is taken by both hands at its short edges, lifted, carried
# forward and put down on a shelf; the hands let go and retreat. The tray rests at its
# 'at' pose until the hands arrive at its grasp points (the grasp offsets, in the tray's
# frame); after the release it is left to the physics on the shelf. Written from
# docs/objects.md. World frame: TALOS base_link (x forward, y left, z up), metres, seconds,
# kilograms, newtons.
version: 1
name: tray-table-to-shelf
start:
  left:  {position: [0.36, 0.20, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.36, -0.20, 0.10], rpy: [0, 0, 0]}
scene:
  table: {position: [0.40, 0.0, -0.07], size: [0.14, 0.15, 0.02]}     # top at z = -0.05
  boxes:
    - {name: shelf, position: [0.58, 0.0, 0.09], size: [0.10, 0.15, 0.02]} # top at z = 0.11
objects:
  - name: tray
    shape: box
    size: [0.08, 0.20, 0.01]                               # half-extents [m], lying flat
    mass: 0.4
    max_force: 30
    squeeze_N: 3
    at: {position: [0.36, 0.0, -0.04], rpy: [0, 0, 0]}     # on the table's top
    grasp:                                                 # TCP poses in the tray's frame
      left:  {position: [0, 0.20, 0], rpy: [0, 0, 0]}
      right: {position: [0, -0.20, 0], rpy: [0, 0, 0]}
segments:
  - name: reach tray
    category: uncoord_bi
    duration: 2.5
    left:
      waypoints:
        - {t: 2.5, position: [0.36, 0.20, -0.04], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 2.5, position: [0.36, -0.20, -0.04], rpy: [0, 0, 0]}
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
