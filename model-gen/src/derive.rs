//! The derive stage: a validated [`Robot`] → symbolic dynamics in an expression
//! [`Graph`], by the Rodrigues approach of docs/method.md §1.
//!
//! * Rotations by Rodrigues' formula, `A_{i-1,i} = I + xibar_i (sin q_i [e_i]x +
//!   (1 - cos q_i) [e_i]x^2)`, chained `A_i = A_{i-1} A_{i-1,i}`; current axes
//!   `E_i = A_{i-1} e_i`; positions `r_Oi`, `r_Ci` by chaining (docs/method.md §1).
//! * Quasi-base vectors `T_a(i) = xibar_a E_a x R_a(i) + xi_a E_a`, `Omega_a(i) =
//!   xibar_a E_a`.
//! * Metric tensor `a_ab = sum_i m_i T_a(i).T_b(i) + Omega_a(i).(A_i J_i A_i^T)
//!   Omega_b(i)`, plus armature on the diagonal (docs/method.md §2). The rotational term is
//!   evaluated in link axes, `(A_i^T Omega_a).J_i (A_i^T Omega_b)`.
//! * Christoffel symbols of the first kind `Gamma_ab,c = 1/2 (d a_bc/dq_a +
//!   d a_ca/dq_b - d a_ab/dq_c)` by symbolic differentiation of `a(q)`, built for
//!   `a <= b` only (`Gamma_ab,c = Gamma_ba,c`).
//! * Generalised gravity `Qg_c = sum_i m_i g.T_c(i)`; potential energy
//!   `V = -sum_i m_i g.r_Ci`; kinetic energy `0.5 qd^T a qd`.
//! * `K_c = sum_ab Gamma_ab,c qd_a qd_b` and the inverse dynamics
//!   `Qu = a qdd + K - Qg` are built from the same quasi-base vectors in their
//!   projected (Kane / Newton–Euler) form, `Qu_c = sum_i m_i T_c(i).(a_Ci - g) +
//!   Omega_c(i).(J_i^w w_i' + w_i x J_i^w w_i) + armature_c qdd_c`, accumulated
//!   from the tip (`O(n)` instead of the `O(n^3)` Christoffel sum). The two forms
//!   are algebraically identical; the test suite checks them against each other.
//! * Forward dynamics: `LDL^T` factorisation of `a(q)` and two triangular solves,
//!   unrolled symbolically.
//! * Derivatives of the inverse dynamics `dQu/dq`, `dQu/dqd` by symbolic
//!   differentiation of the graph of `Qu` (docs/method.md §1.17, eq. (1.44);
//!   `crate::expr`'s `differentiate` module).
//!
//! Inertial parameters are graph variables (runtime inputs) except those that are
//! exactly zero in the robot file: those are structural zeros.

use crate::expr::{Graph, Id, Var};
use robot::model::{InertialParams, JointKind, Robot};

mod link_frames;
mod world_frame;

use link_frames::{composite_metric, link_frame_dynamics, link_frame_gravity, LinkFrames};
use world_frame::{projected_dynamics, quasi_base_metric, quasi_base_vectors, world_frame_gravity};

type V3 = [Id; 3];
type M3 = [[Id; 3]; 3];

/// Options of the derivation.
#[derive(Clone, Copy, Debug)]
pub struct DeriveOptions {
    /// Hash-consing and algebraic simplification (off: the literal derivation).
    pub simplify: bool,
    /// Evaluate `a(q)`, `K` and `Qu` in link frames (composite bodies and the
    /// link-frame recursion: far fewer operations) instead of the literal
    /// world-frame quasi-base-vector sums. Both are exact and agree.
    pub link_frames: bool,
}

impl Default for DeriveOptions {
    fn default() -> Self {
        DeriveOptions {
            simplify: true,
            link_frames: true,
        }
    }
}

impl DeriveOptions {
    /// The literal derivation of docs/method.md §1: world-frame quasi-base vectors, no
    /// simplification, no sharing. Tests interpret it as the reference.
    pub fn literal() -> Self {
        DeriveOptions {
            simplify: false,
            link_frames: false,
        }
    }
}

/// Pose of a link frame: `A_i` and `r_Oi`.
#[derive(Clone, Debug)]
pub struct PoseIds {
    /// `A_i`: the link's rotation matrix, row-major.
    pub rotation: M3,
    /// `r_Oi`: position of the joint point `O_i`.
    pub translation: V3,
}

