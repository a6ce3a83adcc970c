# Four-joint SCARA (R R P R): the arm of scara_rrp.yaml with a tool-roll wrist at the
# foot of its quill, the classic SCARA layout. The wrist's flange and tool are this
# project's choices (0.8 kg, 40 mm below the wrist). Reference configuration q = 0:
# both arms along +x, quill fully up, tool unturned.
name: scara_rrpr
gravity: [0.0, 0.0, -9.81]
links:
  - name: inner_arm
    joint:
      type: revolute
      axis: [0, 0, 1]
      origin: [0, 0, 0]
      limits: { lower: -2.5, upper: 2.5, velocity: 6.0, effort: 120.0 }
    armature: 0.12
    body:
      mass: 6.0
      com: [0.16, 0.0, 0.03]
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
    armature: 1.0                      # kg, through a 20 mm-lead ball screw
    frustum: { direction: [0, 0, -1], length: 0.25, base_radius: 0.012, tip_radius: 0.012, density: 7850.0 }
  - name: tool
    joint:
      type: revolute
      axis: [0, 0, -1]                 # tool roll about the quill's axis
      origin: [0, 0, -0.25]            # at the foot of the quill
      limits: { lower: -3.0, upper: 3.0, velocity: 8.0, effort: 10.0 }
    armature: 0.01
    body:
      mass: 0.8
      com: [0.0, 0.0, -0.04]
      inertia: { xx: 0.0006, yy: 0.0006, zz: 0.0004, xy: 0.0, xz: 0.0, yz: 0.0 }
