# A logically valid task TALOS cannot do: the left waypoint is 1.40 m in front of the base.
version: 1
name: out-of-reach
start:
  left:  {position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
segments:
  - name: reach far
    category: uni_l
    duration: 3.0
    left:
      waypoints:
        - {t: 3.0, position: [1.40, 0.22, 0.15], rpy: [0, 0, 0]}