/// The output nodes of every generated function.
#[derive(Clone, Debug)]
pub struct Outputs {
    /// `a(q)`, the metric tensor (docs/method.md §1.6, eq. (1.13)).
    pub mass_matrix: Vec<Vec<Id>>,
    /// `christoffel[a][b][c] = Gamma_ab,c`.
    pub christoffel: Vec<Vec<Vec<Id>>>,
    /// `K_c = sum_ab Gamma_ab,c qd_a qd_b` (docs/method.md §1.7, eq. (1.15)).
    pub coriolis_centrifugal: Vec<Id>,
    /// `Qg`, the generalised gravity force (docs/method.md §1.8, eq. (1.18)).
    pub gravity: Vec<Id>,
    /// `Qu = a qdd + K - Qg` (docs/method.md §1.9, eq. (1.20)).
    pub inverse_dynamics: Vec<Id>,
    /// `qdd = a^-1 (Qu - K + Qg)` (docs/method.md §1.13).
    pub forward_dynamics: Vec<Id>,
    /// `0.5 qd^T a qd`.
    pub kinetic_energy: Id,
    /// `V = -sum_i m_i g.r_Ci`.
    pub potential_energy: Id,
    /// Per link: `A_i` and `r_Oi` (docs/method.md §1.4).
    pub link_poses: Vec<PoseIds>,
    /// `inverse_dynamics_d_q[i][j] = ∂Qu_i/∂q_j` (docs/method.md §1.17, eq. (1.44)).
    pub inverse_dynamics_d_q: Vec<Vec<Id>>,
    /// `inverse_dynamics_d_qd[i][j] = ∂Qu_i/∂qd_j` (docs/method.md §1.17, eq. (1.44)).
    pub inverse_dynamics_d_qd: Vec<Vec<Id>>,
}

/// A robot's symbolic dynamics.
#[derive(Clone, Debug)]
pub struct Derivation {
    /// The expression graph holding every output.
    pub graph: Graph,
    /// The output nodes in that graph.
    pub outputs: Outputs,
    /// Number of joints.
    pub dof: usize,
    /// Parameters treated as structural zeros (zero in the robot file).
    pub structural_zeros: Vec<Var>,
}

/// Numeric values of every output, from the graph interpreter.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// `a(q)`.
    pub mass_matrix: Vec<Vec<f64>>,
    /// `christoffel[a][b][c] = Gamma_ab,c`.
    pub christoffel: Vec<Vec<Vec<f64>>>,
    /// `K(q, qd)`.
    pub coriolis_centrifugal: Vec<f64>,
    /// `Qg(q)`.
    pub gravity: Vec<f64>,
    /// `Qu` at `qdd`.
    pub inverse_dynamics: Vec<f64>,
    /// `qdd` at `tau`.
    pub forward_dynamics: Vec<f64>,
    /// Kinetic energy in J.
    pub kinetic_energy: f64,
    /// Potential energy in J.
    pub potential_energy: f64,
    /// Per link: rotation (row-major) and translation.
    pub link_poses: Vec<([[f64; 3]; 3], [f64; 3])>,
    /// `[i][j] = ∂Qu_i/∂q_j` at `qdd`.
    pub inverse_dynamics_d_q: Vec<Vec<f64>>,
    /// `[i][j] = ∂Qu_i/∂qd_j`.
    pub inverse_dynamics_d_qd: Vec<Vec<f64>>,
}

struct Builder<'r> {
    g: Graph,
    robot: &'r Robot,
    nominal: Vec<InertialParams>,
    structural_zeros: Vec<Var>,
}

impl<'r> Builder<'r> {
    fn new(robot: &'r Robot, simplify: bool) -> Self {
        Builder {
            g: Graph::new(simplify),
            robot,
            nominal: robot.nominal_params(),
            structural_zeros: Vec::new(),
        }
    }

    /// The symbolic parameters of link `i`: variables, or structural zeros.
    fn link_symbols(&mut self, i: usize) -> LinkSymbols {
        let p = self.nominal[i];
        let li = i as u16;
        let mass = self.param(Var::Mass(li), p.mass);
        let com = [0u8, 1, 2].map(|k| self.param(Var::Com(li, k), p.com[k as usize]));
        let j: Vec<Id> = (0u8..6)
            .map(|k| self.param(Var::Inertia(li, k), p.inertia[k as usize]))
            .collect();
        let inertia = [[j[0], j[3], j[4]], [j[3], j[1], j[5]], [j[4], j[5], j[2]]];
        let armature = self.param(Var::Armature(li), p.armature);
        LinkSymbols {
            mass,
            com,
            inertia,
            armature,
        }
    }
}

