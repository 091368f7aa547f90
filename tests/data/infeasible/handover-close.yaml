# A handover written from the docs: the hands meet 0.14 m apart, where TALOS's grippers
# touch (side by side, hands pointing forward, they need about 0.17 m).
version: 1
name: handover-close
start:
  left:  {position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
segments:
  - name: bring object
    category: uni_r
    duration: 2.0
    right:
      waypoints:
        - {t: 2.0, position: [0.45, -0.07, 0.10], rpy: [0, 0, 0]}
  - name: hand over
    category: asym_r_dom
    duration: 2.0
    left:
      waypoints:
        - {t: 2.0, position: [0.45, 0.07, 0.10], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 2.0, position: [0.45, -0.07, 0.10], rpy: [0, 0, 0]}
