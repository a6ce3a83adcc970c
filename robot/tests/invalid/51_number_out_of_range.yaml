# expect: 9 links[0].body.com[2]: number -1e400 is out of range
name: corpus_arm
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body:
      mass: 2.0
      com: [0.1, 0.0, -1e400]
      inertia: { xx: 0.01, yy: 0.02, zz: 0.02, xy: 0.0, xz: 0.0, yz: 0.0 }