impl Builder<'_> {
    fn c(&mut self, x: f64) -> Id {
        self.g.constant(x)
    }

    fn v3c(&mut self, v: [f64; 3]) -> V3 {
        v.map(|x| self.g.constant(x))
    }

    /// A parameter variable, or the constant 0 when it is zero in the file.
    fn param(&mut self, var: Var, nominal: f64) -> Id {
        if nominal == 0.0 && self.g.simplifies() {
            if !self.structural_zeros.contains(&var) {
                self.structural_zeros.push(var);
            }
            return self.g.zero();
        }
        self.g.var(var)
    }

    fn add3(&mut self, a: V3, b: V3) -> V3 {
        [0, 1, 2].map(|k| self.g.add(a[k], b[k]))
    }

    fn sub3(&mut self, a: V3, b: V3) -> V3 {
        [0, 1, 2].map(|k| self.g.sub(a[k], b[k]))
    }

    fn scale3(&mut self, s: Id, a: V3) -> V3 {
        a.map(|x| self.g.mul(s, x))
    }

    fn dot(&mut self, a: V3, b: V3) -> Id {
        let x = self.g.mul(a[0], b[0]);
        let y = self.g.mul(a[1], b[1]);
        let z = self.g.mul(a[2], b[2]);
        let xy = self.g.add(x, y);
        self.g.add(xy, z)
    }

    fn cross(&mut self, a: V3, b: V3) -> V3 {
        let mut out = [a[0]; 3];
        for k in 0..3 {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let p = self.g.mul(a[i], b[j]);
            let q = self.g.mul(a[j], b[i]);
            out[k] = self.g.sub(p, q);
        }
        out
    }

    fn mat_vec(&mut self, m: &M3, v: V3) -> V3 {
        [0, 1, 2].map(|r| self.dot(m[r], v))
    }

    /// `m^T v`.
    fn mat_t_vec(&mut self, m: &M3, v: V3) -> V3 {
        [0, 1, 2].map(|col| {
            let column = [m[0][col], m[1][col], m[2][col]];
            self.dot(column, v)
        })
    }

    fn mat_mul(&mut self, a: &M3, b: &M3) -> M3 {
        let mut out = *a;
        for r in 0..3 {
            for col in 0..3 {
                let column = [b[0][col], b[1][col], b[2][col]];
                out[r][col] = self.dot(a[r], column);
            }
        }
        out
    }

    fn identity(&mut self) -> M3 {
        let (z, o) = (self.g.zero(), self.g.one());
        [[o, z, z], [z, o, z], [z, z, o]]
    }

    /// Rodrigues' formula `I + sin q [e]x + (1 - cos q) [e]x^2`, written as
    /// `cos q I + sin q [e]x + (1 - cos q) e e^T` for the unit axis `e`.
    fn rodrigues(&mut self, e: [f64; 3], q: Id) -> M3 {
        let s = self.g.sin(q);
        let c = self.g.cos(q);
        let one = self.g.one();
        let vers = self.g.sub(one, c);
        let skew = [[0.0, -e[2], e[1]], [e[2], 0.0, -e[0]], [-e[1], e[0], 0.0]];
        let mut out = self.identity();
        for r in 0..3 {
            for col in 0..3 {
                out[r][col] = if r == col {
                    // cos q + e_r^2 (1 - cos q) = e_r^2 + (1 - e_r^2) cos q
                    let e2 = self.c(e[r] * e[r]);
                    let k = self.c(1.0 - e[r] * e[r]);
                    let kc = self.g.mul(k, c);
                    self.g.add(e2, kc)
                } else {
                    let ks = self.c(skew[r][col]);
                    let sk = self.g.mul(ks, s);
                    let kv = self.c(e[r] * e[col]);
                    let ve = self.g.mul(kv, vers);
                    self.g.add(sk, ve)
                };
            }
        }
        out
    }
}

/// Per-link kinematic quantities at a symbolic `q`.
struct Kinematics {
    /// `A_i`.
    rotation: Vec<M3>,
    /// `E_i = A_{i-1} e_i`.
    axis: Vec<V3>,
    /// `r_Oi`.
    joint_point: Vec<V3>,
    /// `A_i rho_i` (centre of mass offset in inertial axes).
    com_offset: Vec<V3>,
    /// `r_Ci`.
    com: Vec<V3>,
}

