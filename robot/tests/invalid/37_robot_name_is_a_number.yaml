# expect: 2 name: expected a name (a string), found the number `42`
name: 42
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body:
      mass: 2.0
      com: [0.1, 0.0, 0.0]
      inertia: { xx: 0.01, yy: 0.02, zz: 0.02, xy: 0.0, xz: 0.0, yz: 0.0 }
  - name: link2
    joint: { type: revolute, axis: [0, 1, 0], origin: [0.2, 0, 0] }
    frustum: { direction: [1, 0, 0], length: 0.4, base_radius: 0.04, tip_radius: 0.03, mass: 3.0 }
