//! Independent references for the URDF tests.
//!
//! [`Tree`] is a rigid multibody tree evaluated by recursive Newton–Euler over
//! 4x4 homogeneous transforms (nalgebra). It is built either straight from a
//! URDF's own frames ([`Tree::from_urdf`]: every link a body, every joint
//! origin `xyz`/`rpy` a transform, axes in joint frames, inertials in their own
//! rotated frames, nothing merged) or from a converted robot model
//! ([`Tree::from_robot`], docs/method.md §1: world-aligned frames at `q = 0`). Its
//! kinetic and potential energies are computed separately from link velocities
//! and positions, so the Newton–Euler results can be checked against energy.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Rotation3, Vector3};
use robot::model::{JointKind, Robot};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/urdf")
        .join(name)
}

#[derive(Clone, Copy, Debug)]
pub enum Motion {
    Fixed,
    /// Rotation about `axis` (unit, joint frame) by coordinate `dof`.
    Revolute {
        axis: Vector3<f64>,
        dof: usize,
    },
    /// Translation along `axis` (unit, joint frame) by coordinate `dof`.
    Prismatic {
        axis: Vector3<f64>,
        dof: usize,
    },
}

#[derive(Clone, Debug)]
pub struct TreeBody {
    pub name: String,
    /// Index of the parent body; `None` for a body attached to the fixed base.
    pub parent: Option<usize>,
    /// Joint frame relative to the parent body frame (or the base frame).
    pub origin: Matrix4<f64>,
    pub motion: Motion,
    pub mass: f64,
    /// Centre of mass in the body frame.
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, in body-frame axes.
    pub inertia: Matrix3<f64>,
}

#[derive(Clone, Debug)]
pub struct Tree {
    /// Parents before children.
    pub bodies: Vec<TreeBody>,
    pub dof: usize,
    pub armature: Vec<f64>,
    pub gravity: Vector3<f64>,
}

pub fn homogeneous(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(&rotation);
    t.fixed_view_mut::<3, 1>(0, 3).copy_from(&translation);
    t
}