/// Symbolic parameters of one link.
struct LinkSymbols {
    mass: Id,
    com: V3,
    /// Central inertia in link axes, symmetric.
    inertia: M3,
    armature: Id,
}

fn xi(kind: JointKind) -> bool {
    kind == JointKind::Prismatic
}

/// Runs the Rodrigues derivation (docs/method.md §1) of `robot`.
pub fn derive(robot: &Robot, options: &DeriveOptions) -> Derivation {
    let mut b = Builder::new(robot, options.simplify);
    let inputs = Inputs::new(&mut b);
    let kin = kinematics(&mut b, &inputs);
    let outputs = if options.link_frames {
        derive_in_link_frames(&mut b, &inputs, &kin)
    } else {
        derive_with_world_frame_sums(&mut b, &inputs, &kin)
    };
    Derivation {
        dof: robot.dof(),
        structural_zeros: b.structural_zeros,
        outputs,
        graph: b.g,
    }
}

/// The literal form of docs/method.md §1: `a(q)` and `Qg` as sums over the world-frame
/// quasi-base vectors, `K` and `Qu` by the world-frame projected form.
fn derive_with_world_frame_sums(b: &mut Builder<'_>, inputs: &Inputs, kin: &Kinematics) -> Outputs {
    let links = &inputs.links;
    let quasi = quasi_base_vectors(b, kin);
    let mass_matrix = quasi_base_metric(b, &quasi, links);
    let christoffel = christoffel_symbols(b, &mass_matrix, &inputs.q);
    let gravity_vec = b.v3c(b.robot.gravity);
    let gravity = world_frame_gravity(b, kin, links, gravity_vec);
    let potential_energy = potential_energy(b, kin, links, gravity_vec);
    let kinetic_energy = kinetic_energy(b, &mass_matrix, &inputs.qd);
    let coriolis_centrifugal = projected_dynamics(b, kin, links, &inputs.qd, None, false);
    let inverse = projected_dynamics(b, kin, links, &inputs.qd, Some(&inputs.qdd), true);
    let inverse_dynamics = with_armature(b, links, &inputs.qdd, inverse);
    // K - Qg
    let bias: Vec<Id> = coriolis_centrifugal
        .iter()
        .zip(&gravity)
        .map(|(&k, &qg)| b.g.sub(k, qg))
        .collect();
    let forward_dynamics = forward_dynamics(b, &mass_matrix, &inputs.tau, &bias);
    let (inverse_dynamics_d_q, inverse_dynamics_d_qd) =
        inverse_dynamics_jacobians(b, inputs, &inverse_dynamics);
    Outputs {
        mass_matrix,
        christoffel,
        coriolis_centrifugal,
        gravity,
        inverse_dynamics,
        forward_dynamics,
        kinetic_energy,
        potential_energy,
        link_poses: link_poses(kin),
        inverse_dynamics_d_q,
        inverse_dynamics_d_qd,
    }
}

/// The link-frame form: `a(q)` through composite bodies, `Qg`, `K`, `Qu` and
/// the forward-dynamics bias `K - Qg` by the link-frame recursion.
///
/// It also builds the world-frame quasi-base vectors and gravity sums, which it
/// does not use: the emitter names every temporary after its node's index in
/// the arena, and the potential energy shares the `m_i r_Ci` products with the
/// gravity sums, so without them the generated code is renumbered and
/// reordered (same values and operation counts, a different text).
fn derive_in_link_frames(b: &mut Builder<'_>, inputs: &Inputs, kin: &Kinematics) -> Outputs {
    let links = &inputs.links;
    let _unused_quasi_base = quasi_base_vectors(b, kin);
    let frames = LinkFrames::new(b, &inputs.q);
    let mass_matrix = composite_metric(b, &frames, links);
    let christoffel = christoffel_symbols(b, &mass_matrix, &inputs.q);
    let gravity_vec = b.v3c(b.robot.gravity);
    let _unused_world_frame_gravity = world_frame_gravity(b, kin, links, gravity_vec);
    let gravity = link_frame_gravity(b, &frames, links);
    let potential_energy = potential_energy(b, kin, links, gravity_vec);
    let kinetic_energy = kinetic_energy(b, &mass_matrix, &inputs.qd);
    let qd = &inputs.qd;
    let coriolis_centrifugal = link_frame_dynamics(b, &frames, links, qd, None, false);
    let inverse = link_frame_dynamics(b, &frames, links, qd, Some(&inputs.qdd), true);
    let inverse_dynamics = with_armature(b, links, &inputs.qdd, inverse);
    // K - Qg: one recursion with gravity and qdd = 0
    let bias = link_frame_dynamics(b, &frames, links, qd, None, true);
    let forward_dynamics = forward_dynamics(b, &mass_matrix, &inputs.tau, &bias);
    let (inverse_dynamics_d_q, inverse_dynamics_d_qd) =
        inverse_dynamics_jacobians(b, inputs, &inverse_dynamics);
    Outputs {
        mass_matrix,
        christoffel,
        coriolis_centrifugal,
        gravity,
        inverse_dynamics,
        forward_dynamics,
        kinetic_energy,
        potential_energy,
        link_poses: link_poses(kin),
        inverse_dynamics_d_q,
        inverse_dynamics_d_qd,
    }
}

