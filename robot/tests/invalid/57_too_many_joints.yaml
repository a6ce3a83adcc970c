# expect: 5 links: robot has 21 joints, more than the 20 the generator supports
name: corpus_arm
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link2
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link3
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link4
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link5
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link6
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link7
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link8
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link9
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link10
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link11
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link12
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link13
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link14
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link15
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link16
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link17
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link18
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link19
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link20
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - name: link21
    joint: { type: revolute, axis: [0, 0, 1], origin: [0.1, 0, 0] }
    body: { mass: 1.0, com: [0.05, 0.0, 0.0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
