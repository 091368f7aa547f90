# uncoord_bi: both hands act on global goals, independently of each other.
version: 1
name: uncoord-bi
start:
  left:  {position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
segments:
  - name: reach two cups
    category: uncoord_bim      # the paper's spelling, accepted as an alias of uncoord_bi
    duration: 3.0
    left:
      waypoints:
        - {t: 3.0, position: [0.48, 0.24, 0.06], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 1.5, position: [0.43, -0.21, 0.12], rpy: [0, 0, 0]}
        - {t: 3.0, position: [0.46, -0.20, 0.15], rpy: [0, 0, 0]}