/// `∂Qu/∂q` and `∂Qu/∂qd` (rows: the components of `Qu`) by symbolic
/// differentiation of the inverse dynamics (docs/method.md §1.17), built after every
/// other output so that they add nodes without renumbering the others.
fn inverse_dynamics_jacobians(
    b: &mut Builder<'_>,
    inputs: &Inputs,
    inverse_dynamics: &[Id],
) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    let d_q = b.g.jacobian(inverse_dynamics, &inputs.q, &[]);
    let d_qd = b.g.jacobian(inverse_dynamics, &inputs.qd, &[]);
    (d_q, d_qd)
}

/// The graph's inputs: the state and the symbolic parameters of every link.
struct Inputs {
    q: Vec<Id>,
    qd: Vec<Id>,
    qdd: Vec<Id>,
    tau: Vec<Id>,
    links: Vec<LinkSymbols>,
}

impl Inputs {
    fn new(b: &mut Builder<'_>) -> Self {
        let n = b.robot.dof();
        let vars = |b: &mut Builder<'_>, var: fn(u16) -> Var| -> Vec<Id> {
            (0..n).map(|i| b.g.var(var(i as u16))).collect()
        };
        let q = vars(b, Var::Q);
        let qd = vars(b, Var::Qd);
        let qdd = vars(b, Var::Qdd);
        let tau = vars(b, Var::Tau);
        let links = (0..n).map(|i| b.link_symbols(i)).collect();
        Inputs {
            q,
            qd,
            qdd,
            tau,
            links,
        }
    }
}

/// Rotations, current axes, joint points and centres of mass (docs/method.md §1,
/// Rotations).
fn kinematics(b: &mut Builder<'_>, inputs: &Inputs) -> Kinematics {
    let n = inputs.q.len();
    let mut kin = Kinematics {
        rotation: Vec::with_capacity(n),
        axis: Vec::with_capacity(n),
        joint_point: Vec::with_capacity(n),
        com_offset: Vec::with_capacity(n),
        com: Vec::with_capacity(n),
    };
    let mut prev_rotation = b.identity();
    let zero = b.g.zero();
    let mut prev_point = [zero; 3];
    for i in 0..n {
        let joint = &b.robot.links[i].joint;
        let axis = b.v3c(joint.axis);
        let world_axis = b.mat_vec(&prev_rotation, axis);
        let mut offset = b.v3c(joint.origin);
        let rotation = if xi(joint.kind) {
            let slide = b.scale3(inputs.q[i], axis);
            offset = b.add3(offset, slide);
            prev_rotation
        } else {
            let local = b.rodrigues(joint.axis, inputs.q[i]);
            b.mat_mul(&prev_rotation, &local)
        };
        let world_offset = b.mat_vec(&prev_rotation, offset);
        let point = b.add3(prev_point, world_offset);
        let com_offset = b.mat_vec(&rotation, inputs.links[i].com);
        let com = b.add3(point, com_offset);
        kin.rotation.push(rotation);
        kin.axis.push(world_axis);
        kin.joint_point.push(point);
        kin.com_offset.push(com_offset);
        kin.com.push(com);
        prev_rotation = rotation;
        prev_point = point;
    }
    kin
}

