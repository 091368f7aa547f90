# uni_r: only the right hand acts; the left hand is unspecified (Table II defaults).
version: 1
name: uni-r
start:
  left:  {position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
segments:
  - name: wipe table right
    category: uni_r
    duration: 4.0
    right:
      waypoints:
        - {t: 2.0, position: [0.47, -0.22, 0.05], rpy: [0, 0, 0]}
        - {t: 4.0, position: [0.42, -0.24, 0.08], rpy: [0, 0, 0]}
