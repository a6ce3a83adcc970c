# expect: 6 links[0].joint.origin[0]: 1e308 is beyond ±1e6
name: corpus_arm
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [1e308, 0, 0] }
    body:
      mass: 2.0
      com: [0.1, 0.0, 0.0]
      inertia: { xx: 0.1, yy: 0.1, zz: 0.1 }