/// Christoffel symbols of the first kind, `christoffel[a][b][c] = Gamma_ab,c`,
/// by symbolic differentiation of `a(q)`.
fn christoffel_symbols(
    b: &mut Builder<'_>,
    mass_matrix: &[Vec<Id>],
    q: &[Id],
) -> Vec<Vec<Vec<Id>>> {
    let n = q.len();
    let zero = b.g.zero();
    // partial[k][a][b] = d a_ab / d q_k
    let flat: Vec<Id> = (0..n)
        .flat_map(|a| (a..n).map(move |c| (a, c)))
        .map(|(a, c)| mass_matrix[a][c])
        .collect();
    let mut partial = vec![vec![vec![zero; n]; n]; n];
    for k in 0..n {
        let ds = b.g.derivatives(&flat, q[k]);
        let mut it = ds.into_iter();
        for a in 0..n {
            for c in a..n {
                let d = it.next().unwrap_or(zero);
                partial[k][a][c] = d;
                partial[k][c][a] = d;
            }
        }
    }
    let half = b.c(0.5);
    let mut christoffel = vec![vec![vec![zero; n]; n]; n];
    for a in 0..n {
        for bb in a..n {
            for c in 0..n {
                let s1 = b.g.add(partial[a][bb][c], partial[bb][c][a]);
                let s2 = b.g.sub(s1, partial[c][a][bb]);
                let gamma = b.g.mul(half, s2);
                christoffel[a][bb][c] = gamma;
                christoffel[bb][a][c] = gamma;
            }
        }
    }
    christoffel
}

/// `V = -sum_i m_i g.r_Ci`.
fn potential_energy(
    b: &mut Builder<'_>,
    kin: &Kinematics,
    links: &[LinkSymbols],
    gravity_vec: V3,
) -> Id {
    let mut potential = b.g.zero();
    for (link, com) in links.iter().zip(&kin.com) {
        let d = b.dot(gravity_vec, *com);
        let md = b.g.mul(link.mass, d);
        potential = b.g.sub(potential, md);
    }
    potential
}

/// `0.5 qd^T a qd`.
fn kinetic_energy(b: &mut Builder<'_>, mass_matrix: &[Vec<Id>], qd: &[Id]) -> Id {
    let mut kinetic2 = b.g.zero();
    for a in 0..qd.len() {
        for c in 0..qd.len() {
            let p = b.g.mul(qd[a], qd[c]);
            let t = b.g.mul(mass_matrix[a][c], p);
            kinetic2 = b.g.add(kinetic2, t);
        }
    }
    let half = b.c(0.5);
    b.g.mul(half, kinetic2)
}

/// `Qu_c + armature_c qdd_c`.
fn with_armature(
    b: &mut Builder<'_>,
    links: &[LinkSymbols],
    qdd: &[Id],
    mut inverse_dynamics: Vec<Id>,
) -> Vec<Id> {
    for c in 0..links.len() {
        let arm = b.g.mul(links[c].armature, qdd[c]);
        inverse_dynamics[c] = b.g.add(inverse_dynamics[c], arm);
    }
    inverse_dynamics
}

/// `qdd` from `a qdd = tau - (K - Qg)` by `LDL^T`.
fn forward_dynamics(
    b: &mut Builder<'_>,
    mass_matrix: &[Vec<Id>],
    tau: &[Id],
    bias: &[Id],
) -> Vec<Id> {
    let rhs: Vec<Id> = tau.iter().zip(bias).map(|(&t, &k)| b.g.sub(t, k)).collect();
    ldl_solve(&mut b.g, mass_matrix, &rhs)
}

fn link_poses(kin: &Kinematics) -> Vec<PoseIds> {
    kin.rotation
        .iter()
        .zip(&kin.joint_point)
        .map(|(&rotation, &translation)| PoseIds {
            rotation,
            translation,
        })
        .collect()
}

/// Solves `a x = rhs` symbolically through `a = L D L^T` (unit lower `L`); calls
/// with the same `a` share its factorisation (hash-consing).
pub fn ldl_solve(g: &mut Graph, a: &[Vec<Id>], rhs: &[Id]) -> Vec<Id> {
    let n = rhs.len();
    let zero = g.zero();
    let one = g.one();
    let mut l = vec![vec![zero; n]; n];
    let mut d = vec![zero; n];
    let mut d_inv = vec![zero; n];
    for j in 0..n {
        let mut dj = a[j][j];
        for k in 0..j {
            let lk = g.mul(l[j][k], l[j][k]);
            let t = g.mul(lk, d[k]);
            dj = g.sub(dj, t);
        }
        d[j] = dj;
        d_inv[j] = g.div(one, dj);
        l[j][j] = one;
        for i in (j + 1)..n {
            let mut s = a[i][j];
            for k in 0..j {
                let lk = g.mul(l[i][k], l[j][k]);
                let t = g.mul(lk, d[k]);
                s = g.sub(s, t);
            }
            l[i][j] = g.mul(s, d_inv[j]);
        }
    }
    // L z = rhs
    let mut z = vec![zero; n];
    for i in 0..n {
        let mut s = rhs[i];
        for k in 0..i {
            let t = g.mul(l[i][k], z[k]);
            s = g.sub(s, t);
        }
        z[i] = s;
    }
    // D y = z, L^T x = y
    let mut x = vec![zero; n];
    for i in (0..n).rev() {
        let mut s = g.mul(z[i], d_inv[i]);
        for k in (i + 1)..n {
            let t = g.mul(l[k][i], x[k]);
            s = g.sub(s, t);
        }
        x[i] = s;
    }
    x
}

