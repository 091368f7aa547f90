# sym, grounding: leader-switch. Both hands hold one object: each hand is relative to the other
# (Table II), the relative pose stays constant (right hand 0.44 m to the right of the left
# hand) and the grounding anchors the pair in the world.
version: 1
name: sym-leader-switch
start:
  left:  {position: [0.42, 0.22, 0.15], rpy: [0, 0, 0]}
  right: {position: [0.42, -0.22, 0.15], rpy: [0, 0, 0]}
segments:
  - name: carry tray forward and down
    category: sym
    grounding: leader-switch
    duration: 5.0
    left:
      waypoints:
        - {t: 2.5, position: [0.46, 0.22, 0.11], rpy: [0, 0, 0]}
        - {t: 5.0, position: [0.49, 0.22, 0.06], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 2.5, position: [0.46, -0.22, 0.11], rpy: [0, 0, 0]}
        - {t: 5.0, position: [0.49, -0.22, 0.06], rpy: [0, 0, 0]}
