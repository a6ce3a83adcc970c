# expect: 9 links[0].body.com[0]: 1e200 is beyond ±1e6, the range of a robot file's numbers
name: corpus_arm
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body:
      mass: 2.0
      com: [1e200, 0.0, 0.0]
      inertia: { xx: 0.1, yy: 0.1, zz: 0.1 }
