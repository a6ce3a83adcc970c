# Planar 2-link arm moving in the x-y plane, gravity along -y: the textbook case with a
# closed-form model (e.g. Spong, Hutchinson & Vidyasagar, "Robot Modeling and Control",
# §7.4.1). At q = 0 both links lie along +x.
#
# Textbook parameters (link i: length l_i, mass m_i, centre of mass at l_ci from joint i
# along the link, moment of inertia I_i about the z axis through the centre of mass):
#   l1 = 1.0 m,  m1 = 1.0 kg, lc1 = 0.5 m, I1 = 0.0834 kg m^2
#   l2 = 0.8 m,  m2 = 0.8 kg, lc2 = 0.4 m, I2 = 0.0427 kg m^2
#   g = 9.81 m/s^2
# Then, with c2 = cos q2,
#   d11 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 c2) + I1 + I2
#   d12 = d21 = m2 (lc2^2 + l1 lc2 c2) + I2
#   d22 = m2 lc2^2 + I2
#   h = -m2 l1 lc2 sin q2
#   K1 = h (2 qd1 qd2 + qd2^2),  K2 = -h qd1^2          (Coriolis/centrifugal)
#   dV/dq1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2)
#   dV/dq2 = m2 lc2 g cos(q1 + q2)                       (Qg = -dV/dq)
# Only J_zz enters planar motion about z; J_xx and J_yy are those of slender rods of
# radius 0.02 m so that the tensors are physical.
name: planar_2link
gravity: [0.0, -9.81, 0.0]
links:
  - name: upper_arm
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body:
      mass: 1.0
      com: [0.5, 0.0, 0.0]           # lc1 along x
      inertia: { xx: 0.0002, yy: 0.0834, zz: 0.0834, xy: 0.0, xz: 0.0, yz: 0.0 }
  - name: forearm
    joint: { type: revolute, axis: [0, 0, 1], origin: [1.0, 0, 0] }   # l1 along x
    body:
      mass: 0.8
      com: [0.4, 0.0, 0.0]           # lc2 along x
      inertia: { xx: 0.00016, yy: 0.0427, zz: 0.0427, xy: 0.0, xz: 0.0, yz: 0.0 }
