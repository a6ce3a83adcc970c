//! Independent numeric reference dynamics (docs/method.md §1), in plain nalgebra.
//!
//! Nothing here shares code or formulation with model-gen's symbolic Rodrigues
//! derivation; only the model-gen *data types* are read as input. The algorithms
//! are the classical numeric ones:
//!
//! - forward kinematics by chaining nalgebra axis–angle rotations;
//! - **recursive Newton–Euler** (RNEA): an outward pass for the angular velocity and
//!   acceleration of every link and the acceleration of every joint point and centre
//!   of mass, then an inward pass summing forces and moments about the joint points;
//!   `K(q, qd)` and `Qg(q)` follow by calling it with zero `qdd` and zero gravity, or
//!   zero velocity and acceleration;
//! - **composite-rigid-body algorithm** (CRBA) for the mass matrix, with 6×6 spatial
//!   inertias expressed at the inertial origin (a different formulation from RNEA, so
//!   the two check each other);
//! - forward dynamics by a Cholesky solve of the CRBA matrix;
//! - kinetic energy from the link velocities, potential energy from the centres of mass;
//! - Christoffel symbols of the first kind two ways: by finite differences of the
//!   CRBA mass matrix (the defining formula), and exactly by polarisation of the RNEA
//!   velocity terms (`K_c = sum_ab Gamma_ab,c qd_a qd_b` determines the symmetric
//!   `Gamma_ab,c` uniquely).
//!
//! Conventions (docs/method.md §1): at `q = 0` every link frame is parallel to the inertial
//! frame and all data is in inertial axes; a revolute joint `i` turns link `i` about
//! `E_i = A_{i-1} e_i` through `O_i`; a prismatic joint slides `O_i` along `E_i`;
//! `r_{O_i} = r_{O_{i-1}} + A_{i-1} (rho_ii + xi_i q_i e_i)`, `r_{C_i} = r_{O_i} + A_i rho_i`;
//! equations of motion `a(q) qdd + K(q, qd) - Qg(q) = Qu`. Armature adds to `a_ii` and
//! `armature_i qdd_i` to `Qu_i` (docs/method.md §2).

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Rotation3, Unit, Vector3, Vector6};
use robot::model::{InertialParams, JointKind, Robot};

/// One joint's geometry, in the reference configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceJoint {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// `e_i`, unit.
    pub axis: Unit<Vector3<f64>>,
    /// `rho_ii`: `O_i` relative to `O_{i-1}`.
    pub origin: Vector3<f64>,
}

/// The geometry of an open chain; inertial parameters are passed per call.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceModel {
    /// The joints, base first.
    pub joints: Vec<ReferenceJoint>,
    /// `g` in m/s^2.
    pub gravity: Vector3<f64>,
}

/// Pose of link `i` at a configuration, in inertial axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkFrame {
    /// `A_i`.
    pub rotation: Matrix3<f64>,
    /// `r_{O_i}`.
    pub origin: Vector3<f64>,
    /// Current joint axis `E_i = A_{i-1} e_i`.
    pub joint_axis: Vector3<f64>,
}

/// Outward-pass kinematic state of one link.
#[derive(Clone, Copy, Debug)]
struct LinkMotion {
    angular_velocity: Vector3<f64>,
    angular_acceleration: Vector3<f64>,
    /// Acceleration of the joint point `O_i` (a point fixed in link `i`).
    origin_acceleration: Vector3<f64>,
}

