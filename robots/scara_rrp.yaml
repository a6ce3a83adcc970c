# SCARA-type RRP arm: two revolute joints about vertical axes, then a prismatic quill
# sliding downwards. Dimensions and masses are those of a typical 0.65 m-reach SCARA
# (inner arm 0.35 m, outer arm 0.30 m); the values are this project's choices.
# Reference configuration q = 0: both arms along +x, quill fully up.
name: scara_rrp
gravity: [0.0, 0.0, -9.81]
links:
  - name: inner_arm
    joint:
      type: revolute
      axis: [0, 0, 1]
      origin: [0, 0, 0]
      limits: { lower: -2.5, upper: 2.5, velocity: 6.0, effort: 120.0 }
    armature: 0.12                     # motor 6e-5 kg m^2 through a 1:45 harmonic drive
    body:
      mass: 6.0
      com: [0.16, 0.0, 0.03]
      # Cast housing above the arm's centre line: a product of inertia in the x-z plane.
      inertia: { xx: 0.012, yy: 0.075, zz: 0.078, xy: 0.0, xz: -0.004, yz: 0.0 }
  - name: outer_arm
    joint:
      type: revolute
      axis: [0, 0, 1]
      origin: [0.35, 0, 0]
      limits: { lower: -2.6, upper: 2.6, velocity: 7.0, effort: 60.0 }
    armature: 0.05
    body:
      mass: 3.5
      com: [0.14, 0.005, -0.01]
      inertia: { xx: 0.006, yy: 0.032, zz: 0.034, xy: 0.0008, xz: 0.0015, yz: -0.0002 }
  - name: quill
    joint:
      type: prismatic
      axis: [0, 0, -1]                 # q3 > 0 moves the quill down
      origin: [0.30, 0, 0]
      limits: { lower: 0.0, upper: 0.2, velocity: 1.0, effort: 200.0 }
    armature: 1.0                      # kg: rotor 1e-5 kg m^2 through a 20 mm-lead ball screw, (2 pi / 0.02)^2 x 1e-5
    # Steel spindle, a cylinder (tip radius = base radius) hanging down from the joint.
    frustum: { direction: [0, 0, -1], length: 0.25, base_radius: 0.012, tip_radius: 0.012, density: 7850.0 }
