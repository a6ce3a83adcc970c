# expect: 5 links[0].name: link name holds a control character
name: corpus_arm
gravity: [0.0, 0.0, -9.81]
links:
  - name: "link\n# injected"
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body:
      mass: 2.0
      com: [0.1, 0.0, 0.0]
      inertia: { xx: 0.1, yy: 0.1, zz: 0.1 }
