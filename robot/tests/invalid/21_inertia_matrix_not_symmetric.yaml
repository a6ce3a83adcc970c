# expect: 12 links[0].body.inertia[1][0]: inertia matrix is not symmetric
name: corpus_arm
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body:
      mass: 2.0
      com: [0.1, 0.0, 0.0]
      inertia:
        - [0.01, 0.001, 0.0]
        - [0.002, 0.02, 0.0]
        - [0.0, 0.0, 0.02]
  - name: link2
    joint: { type: revolute, axis: [0, 1, 0], origin: [0.2, 0, 0] }
    frustum: { direction: [1, 0, 0], length: 0.4, base_radius: 0.04, tip_radius: 0.03, mass: 3.0 }