impl Derivation {
    /// Evaluates every output with the graph interpreter.
    ///
    /// `params` has one entry per link; structural zeros ignore their entries.
    /// `qd`, `qdd`, `tau` may be empty (treated as zeros).
    pub fn evaluate(
        &self,
        params: &[InertialParams],
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &[f64],
    ) -> Evaluation {
        let at = |v: &[f64], i: u16| v.get(i as usize).copied().unwrap_or(0.0);
        let values = self.graph.evaluate(|var| match var {
            Var::Q(i) => at(q, i),
            Var::Qd(i) => at(qd, i),
            Var::Qdd(i) => at(qdd, i),
            Var::Tau(i) => at(tau, i),
            Var::Mass(i) => params[i as usize].mass,
            Var::Com(i, k) => params[i as usize].com[k as usize],
            Var::Inertia(i, k) => params[i as usize].inertia[k as usize],
            Var::Armature(i) => params[i as usize].armature,
        });
        let v = |id: Id| values[id.index()];
        let rows = |m: &[Vec<Id>]| -> Vec<Vec<f64>> {
            m.iter()
                .map(|r| r.iter().map(|&x| v(x)).collect())
                .collect()
        };
        let o = &self.outputs;
        Evaluation {
            mass_matrix: o
                .mass_matrix
                .iter()
                .map(|r| r.iter().map(|&x| v(x)).collect())
                .collect(),
            christoffel: o
                .christoffel
                .iter()
                .map(|m| {
                    m.iter()
                        .map(|r| r.iter().map(|&x| v(x)).collect())
                        .collect()
                })
                .collect(),
            coriolis_centrifugal: o.coriolis_centrifugal.iter().map(|&x| v(x)).collect(),
            gravity: o.gravity.iter().map(|&x| v(x)).collect(),
            inverse_dynamics: o.inverse_dynamics.iter().map(|&x| v(x)).collect(),
            forward_dynamics: o.forward_dynamics.iter().map(|&x| v(x)).collect(),
            kinetic_energy: v(o.kinetic_energy),
            potential_energy: v(o.potential_energy),
            link_poses: o
                .link_poses
                .iter()
                .map(|p| (p.rotation.map(|r| r.map(v)), p.translation.map(v)))
                .collect(),
            inverse_dynamics_d_q: rows(&o.inverse_dynamics_d_q),
            inverse_dynamics_d_qd: rows(&o.inverse_dynamics_d_qd),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use robot::model::{Body, Joint, JointLimits, Link};
    use std::path::PathBuf;

    /// A 4-DOF chain mixing joint types, off-axis joints and full inertias.
    pub(crate) fn test_robot() -> Robot {
        let link = |name: &str, kind, axis: [f64; 3], origin, mass, com, inertia| Link {
            name: name.into(),
            joint: Joint {
                kind,
                axis: {
                    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
                    axis.map(|x| x / n)
                },
                origin,
                limits: JointLimits::default(),
            },
            armature: 0.3,
            body: Body { mass, com, inertia },
            shape: None,
        };
        Robot {
            name: "mixed".into(),
            source: PathBuf::from("mixed.yaml"),
            gravity: [0.3, -0.2, -9.81],
            links: vec![
                link(
                    "a",
                    JointKind::Revolute,
                    [0.0, 0.0, 1.0],
                    [0.0, 0.0, 0.1],
                    2.0,
                    [0.01, 0.02, 0.2],
                    [
                        [0.05, 0.001, 0.002],
                        [0.001, 0.04, 0.003],
                        [0.002, 0.003, 0.03],
                    ],
                ),
                link(
                    "b",
                    JointKind::Prismatic,
                    [0.2, 1.0, 0.1],
                    [0.1, 0.0, 0.3],
                    1.5,
                    [0.1, 0.0, 0.05],
                    [[0.02, 0.0, 0.001], [0.0, 0.03, 0.0], [0.001, 0.0, 0.025]],
                ),
                link(
                    "c",
                    JointKind::Revolute,
                    [1.0, 0.3, -0.2],
                    [0.0, 0.25, 0.0],
                    1.0,
                    [0.15, 0.01, -0.02],
                    [
                        [0.01, 0.002, 0.0],
                        [0.002, 0.012, 0.001],
                        [0.0, 0.001, 0.009],
                    ],
                ),
                link(
                    "d",
                    JointKind::Revolute,
                    [0.0, 1.0, 0.0],
                    [0.3, 0.0, 0.0],
                    0.5,
                    [0.1, 0.0, 0.0],
                    [[0.001, 0.0, 0.0], [0.0, 0.004, 0.0], [0.0, 0.0, 0.004]],
                ),
            ],
            snap_tolerance: robot::canonical::DEFAULT_SNAP_TOLERANCE,
        }
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn forms_agree_and_simplification_changes_nothing() {
        let robot = test_robot();
        for (opt_options, raw_options) in [
            (DeriveOptions::default(), DeriveOptions::literal()),
            (
                DeriveOptions {
                    simplify: true,
                    link_frames: false,
                },
                DeriveOptions::literal(),
            ),
            (
                DeriveOptions::default(),
                DeriveOptions {
                    simplify: false,
                    link_frames: true,
                },
            ),
        ] {
            check_forms(&robot, opt_options, raw_options);
        }
    }

    fn check_forms(robot: &Robot, opt_options: DeriveOptions, raw_options: DeriveOptions) {
        let opt = derive(robot, &opt_options);
        let raw = derive(robot, &raw_options);
        assert!(
            opt.graph.len() < raw.graph.len() / 2,
            "{} vs {}",
            opt.graph.len(),
            raw.graph.len()
        );
        let params = robot.nominal_params();
        let q = [0.3, 0.12, -0.7, 1.1];
        let qd = [0.5, -0.4, 0.9, -1.3];
        let qdd = [0.2, 0.6, -0.8, 0.4];
        let e = opt.evaluate(&params, &q, &qd, &qdd, &[]);
        let r = raw.evaluate(&params, &q, &qd, &qdd, &[]);
        let n = 4;
        for a in 0..n {
            assert!(close(e.gravity[a], r.gravity[a], 1e-12));
            assert!(close(
                e.coriolis_centrifugal[a],
                r.coriolis_centrifugal[a],
                1e-12
            ));
            for b in 0..n {
                assert!(close(e.mass_matrix[a][b], r.mass_matrix[a][b], 1e-12));
                for c in 0..n {
                    assert!(close(e.christoffel[a][b][c], r.christoffel[a][b][c], 1e-12));
                }
            }
        }
        // K from the projected form equals the Christoffel sum
        for c in 0..n {
            let mut k = 0.0;
            for a in 0..n {
                for b in 0..n {
                    k += e.christoffel[a][b][c] * qd[a] * qd[b];
                }
            }
            assert!(
                close(k, e.coriolis_centrifugal[c], 1e-12),
                "K_{c}: {k} vs {}",
                e.coriolis_centrifugal[c]
            );
        }
        // inverse dynamics = a qdd + K - Qg, and forward dynamics inverts it
        for c in 0..n {
            let mut id = e.coriolis_centrifugal[c] - e.gravity[c];
            for b in 0..n {
                id += e.mass_matrix[c][b] * qdd[b];
            }
            assert!(close(id, e.inverse_dynamics[c], 1e-12));
        }
        let f = opt.evaluate(&params, &q, &qd, &[], &e.inverse_dynamics);
        for c in 0..n {
            assert!(
                close(f.forward_dynamics[c], qdd[c], 1e-10),
                "{:?}",
                f.forward_dynamics
            );
        }
    }

    #[test]
    fn gravity_is_minus_gradient_of_potential() {
        let robot = test_robot();
        let d = derive(&robot, &DeriveOptions::default());
        let params = robot.nominal_params();
        let q = [0.3, 0.12, -0.7, 1.1];
        let e = d.evaluate(&params, &q, &[], &[], &[]);
        for k in 0..4 {
            let h = 1e-6;
            let mut qp = q;
            let mut qm = q;
            qp[k] += h;
            qm[k] -= h;
            let vp = d.evaluate(&params, &qp, &[], &[], &[]).potential_energy;
            let vm = d.evaluate(&params, &qm, &[], &[], &[]).potential_energy;
            assert!(close(-(vp - vm) / (2.0 * h), e.gravity[k], 1e-7));
        }
    }
}
