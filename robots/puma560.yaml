# PUMA 560-like 6-DOF arm. Kinematic and inertial parameters are those of
# B. Armstrong, O. Khatib, J. Burdick, "The explicit dynamic model and inertial
# parameters of the PUMA 560 arm", IEEE ICRA 1986, as used in P. Corke's Robotics
# Toolbox (mdl_puma560.m, standard Denavit-Hartenberg):
#
#   link   d        a        alpha   m [kg]  r (COM, frame i) [m]        I diag (frame i) [kg m^2]   Jm [kg m^2]  G
#   1      0        0        +pi/2   0       (0, 0, 0)                   (0, 0.35, 0)                200e-6     -62.6111
#   2      0        0.4318   0       17.4    (-0.3638, 0.006, 0.2275)    (0.13, 0.524, 0.539)        200e-6     107.815
#   3      0.15005  0.0203   -pi/2   4.8     (-0.0203, -0.0141, 0.070)   (0.066, 0.086, 0.0125)      200e-6     -53.7063
#   4      0.4318   0        +pi/2   0.82    (0, 0.019, 0)               (1.8e-3, 1.3e-3, 1.8e-3)    33e-6      76.0364
#   5      0        0        -pi/2   0.34    (0, 0, 0)                   (0.3e-3, 0.4e-3, 0.3e-3)    33e-6      71.923
#   6      0        0        0       0.09    (0, 0, 0.032)               (0.15e-3, 0.15e-3, 0.04e-3) 33e-6      76.686
#   joint limits (deg): [-160 160], [-45 225], [-225 45], [-110 170], [-100 100], [-266 266]
#
# Conversion into the reference-configuration convention of docs/method.md §1 (every vector in
# inertial axes at q = 0 = theta_DH, joint i turning link i about e_i = z_{i-1} of DH):
# at q = 0 the DH frames have rotations R1 = R2 = Rx(pi/2), R3 = I, R4 = Rx(pi/2),
# R5 = R6 = I and origins o0 = o1 = (0,0,0), o2 = (0.4318,0,0),
# o3 = (0.4521,-0.15005,0), o4 = o5 = o6 = (0.4521,-0.15005,0.4318). So
#   joint axes e_i:     z0 = (0,0,1), z1 = z2 = (0,-1,0), z3 = (0,0,1), z4 = (0,-1,0), z5 = (0,0,1)
#   joint points O_i:   (0,0,0), (0,0,0), o2, o3, o4, o4  -> origins = O_i - O_{i-1}
#   COM rho_i:          o_i + R_i r_i - O_i
#   central inertia:    R_i diag(I) R_i^T  (Rx(pi/2) swaps the y and z moments)
#   armature:           Jm G^2 (rotor inertia reflected through the gearbox)
#
# Deviations, both forced by the format's physical checks:
# - link 1: the source gives m = 0 and only the moment about axis 1 (0.35). Its centre
#   of mass lies on axis 1, so its mass and its xx, yy moments never enter the dynamics;
#   placeholders m = 20 kg, xx = yy = 0.18 kg m^2 make the body physical.
# - link 3: the source moments (0.066, 0.086, 0.0125) break the triangle inequality
#   (0.066 + 0.0125 < 0.086), which no rigid body can; zz is raised to 0.0205.
name: puma560
gravity: [0.0, 0.0, -9.81]
links:
  - name: waist
    joint:
      type: revolute
      axis: [0, 0, 1]
      origin: [0, 0, 0]
      limits: { lower: -2.792527, upper: 2.792527 }
    armature: 0.78403                  # 200e-6 * 62.6111^2
    body:
      mass: 20.0
      com: [0.0, 0.0, 0.0]
      inertia: { xx: 0.18, yy: 0.18, zz: 0.35 }
  - name: shoulder
    joint:
      type: revolute
      axis: [0, -1, 0]
      origin: [0, 0, 0]
      limits: { lower: -0.785398, upper: 3.926991 }
    armature: 2.324815                 # 200e-6 * 107.815^2
    body:
      mass: 17.4
      com: [0.068, -0.2275, 0.006]     # (0.4318, 0, 0) + Rx(pi/2) (-0.3638, 0.006, 0.2275)
      inertia: { xx: 0.13, yy: 0.539, zz: 0.524 }
  - name: elbow
    joint:
      type: revolute
      axis: [0, -1, 0]
      origin: [0.4318, 0, 0]
      limits: { lower: -3.926991, upper: 0.785398 }
    armature: 0.576873                 # 200e-6 * 53.7063^2
    body:
      mass: 4.8
      com: [0.0, -0.16415, 0.070]      # (0.4521, -0.15005, 0) + (-0.0203, -0.0141, 0.070) - (0.4318, 0, 0)
      inertia: { xx: 0.066, yy: 0.086, zz: 0.0205 }
  - name: wrist_roll
    joint:
      type: revolute
      axis: [0, 0, 1]
      origin: [0.0203, -0.15005, 0]
      limits: { lower: -1.919862, upper: 2.96706 }
    armature: 0.190791                 # 33e-6 * 76.0364^2
    body:
      mass: 0.82
      com: [0.0, 0.0, 0.4508]          # (0, 0, 0.4318) + Rx(pi/2) (0, 0.019, 0)
      inertia: { xx: 1.8e-3, yy: 1.8e-3, zz: 1.3e-3 }
  - name: wrist_pitch
    joint:
      type: revolute
      axis: [0, -1, 0]
      origin: [0, 0, 0.4318]
      limits: { lower: -1.745329, upper: 1.745329 }
    armature: 0.170706                 # 33e-6 * 71.923^2
    body:
      mass: 0.34
      com: [0.0, 0.0, 0.0]
      inertia: { xx: 0.3e-3, yy: 0.4e-3, zz: 0.3e-3 }
  - name: flange
    joint:
      type: revolute
      axis: [0, 0, 1]
      origin: [0, 0, 0]
      limits: { lower: -4.642576, upper: 4.642576 }
    armature: 0.194065                 # 33e-6 * 76.686^2
    body:
      mass: 0.09
      com: [0.0, 0.0, 0.032]
      inertia: { xx: 0.15e-3, yy: 0.15e-3, zz: 0.04e-3 }
