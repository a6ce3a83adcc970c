# expect: 4 snap_tolerance: snap tolerance must be between 0 and 1e-3, found 0.01
name: corpus_arm
gravity: [0.0, 0.0, -9.81]
snap_tolerance: 0.01
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body:
      mass: 1.0
      com: [0.1, 0.0, 0.0]
      inertia: { xx: 0.1, yy: 0.1, zz: 0.1 }
