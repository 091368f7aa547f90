# Paper Sec. V-A 4) symmetric tube lift with the tube and a table: both hands hold one long
# tube (1 kg) and lift it off the table (sym, leader-switch grounding: the left leads at the
# start). The same task without objects is scenario-symmetric.yaml, which the scenarios
# experiment runs.
version: 1
name: scenario-symmetric-objects
start:
  left:  {position: [0.42, 0.22, 0.03], rpy: [0, 0, 0]}
  right: {position: [0.42, -0.22, 0.03], rpy: [0, 0, 0]}
scene:
  table: {position: [0.55, 0.0, -0.05], size: [0.25, 0.5, 0.02]}   # centre, half-extents [m]
objects:
  - {name: tube, shape: cylinder, size: [0.03, 0.35], mass: 1.0, max_force: 40}
segments:
  - name: lift the tube
    category: sym
    grounding: leader-switch
    duration: 10.0
    hold: {left: tube, right: tube}
    left:
      waypoints:
        - {t: 10.0, position: [0.42, 0.22, 0.18], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 10.0, position: [0.42, -0.22, 0.18], rpy: [0, 0, 0]}
