# Two uncoordinated segments in which the arms swap sides in 0.5 s: they pass through
# each other.
version: 1
name: arms-swap
start:
  left:  {position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
segments:
  - name: forward
    category: uncoord_bi
    duration: 1.0
    left:
      waypoints:
        - {t: 1.0, position: [0.45, 0.22, 0.10], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 1.0, position: [0.45, -0.22, 0.10], rpy: [0, 0, 0]}
  - name: swap sides
    category: uncoord_bi
    duration: 0.5
    left:
      waypoints:
        - {t: 0.5, position: [0.45, -0.22, 0.10], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 0.5, position: [0.45, 0.22, 0.10], rpy: [0, 0, 0]}