fn rotation_of(t: &Matrix4<f64>) -> Matrix3<f64> {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

fn translation_of(t: &Matrix4<f64>) -> Vector3<f64> {
    t.fixed_view::<3, 1>(0, 3).into_owned()
}

fn transform_point(t: &Matrix4<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    rotation_of(t) * p + translation_of(t)
}

/// URDF `<origin xyz rpy>`: nalgebra's roll-pitch-yaw is `Rz(y) Ry(p) Rx(r)`, as URDF's.
pub fn urdf_origin(xyz: [f64; 3], rpy: [f64; 3]) -> Matrix4<f64> {
    let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    homogeneous(*r.matrix(), Vector3::from(xyz))
}

/// Per-body kinematic state in base coordinates.
struct State {
    pose: Matrix4<f64>,
    omega: Vector3<f64>,
    alpha: Vector3<f64>,
    /// Velocity and acceleration of the body frame's origin.
    velocity: Vector3<f64>,
    acceleration: Vector3<f64>,
    /// Joint axis in base coordinates (zero for fixed).
    axis: Vector3<f64>,
}

impl Tree {
    /// The whole subtree of the URDF below `base`, every link a body.
    /// `chain` lists the joints that are coordinates, in order; every other
    /// joint (fixed, or moving but off the chain) is held at zero.
    pub fn from_urdf(
        urdf: &urdf_rs::Robot,
        base: &str,
        chain: &[&str],
        armature: &[(&str, f64)],
    ) -> Tree {
        let mut bodies = Vec::new();
        let mut index: HashMap<String, usize> = HashMap::new();
        // Breadth first from the base, following joints whose parent is known.
        let mut frontier = vec![base.to_string()];
        while let Some(parent_link) = frontier.pop() {
            for joint in urdf.joints.iter().filter(|j| j.parent.link == parent_link) {
                let link = urdf
                    .links
                    .iter()
                    .find(|l| l.name == joint.child.link)
                    .expect("child link");
                let axis = Vector3::from(joint.axis.xyz.0).normalize();
                let motion = match (
                    chain.iter().position(|c| *c == joint.name),
                    &joint.joint_type,
                ) {
                    (Some(dof), urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous) => {
                        Motion::Revolute { axis, dof }
                    }
                    (Some(dof), urdf_rs::JointType::Prismatic) => Motion::Prismatic { axis, dof },
                    (Some(_), other) => panic!("chain joint {} is {other:?}", joint.name),
                    (None, _) => Motion::Fixed,
                };
                let inertial = &link.inertial;
                let i = &inertial.inertia;
                let local = Matrix3::new(
                    i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
                );
                let frame = urdf_origin(inertial.origin.xyz.0, inertial.origin.rpy.0);
                let r = rotation_of(&frame);
                bodies.push(TreeBody {
                    name: link.name.clone(),
                    parent: index.get(&parent_link).copied(),
                    origin: urdf_origin(joint.origin.xyz.0, joint.origin.rpy.0),
                    motion,
                    mass: inertial.mass.value,
                    com: translation_of(&frame),
                    inertia: r * local * r.transpose(),
                });
                index.insert(link.name.clone(), bodies.len() - 1);
                frontier.push(link.name.clone());
            }
        }
        let dof = chain.len();
        let mut arm = vec![0.0; dof];
        for (joint, value) in armature {
            arm[chain
                .iter()
                .position(|c| c == joint)
                .expect("armature joint on the chain")] += value;
        }
        Tree {
            bodies,
            dof,
            armature: arm,
            gravity: Vector3::new(0.0, 0.0, -9.81),
        }
    }

    /// A converted robot: body `i` hangs from body `i - 1`, its joint frame is
    /// the pure translation `rho_ii` (all frames are world-aligned at `q = 0`).
    pub fn from_robot(robot: &Robot) -> Tree {
        let bodies = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, link)| {
                let axis = Vector3::from(link.joint.axis);
                let j = link.body.inertia;
                TreeBody {
                    name: link.name.clone(),
                    parent: i.checked_sub(1),
                    origin: homogeneous(Matrix3::identity(), Vector3::from(link.joint.origin)),
                    motion: match link.joint.kind {
                        JointKind::Revolute => Motion::Revolute { axis, dof: i },
                        JointKind::Prismatic => Motion::Prismatic { axis, dof: i },
                    },
                    mass: link.body.mass,
                    com: Vector3::from(link.body.com),
                    inertia: Matrix3::from_fn(|r, c| j[r][c]),
                }
            })
            .collect();
        Tree {
            bodies,
            dof: robot.links.len(),
            armature: robot.links.iter().map(|l| l.armature).collect(),
            gravity: Vector3::from(robot.gravity),
        }
    }

    fn kinematics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        base_acceleration: Vector3<f64>,
    ) -> Vec<State> {
        let mut states: Vec<State> = Vec::with_capacity(self.bodies.len());
        for body in &self.bodies {
            let (parent_pose, omega, alpha, v, a) = match body.parent {
                Some(p) => {
                    let s = &states[p];
                    (s.pose, s.omega, s.alpha, s.velocity, s.acceleration)
                }
                None => (
                    Matrix4::identity(),
                    Vector3::zeros(),
                    Vector3::zeros(),
                    Vector3::zeros(),
                    base_acceleration,
                ),
            };
            let joint_frame = parent_pose * body.origin;
            let (motion, axis_local, rate, rate2) = match body.motion {
                Motion::Fixed => (Matrix4::identity(), Vector3::zeros(), 0.0, 0.0),
                Motion::Revolute { axis, dof } => (
                    homogeneous(*Rotation3::new(axis * q[dof]).matrix(), Vector3::zeros()),
                    axis,
                    qd[dof],
                    qdd[dof],
                ),
                Motion::Prismatic { axis, dof } => (
                    homogeneous(Matrix3::identity(), axis * q[dof]),
                    axis,
                    qd[dof],
                    qdd[dof],
                ),
            };
            let pose = joint_frame * motion;
            let axis = rotation_of(&joint_frame) * axis_local;
            let r = translation_of(&pose) - translation_of(&parent_pose);
            let mut state = State {
                pose,
                omega,
                alpha,
                velocity: v + omega.cross(&r),
                acceleration: a + alpha.cross(&r) + omega.cross(&omega.cross(&r)),
                axis,
            };
            match body.motion {
                Motion::Fixed => {}
                Motion::Revolute { .. } => {
                    state.omega = omega + axis * rate;
                    state.alpha = alpha + axis * rate2 + omega.cross(&(axis * rate));
                }
                Motion::Prismatic { .. } => {
                    state.velocity += axis * rate;
                    state.acceleration += axis * rate2 + 2.0 * omega.cross(&(axis * rate));
                }
            }
            states.push(state);
        }
        states
    }

    /// Centre of mass and inertia of body `i` in base coordinates.
    fn world_mass(&self, i: usize, pose: &Matrix4<f64>) -> (Vector3<f64>, Matrix3<f64>) {
        let r = rotation_of(pose);
        (
            transform_point(pose, &self.bodies[i].com),
            r * self.bodies[i].inertia * r.transpose(),
        )
    }

    /// Joint forces `a(q) qdd + K(q, qd) - Qg(q)` (+ armature), by Newton–Euler.
    pub fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        with_gravity: bool,
    ) -> DVector<f64> {
        let g = if with_gravity {
            self.gravity
        } else {
            Vector3::zeros()
        };
        let states = self.kinematics(q, qd, qdd, -g);
        let n = self.bodies.len();
        // Wrench of each subtree about its body frame origin, base coordinates.
        let mut force = vec![Vector3::zeros(); n];
        let mut moment = vec![Vector3::zeros(); n];
        for i in (0..n).rev() {
            let s = &states[i];
            let (com, inertia) = self.world_mass(i, &s.pose);
            let c = com - translation_of(&s.pose);
            let a_com = s.acceleration + s.alpha.cross(&c) + s.omega.cross(&s.omega.cross(&c));
            let f = self.bodies[i].mass * a_com;
            let m_com = inertia * s.alpha + s.omega.cross(&(inertia * s.omega));
            force[i] += f;
            moment[i] += m_com + c.cross(&f);
            if let Some(p) = self.bodies[i].parent {
                let d = translation_of(&s.pose) - translation_of(&states[p].pose);
                let (fi, mi) = (force[i], moment[i]);
                force[p] += fi;
                moment[p] += mi + d.cross(&fi);
            }
        }
        let mut tau = DVector::zeros(self.dof);
        for (i, body) in self.bodies.iter().enumerate() {
            match body.motion {
                Motion::Fixed => {}
                Motion::Revolute { dof, .. } => tau[dof] = states[i].axis.dot(&moment[i]),
                Motion::Prismatic { dof, .. } => tau[dof] = states[i].axis.dot(&force[i]),
            }
        }
        for k in 0..self.dof {
            tau[k] += self.armature[k] * qdd[k];
        }
        tau
    }

    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let zero = vec![0.0; self.dof];
        let bias = self.inverse_dynamics(q, &zero, &zero, false);
        let mut m = DMatrix::zeros(self.dof, self.dof);
        for k in 0..self.dof {
            let mut e = zero.clone();
            e[k] = 1.0;
            m.set_column(k, &(self.inverse_dynamics(q, &zero, &e, false) - &bias));
        }
        m
    }

    /// `K(q, qd)`: the velocity terms.
    pub fn coriolis_centrifugal(&self, q: &[f64], qd: &[f64]) -> DVector<f64> {
        self.inverse_dynamics(q, qd, &vec![0.0; self.dof], false)
    }

    /// `Qg(q)`, the generalised gravity force (`Qu = ... - Qg`).
    pub fn gravity_force(&self, q: &[f64]) -> DVector<f64> {
        let zero = vec![0.0; self.dof];
        -self.inverse_dynamics(q, &zero, &zero, true)
    }

    /// `0.5 sum (m v_C^2 + w . J w) + 0.5 sum armature qd^2`, from link velocities.
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let zero = vec![0.0; self.dof];
        let states = self.kinematics(q, qd, &zero, Vector3::zeros());
        let mut e = 0.0;
        for (i, s) in states.iter().enumerate() {
            let (com, inertia) = self.world_mass(i, &s.pose);
            let v_com = s.velocity + s.omega.cross(&(com - translation_of(&s.pose)));
            e += 0.5 * self.bodies[i].mass * v_com.norm_squared()
                + 0.5 * s.omega.dot(&(inertia * s.omega));
        }
        e + (0..self.dof)
            .map(|k| 0.5 * self.armature[k] * qd[k] * qd[k])
            .sum::<f64>()
    }

    /// `V = -sum m g . r_C`.
    pub fn potential_energy(&self, q: &[f64]) -> f64 {
        let zero = vec![0.0; self.dof];
        let states = self.kinematics(q, &zero, &zero, Vector3::zeros());
        states
            .iter()
            .enumerate()
            .map(|(i, s)| -self.bodies[i].mass * self.gravity.dot(&self.world_mass(i, &s.pose).0))
            .sum()
    }

    /// Centre of mass of every body in base coordinates (for merging checks).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}

/// `|a - b| <= tol * max(1, |b|)`, elementwise, with a message naming the worst entry.
pub fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let err = (x - y).abs();
        assert!(
            err <= tol * y.abs().max(1.0),
            "{what}[{i}]: {x} vs reference {y} (difference {err:e}, tolerance {tol:e})"
        );
    }
}

/// Largest `|a - b| / max(1, |b|)`.
pub fn max_relative_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
        .fold(0.0, f64::max)
}
