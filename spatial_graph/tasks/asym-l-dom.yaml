# asym_l_dom: the left hand dominates, the right hand leads (global trajectory and goal)
# and the left hand follows relative to it (Table II defaults). Both hands carry an
# object downwards with a constant offset.
version: 1
name: asym-l-dom
start:
  left:  {position: [0.42, 0.22, 0.15], rpy: [0, 0, 0]}
  right: {position: [0.42, -0.22, 0.15], rpy: [0, 0, 0]}
segments:
  - name: lower box, left hand dominant
    category: asym_l_dom
    duration: 5.0
    left:
      waypoints:
        - {t: 2.5, position: [0.43, 0.22, 0.10], rpy: [0, 0, 0]}
        - {t: 5.0, position: [0.44, 0.22, 0.05], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 2.5, position: [0.43, -0.22, 0.10], rpy: [0, 0, 0]}
        - {t: 5.0, position: [0.44, -0.22, 0.05], rpy: [0, 0, 0]}
