# expect: 8 -: `!!int` value `1.5` is not a whole number
name: corpus_arm
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body:
      mass: !!int 1.5
      com: [0.1, 0.0, 0.0]
      inertia: { xx: 0.1, yy: 0.1, zz: 0.1 }
