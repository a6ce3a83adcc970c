# The paper's 3-DOF arm (docs/method.md §2) without armature: the harder case, in which the 15 %
# mass error leaves a large uncompensated gravity acceleration on joints 2 and 3.
# Identical to paper_arm.yaml except for the name and the missing `armature` fields.
name: paper_arm_no_armature
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    frustum: { direction: [0, 0, 1], length: 0.5, base_radius: 0.05, tip_radius: 0.04, mass: 4.0 }
  - name: link2
    joint: { type: revolute, axis: [0, 1, 0], origin: [0, 0, 0.5] }
    frustum: { direction: [1, 0, 0], length: 0.4, base_radius: 0.04, tip_radius: 0.03, mass: 3.0 }
  - name: link3
    joint: { type: revolute, axis: [0, 1, 0], origin: [0.4, 0, 0] }
    frustum: { direction: [1, 0, 0], length: 0.3, base_radius: 0.03, tip_radius: 0.02, mass: 2.0 }