/// Central inertia tensor from `[xx, yy, zz, xy, xz, yz]`.
pub fn inertia_matrix(p: &InertialParams) -> Matrix3<f64> {
    let [xx, yy, zz, xy, xz, yz] = p.inertia;
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

fn com(p: &InertialParams) -> Vector3<f64> {
    Vector3::from(p.com)
}

impl ReferenceModel {
    /// Reads the geometry of `robot` (axes are normalised again, defensively).
    pub fn new(robot: &Robot) -> Self {
        let joints = robot
            .links
            .iter()
            .map(|link| ReferenceJoint {
                kind: link.joint.kind,
                axis: Unit::new_normalize(Vector3::from(link.joint.axis)),
                origin: Vector3::from(link.joint.origin),
            })
            .collect();
        ReferenceModel {
            joints,
            gravity: Vector3::from(robot.gravity),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    fn check_lengths(&self, params: &[InertialParams], vectors: &[&[f64]]) {
        let n = self.dof();
        assert_eq!(
            params.len(),
            n,
            "reference: {} parameter sets for {n} links",
            params.len()
        );
        for v in vectors {
            assert_eq!(
                v.len(),
                n,
                "reference: vector of length {} for {n} joints",
                v.len()
            );
        }
    }

    /// Forward kinematics: `A_i`, `r_{O_i}` and `E_i` of every link.
    pub fn kinematics(&self, q: &[f64]) -> Vec<LinkFrame> {
        assert_eq!(q.len(), self.dof(), "reference: q has wrong length");
        let mut rotation = Matrix3::identity();
        let mut origin = Vector3::zeros();
        let mut frames = Vec::with_capacity(self.dof());
        for (joint, &qi) in self.joints.iter().zip(q) {
            let joint_axis = rotation * joint.axis.into_inner();
            let mut offset = joint.origin;
            match joint.kind {
                JointKind::Prismatic => offset += joint.axis.into_inner() * qi,
                JointKind::Revolute => {}
            }
            origin += rotation * offset;
            if joint.kind == JointKind::Revolute {
                rotation *= Rotation3::from_axis_angle(&joint.axis, qi).into_inner();
            }
            frames.push(LinkFrame {
                rotation,
                origin,
                joint_axis,
            });
        }
        frames
    }

    /// Centres of mass `r_{C_i}` in inertial coordinates.
    pub fn centres_of_mass(&self, params: &[InertialParams], q: &[f64]) -> Vec<Vector3<f64>> {
        self.check_lengths(params, &[q]);
        self.kinematics(q)
            .iter()
            .zip(params)
            .map(|(f, p)| f.origin + f.rotation * com(p))
            .collect()
    }

    /// Outward pass of RNEA: link angular velocity/acceleration and joint-point
    /// acceleration, in inertial axes.
    fn outward(&self, frames: &[LinkFrame], qd: &[f64], qdd: &[f64]) -> Vec<LinkMotion> {
        let mut w = Vector3::zeros();
        let mut dw = Vector3::zeros();
        let mut a_origin = Vector3::zeros();
        let mut previous_origin = Vector3::zeros();
        let mut out = Vec::with_capacity(frames.len());
        for (i, frame) in frames.iter().enumerate() {
            let d = frame.origin - previous_origin;
            let e = frame.joint_axis;
            // O_i is fixed in link i-1 apart from the prismatic sliding.
            a_origin += dw.cross(&d) + w.cross(&w.cross(&d));
            match self.joints[i].kind {
                JointKind::Prismatic => {
                    a_origin += e * qdd[i] + 2.0 * w.cross(&e) * qd[i];
                }
                JointKind::Revolute => {
                    // E_i is fixed in link i-1: dE/dt = w_{i-1} x E.
                    dw += e * qdd[i] + w.cross(&e) * qd[i];
                    w += e * qd[i];
                }
            }
            previous_origin = frame.origin;
            out.push(LinkMotion {
                angular_velocity: w,
                angular_acceleration: dw,
                origin_acceleration: a_origin,
            });
        }
        out
    }

    /// Recursive Newton–Euler with an explicit gravity vector: the joint forces that
    /// produce `qdd` at `(q, qd)` (armature included).
    pub fn rnea_with_gravity(
        &self,
        params: &[InertialParams],
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        gravity: &Vector3<f64>,
    ) -> DVector<f64> {
        self.check_lengths(params, &[q, qd, qdd]);
        let n = self.dof();
        let frames = self.kinematics(q);
        let motion = self.outward(&frames, qd, qdd);
        // Net force on link i (through C_i) and net moment about C_i.
        let mut force = Vec::with_capacity(n);
        let mut moment = Vec::with_capacity(n);
        let mut lever = Vec::with_capacity(n);
        for i in 0..n {
            let p = &params[i];
            let rot = frames[i].rotation;
            let c = rot * com(p);
            let inertia = rot * inertia_matrix(p) * rot.transpose();
            let m = &motion[i];
            let w = m.angular_velocity;
            let a_com =
                m.origin_acceleration + m.angular_acceleration.cross(&c) + w.cross(&w.cross(&c));
            force.push(p.mass * (a_com - gravity));
            moment.push(inertia * m.angular_acceleration + w.cross(&(inertia * w)));
            lever.push(c);
        }
        // Inward pass: f_i, n_i = force and moment (about O_i) that link i-1 exerts on link i.
        let mut tau = DVector::zeros(n);
        let mut f_child = Vector3::zeros();
        let mut n_child = Vector3::zeros(); // about O_{i+1}
        let mut child_origin = Vector3::zeros();
        for i in (0..n).rev() {
            let r_child = if i + 1 < n {
                child_origin - frames[i].origin
            } else {
                Vector3::zeros()
            };
            let f = force[i] + f_child;
            let nm = moment[i] + lever[i].cross(&force[i]) + n_child + r_child.cross(&f_child);
            let e = frames[i].joint_axis;
            tau[i] = match self.joints[i].kind {
                JointKind::Revolute => e.dot(&nm),
                JointKind::Prismatic => e.dot(&f),
            } + params[i].armature * qdd[i];
            f_child = f;
            n_child = nm;
            child_origin = frames[i].origin;
        }
        tau
    }

    /// `Qu = a(q) qdd + K(q, qd) - Qg(q)` by RNEA.
    pub fn inverse_dynamics(
        &self,
        params: &[InertialParams],
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> DVector<f64> {
        self.rnea_with_gravity(params, q, qd, qdd, &self.gravity)
    }

    /// `K(q, qd)`: RNEA with `qdd = 0` and no gravity.
    pub fn coriolis_centrifugal(
        &self,
        params: &[InertialParams],
        q: &[f64],
        qd: &[f64],
    ) -> DVector<f64> {
        let zero = vec![0.0; self.dof()];
        self.rnea_with_gravity(params, q, qd, &zero, &Vector3::zeros())
    }

    /// `Qg(q)`: minus RNEA at rest.
    pub fn gravity(&self, params: &[InertialParams], q: &[f64]) -> DVector<f64> {
        let zero = vec![0.0; self.dof()];
        -self.rnea_with_gravity(params, q, &zero, &zero, &self.gravity)
    }

    /// `a(q)` by the composite-rigid-body algorithm (armature on the diagonal).
    pub fn mass_matrix(&self, params: &[InertialParams], q: &[f64]) -> DMatrix<f64> {
        self.check_lengths(params, &[q]);
        let n = self.dof();
        let frames = self.kinematics(q);
        // Motion subspace of each joint as a spatial vector [omega; v_0] at the
        // inertial origin, and each link's spatial inertia there.
        let mut axes = Vec::with_capacity(n);
        let mut inertias = Vec::with_capacity(n);
        for (frame, p) in frames.iter().zip(params) {
            let e = frame.joint_axis;
            axes.push(match self.joints[axes.len()].kind {
                JointKind::Revolute => {
                    let v = frame.origin.cross(&e);
                    Vector6::new(e.x, e.y, e.z, v.x, v.y, v.z)
                }
                JointKind::Prismatic => Vector6::new(0.0, 0.0, 0.0, e.x, e.y, e.z),
            });
            let c = frame.origin + frame.rotation * com(p);
            let central = frame.rotation * inertia_matrix(p) * frame.rotation.transpose();
            inertias.push(spatial_inertia(p.mass, &c, &central));
        }
        // Composite inertias, tip to base.
        let mut composite = vec![Matrix6::zeros(); n];
        let mut acc = Matrix6::zeros();
        for i in (0..n).rev() {
            acc += inertias[i];
            composite[i] = acc;
        }
        let mut a = DMatrix::zeros(n, n);
        for i in 0..n {
            for j in 0..=i {
                // composite[i] holds links i..n, the ones that both joints i and j (j <= i) move.
                let v = axes[j].dot(&(composite[i] * axes[i]));
                a[(i, j)] = v;
                a[(j, i)] = v;
            }
            a[(i, i)] += params[i].armature;
        }
        a
    }

    /// `qdd = a(q)^-1 (Qu - K + Qg)` by a Cholesky solve; `None` if `a` is not positive definite.
    pub fn forward_dynamics(
        &self,
        params: &[InertialParams],
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Option<DVector<f64>> {
        self.check_lengths(params, &[q, qd, tau]);
        let zero = vec![0.0; self.dof()];
        let bias = self.inverse_dynamics(params, q, qd, &zero);
        let rhs = DVector::from_column_slice(tau) - bias;
        let chol = self.mass_matrix(params, q).cholesky()?;
        Some(chol.solve(&rhs))
    }

    /// Kinetic energy from the link velocities (not from `a(q)`), armature included.
    pub fn kinetic_energy(&self, params: &[InertialParams], q: &[f64], qd: &[f64]) -> f64 {
        self.check_lengths(params, &[q, qd]);
        let frames = self.kinematics(q);
        let mut w = Vector3::zeros();
        let mut v_origin = Vector3::zeros();
        let mut previous_origin = Vector3::zeros();
        let mut energy = 0.0;
        for (i, (frame, p)) in frames.iter().zip(params).enumerate() {
            let d = frame.origin - previous_origin;
            v_origin += w.cross(&d);
            match self.joints[i].kind {
                JointKind::Prismatic => v_origin += frame.joint_axis * qd[i],
                JointKind::Revolute => w += frame.joint_axis * qd[i],
            }
            let c = frame.rotation * com(p);
            let v_com = v_origin + w.cross(&c);
            let inertia = frame.rotation * inertia_matrix(p) * frame.rotation.transpose();
            energy += 0.5 * p.mass * v_com.norm_squared()
                + 0.5 * w.dot(&(inertia * w))
                + 0.5 * p.armature * qd[i] * qd[i];
            previous_origin = frame.origin;
        }
        energy
    }

    /// `V = -sum_i m_i g . r_{C_i}`.
    pub fn potential_energy(&self, params: &[InertialParams], q: &[f64]) -> f64 {
        self.centres_of_mass(params, q)
            .iter()
            .zip(params)
            .map(|(c, p)| -p.mass * self.gravity.dot(c))
            .sum()
    }

    /// `Gamma[a][b][c] = Gamma_ab,c`, exact: polarisation of the RNEA velocity terms.
    pub fn christoffel_polarized(
        &self,
        params: &[InertialParams],
        q: &[f64],
    ) -> Vec<Vec<Vec<f64>>> {
        let n = self.dof();
        let unit = |a: usize, b: usize| {
            let mut v = vec![0.0; n];
            v[a] += 1.0;
            v[b] += 1.0;
            v
        };
        let diagonal: Vec<DVector<f64>> = (0..n)
            .map(|a| {
                let mut v = vec![0.0; n];
                v[a] = 1.0;
                self.coriolis_centrifugal(params, q, &v)
            })
            .collect();
        let mut gamma = vec![vec![vec![0.0; n]; n]; n];
        for a in 0..n {
            gamma[a][a].copy_from_slice(diagonal[a].as_slice());
            for b in 0..a {
                let both = self.coriolis_centrifugal(params, q, &unit(a, b));
                for c in 0..n {
                    let v = 0.5 * (both[c] - diagonal[a][c] - diagonal[b][c]);
                    gamma[a][b][c] = v;
                    gamma[b][a][c] = v;
                }
            }
        }
        gamma
    }

    /// `d a / d q_k` by a fourth-order central difference of the CRBA matrix with step `h`.
    pub fn mass_matrix_derivative(
        &self,
        params: &[InertialParams],
        q: &[f64],
        k: usize,
        h: f64,
    ) -> DMatrix<f64> {
        let at = |s: f64| {
            let mut x = q.to_vec();
            x[k] += s;
            self.mass_matrix(params, &x)
        };
        (at(-2.0 * h) - at(2.0 * h) + 8.0 * (at(h) - at(-h))) / (12.0 * h)
    }

    /// `Gamma[a][b][c] = 1/2 (d a_bc/d q_a + d a_ca/d q_b - d a_ab/d q_c)` from finite
    /// differences of the CRBA matrix (fourth-order stencil, step `h`).
    pub fn christoffel_finite_difference(
        &self,
        params: &[InertialParams],
        q: &[f64],
        h: f64,
    ) -> Vec<Vec<Vec<f64>>> {
        let n = self.dof();
        let d: Vec<DMatrix<f64>> = (0..n)
            .map(|k| self.mass_matrix_derivative(params, q, k, h))
            .collect();
        let mut gamma = vec![vec![vec![0.0; n]; n]; n];
        for a in 0..n {
            for b in 0..n {
                for c in 0..n {
                    gamma[a][b][c] = 0.5 * (d[a][(b, c)] + d[b][(c, a)] - d[c][(a, b)]);
                }
            }
        }
        gamma
    }
}

/// Spatial inertia at the inertial origin of a body with mass `m`, centre of mass `c`
/// and central inertia `central`, for spatial velocities `[omega; v_0]`
/// (`v_0`: velocity of the body point at the origin).
pub fn spatial_inertia(m: f64, c: &Vector3<f64>, central: &Matrix3<f64>) -> Matrix6<f64> {
    let cx = c.cross_matrix();
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(central + m * cx * cx.transpose()));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(m * cx));
    out.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(m * cx.transpose()));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(m * Matrix3::identity()));
    out
}
