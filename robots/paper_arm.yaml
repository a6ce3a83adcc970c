# The paper's 3-DOF arm (docs/method.md §2): three revolute joints, links are homogeneous solid
# truncated cones (frustums) laid from each joint point. All vectors in inertial axes in
# the reference configuration q = 0 (docs/method.md §1); SI units.
#
# Armature 1.0 kg m^2 per joint: reflected rotor inertia (rotor inertia × gear ratio²),
# added to a_ii; see docs/method.md §2.4, why the armature. The same arm without armature is
# paper_arm_no_armature.yaml.
name: paper_arm
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    armature: 1.0
    # +z, 0.5 m, radius 0.05 -> 0.04 m, 4.0 kg
    frustum: { direction: [0, 0, 1], length: 0.5, base_radius: 0.05, tip_radius: 0.04, mass: 4.0 }
  - name: link2
    joint: { type: revolute, axis: [0, 1, 0], origin: [0, 0, 0.5] }
    armature: 1.0
    # +x, 0.4 m, radius 0.04 -> 0.03 m, 3.0 kg
    frustum: { direction: [1, 0, 0], length: 0.4, base_radius: 0.04, tip_radius: 0.03, mass: 3.0 }
  - name: link3
    joint: { type: revolute, axis: [0, 1, 0], origin: [0.4, 0, 0] }
    armature: 1.0
    # +x, 0.3 m, radius 0.03 -> 0.02 m, 2.0 kg
    frustum: { direction: [1, 0, 0], length: 0.3, base_radius: 0.03, tip_radius: 0.02, mass: 2.0 }
