//! Dynamics of every robot described in `robots/*.yaml`, derived symbolically by
//! `model-gen` (Rodrigues approach, docs/method.md §1) when this crate is built.
//!
//! Each robot becomes a unit struct named after its `name:` in CamelCase
//! (`paper_arm` → [`PaperArm`], `planar_2link` → `Planar2link`, `puma560` →
//! `Puma560`) implementing [`RobotModel<N>`]; its kernels are straight-line,
//! allocation-free and generic over [`Scalar`]. Inertial parameters are runtime
//! inputs ([`Params`]), so the nominal model and a perturbed plant run the same
//! code. [`ROBOTS`] lists every robot (sorted by name); [`visit_robot`] dispatches a
//! generic computation to a robot chosen by name.
//!
//! To add a robot, put its YAML file in `robots/` (format: `robots/README.md`) and
//! run `cargo build`: a bad file fails the build with every problem listed (file,
//! line:column, field). The code is generated into `$OUT_DIR/robots.rs`, not into
//! git; `cargo run -p model-gen -- check FILE` validates a file and `-- emit FILE`
//! prints its code, both without building.
//!
//! ```
//! use generated::{PaperArm, RobotModel, RobotVisitor};
//!
//! let nominal = PaperArm::nominal_params();
//! let plant = nominal.with_mass_scale(&[1.15; 3]); // links 15 % heavier
//! let q = [0.1, -0.4, 0.7];
//! let a = PaperArm::mass_matrix(&plant, &q);
//! assert!((a[0][2] - a[2][0]).abs() < 1e-12);
//! // at rest the motors carry the weight: Qu = -Qg
//! let hold = PaperArm::inverse_dynamics(&plant, &q, &[0.0; 3], &[0.0; 3]);
//! let qg = PaperArm::gravity(&plant, &q);
//! assert!(hold.iter().zip(&qg).all(|(u, g)| (u + g).abs() < 1e-12));
//!
//! // the same computation for a robot chosen by name
//! struct Dof;
//! impl RobotVisitor for Dof {
//!     type Output = usize;
//!     fn visit<R: RobotModel<N>, const N: usize>(self) -> usize {
//!         R::DOF
//!     }
//! }
//! assert_eq!(generated::visit_robot("paper_arm", Dof), Some(3));
//! assert_eq!(generated::visit_robot("no_such_robot", Dof), None);
//! ```

#![warn(missing_docs)]

mod ldl;
mod registry;
mod scalar;

pub use registry::{info, Dyn, DynDerivatives, DynRobot, RobotInfo, RobotVisitor};
pub use scalar::Scalar;

/// Joint type of a generated robot (docs/method.md §1: `xi = 1` prismatic, `0` revolute).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// A rotation about the axis; `q_i` in rad.
    Revolute,
    /// A translation along the axis; `q_i` in m.
    Prismatic,
}

impl JointKind {
    /// The name used in robot files (`revolute`, `prismatic`).
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        }
    }

    /// The unit of the joint's position: `rad` for a revolute joint, `m` for a
    /// prismatic one.
    pub fn position_unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "rad",
            JointKind::Prismatic => "m",
        }
    }
}

/// Inertial parameters of one link, SI units: mass, centre of mass `rho_i` relative
/// to the joint point `O_i`, central inertia `[xx, yy, zz, xy, xz, yz]` (tensor
/// entries, `xy = J_xy = -∫ x y dm`, as in the robot file), both in the link's
/// axes, which are the inertial axes at the reference configuration `q = 0` (the
/// axes of the robot file), and armature (reflected rotor inertia added to `a_ii`).
///
/// Parameters that are exactly zero in the robot file are structural zeros of the
/// generated code: the kernels never read them, so setting them here has no effect.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkParams<S> {
    /// `m_i` in kg.
    pub mass: S,
    /// `rho_i`: centre of mass relative to the joint point `O_i`, in m.
    pub com: [S; 3],
    /// Central inertia `[xx, yy, zz, xy, xz, yz]` in kg m^2.
    pub inertia: [S; 6],
    /// Reflected rotor inertia in kg m^2 (kg for a prismatic joint), added to `a_ii`.
    pub armature: S,
}

/// The inertial parameters of a whole robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params<S, const N: usize> {
    /// One entry per link, base first.
    pub links: [LinkParams<S>; N],
}

impl<const N: usize> Params<f64, N> {
    /// Every link's mass and inertia scaled by `factors[i]` (same geometry, so the
    /// centre of mass is kept; armature is the motor's and is kept too, docs/method.md §2).
    pub fn with_mass_scale(&self, factors: &[f64; N]) -> Self {
        let mut out = *self;
        for (link, &f) in out.links.iter_mut().zip(factors) {
            link.mass *= f;
            for j in &mut link.inertia {
                *j *= f;
            }
        }
        out
    }

    /// The same parameters in every lane of a SIMD (or other) scalar type.
    pub fn splat<S: Scalar>(&self) -> Params<S, N> {
        Params {
            links: self.links.map(|l| LinkParams {
                mass: S::from_f64(l.mass),
                com: l.com.map(S::from_f64),
                inertia: l.inertia.map(S::from_f64),
                armature: S::from_f64(l.armature),
            }),
        }
    }
}

/// Pose of a link frame: orientation `A_i` (row-major) and position of the joint
/// point `O_i`, both in inertial axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<S> {
    /// `A_i`, row-major: link axes in inertial axes.
    pub rotation: [[S; 3]; 3],
    /// `r_Oi`: position of the joint point `O_i` in m.
    pub translation: [S; 3],
}

/// Sine and cosine of the joint angles, computed once by
/// [`RobotModel::joint_trig`] and shared by the kernels evaluated at the same
/// configuration: the controller's inverse dynamics and the plant's first RK4
/// stage both run at the sampled `q_j` (docs/method.md §3). Entries of prismatic joints, and
/// of angles those kernels do not use, are zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTrig<S, const N: usize> {
    /// `sin q_i`.
    pub sin: [S; N],
    /// `cos q_i`.
    pub cos: [S; N],
}

/// Operation counts of one generated kernel, as model-gen emitted it (docs/method.md
/// §1.14): what one call of the kernel computes, per lane. [`RobotModel::KERNEL_OPS`]
/// lists them per kernel, so that a benchmark can set a measured time against the
/// arithmetic done.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct KernelOps {
    /// Additions and subtractions.
    pub adds: usize,
    /// Multiplications.
    pub muls: usize,
    /// Divisions.
    pub divs: usize,
    /// Negations.
    pub negs: usize,
    /// Sine-cosine pairs computed (one `sin_cos` per joint angle used, or per
    /// other argument).
    pub trig: usize,
    /// Multiply-add pairs fused into one `mul_add` / `mul_sub` / `neg_mul_add`; each
    /// is also counted once in `adds` and once in `muls`.
    pub fused: usize,
}

impl KernelOps {
    /// Floating-point operations: additions, multiplications, divisions and negations
    /// (a fused multiply-add counts as two; the `trig` calls are not included).
    pub const fn flops(&self) -> usize {
        self.adds + self.muls + self.divs + self.negs
    }

    /// The counts of `calls` calls.
    pub const fn times(&self, calls: usize) -> KernelOps {
        KernelOps {
            adds: self.adds * calls,
            muls: self.muls * calls,
            divs: self.divs * calls,
            negs: self.negs * calls,
            trig: self.trig * calls,
            fused: self.fused * calls,
        }
    }
}

impl std::ops::Add for KernelOps {
    type Output = KernelOps;
    fn add(self, other: KernelOps) -> KernelOps {
        KernelOps {
            adds: self.adds + other.adds,
            muls: self.muls + other.muls,
            divs: self.divs + other.divs,
            negs: self.negs + other.negs,
            trig: self.trig + other.trig,
            fused: self.fused + other.fused,
        }
    }
}

/// The inverse dynamics `Qu = a(q) qdd + K(q, qd) − Qg(q)` and its partial
/// derivatives (docs/method.md §1.17, eq. (1.44)); a matrix entry `[i][j]` is the
/// derivative of `Qu_i` with respect to the `j`-th coordinate. The derivative with
/// respect to `qdd` is the mass matrix `a(q)` ([`RobotModel::mass_matrix`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InverseDynamicsDerivatives<S, const N: usize> {
    /// `Qu`, as [`RobotModel::inverse_dynamics`] gives it.
    pub torque: [S; N],
    /// `d_q[i][j] = ∂Qu_i/∂q_j`.
    pub d_q: [[S; N]; N],
    /// `d_qd[i][j] = ∂Qu_i/∂qd_j`.
    pub d_qd: [[S; N]; N],
}

/// The forward dynamics `qdd = a(q)⁻¹ (Qu − K(q, qd) + Qg(q))` and its partial
/// derivatives (docs/method.md §1.17, eqs. (1.45)–(1.46)); a matrix entry `[i][j]` is
/// the derivative of `qdd_i` with respect to the `j`-th coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForwardDynamicsDerivatives<S, const N: usize> {
    /// `qdd`, as [`RobotModel::forward_dynamics`] gives it.
    pub qdd: [S; N],
    /// `d_q[i][j] = ∂qdd_i/∂q_j = −(a⁻¹ ∂Qu/∂q)_ij` at `qdd`.
    pub d_q: [[S; N]; N],
    /// `d_qd[i][j] = ∂qdd_i/∂qd_j = −(a⁻¹ ∂Qu/∂qd)_ij` at `qdd`.
    pub d_qd: [[S; N]; N],
    /// `d_tau[i][j] = ∂qdd_i/∂tau_j = (a⁻¹)_ij`.
    pub d_tau: [[S; N]; N],
}

/// Geometric shape of a link, in the link frame at the reference configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LinkShape {
    /// Solid truncated cone from the joint point along `direction`.
    Frustum {
        /// Unit vector from the joint point towards the tip.
        direction: [f64; 3],
        /// Length in m.
        length: f64,
        /// Radius at the joint end in m.
        base_radius: f64,
        /// Radius at the far end in m.
        tip_radius: f64,
    },
    /// No shape given (explicit inertial parameters only).
    None,
}

/// Static description of a joint, for tools (registry, URDF export, limits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointInfo {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// `e_i`: unit vector of the rotation axis or sliding direction, reference axes.
    pub axis: [f64; 3],
    /// `rho_ii`: the joint point `O_i` relative to `O_{i-1}`, in m.
    pub origin: [f64; 3],
    /// Lower position limit in rad (m for prismatic), if given.
    pub lower: Option<f64>,
    /// Upper position limit in rad (m for prismatic), if given.
    pub upper: Option<f64>,
    /// Velocity limit in rad/s (m/s), if given.
    pub velocity: Option<f64>,
    /// Effort limit in N m (N), if given.
    pub effort: Option<f64>,
}

/// The generated dynamics of one robot with `N` joints.
///
/// Notation of docs/method.md §1: `a(q)` metric tensor (mass matrix), `Gamma_ab,c`
/// Christoffel symbols of the first kind, `K_c = sum_ab Gamma_ab,c qd_a qd_b`,
/// `Qg` generalised gravity force; the equations of motion are
/// `a(q) qdd + K(q, qd) - Qg(q) = Qu`.
pub trait RobotModel<const N: usize>: Copy + Default + Send + Sync + 'static {
    /// Registry name (the `name:` of the robot file).
    const NAME: &'static str;
    /// Number of joints (equals `N`).
    const DOF: usize = N;
    /// Path of the robot file relative to the workspace root.
    const SOURCE: &'static str;
    /// Text of the robot file.
    const YAML: &'static str;
    /// Gravitational acceleration in inertial axes, m/s².
    const GRAVITY: [f64; 3];
    /// Link names of the robot file, base first.
    const LINK_NAMES: [&'static str; N];
    /// Joint `i` moves link `i`.
    const JOINTS: [JointInfo; N];
    /// Shape of each link, for visualisation.
    const SHAPES: [LinkShape; N];
    /// The operation counts of every generated kernel, by the kernel's method name
    /// (`mass_matrix`, …, `joint_trig`), in emission order; model-gen's own
    /// statistics (`model-gen stats`) of the same code. Empty for a hand-written model.
    const KERNEL_OPS: &'static [(&'static str, KernelOps)] = &[];

    /// The operation counts of the kernel called `name` (a method name of this
    /// trait), if [`Self::KERNEL_OPS`] lists it.
    fn kernel_ops(name: &str) -> Option<KernelOps> {
        Self::KERNEL_OPS
            .iter()
            .find(|(kernel, _)| *kernel == name)
            .map(|(_, ops)| *ops)
    }

    /// The parameters written in the robot file.
    fn nominal_params() -> Params<f64, N>;

    /// `a(q)`, symmetric positive definite.
    fn mass_matrix<S: Scalar>(p: &Params<S, N>, q: &[S; N]) -> [[S; N]; N];
    /// `Gamma[a][b][c] = Gamma_ab,c` (symmetric in `a`, `b`).
    fn christoffel<S: Scalar>(p: &Params<S, N>, q: &[S; N]) -> [[[S; N]; N]; N];
    /// `K(q, qd)`.
    fn coriolis_centrifugal<S: Scalar>(p: &Params<S, N>, q: &[S; N], qd: &[S; N]) -> [S; N];
    /// `Qg(q)`.
    fn gravity<S: Scalar>(p: &Params<S, N>, q: &[S; N]) -> [S; N];
    /// `Qu = a(q) qdd + K(q, qd) - Qg(q)`.
    fn inverse_dynamics<S: Scalar>(
        p: &Params<S, N>,
        q: &[S; N],
        qd: &[S; N],
        qdd: &[S; N],
    ) -> [S; N];
    /// `qdd = a(q)^-1 (Qu - K(q, qd) + Qg(q))`, through an LDL^T factorisation.
    fn forward_dynamics<S: Scalar>(
        p: &Params<S, N>,
        q: &[S; N],
        qd: &[S; N],
        tau: &[S; N],
    ) -> [S; N];
    /// The sin/cos of `q` that [`Self::inverse_dynamics_with_trig`] and
    /// [`Self::forward_dynamics_with_trig`] read. (Generated robots compute only
    /// the revolute angles those kernels use; this default, for hand-written
    /// models, computes every entry.)
    #[inline]
    fn joint_trig<S: Scalar>(q: &[S; N]) -> JointTrig<S, N> {
        let (sin, cos) = S::sin_cos_array(*q);
        JointTrig { sin, cos }
    }
    /// [`Self::inverse_dynamics`] with `t = Self::joint_trig(q)` given: the same
    /// result, bit for bit. (The default ignores `t`.)
    #[inline]
    fn inverse_dynamics_with_trig<S: Scalar>(
        p: &Params<S, N>,
        t: &JointTrig<S, N>,
        q: &[S; N],
        qd: &[S; N],
        qdd: &[S; N],
    ) -> [S; N] {
        let _ = t;
        Self::inverse_dynamics(p, q, qd, qdd)
    }
    /// [`Self::forward_dynamics`] with `t = Self::joint_trig(q)` given: the same
    /// result, bit for bit. (The default ignores `t`.)
    #[inline]
    fn forward_dynamics_with_trig<S: Scalar>(
        p: &Params<S, N>,
        t: &JointTrig<S, N>,
        q: &[S; N],
        qd: &[S; N],
        tau: &[S; N],
    ) -> [S; N] {
        let _ = t;
        Self::forward_dynamics(p, q, qd, tau)
    }
    /// `0.5 qd^T a(q) qd`.
    fn kinetic_energy<S: Scalar>(p: &Params<S, N>, q: &[S; N], qd: &[S; N]) -> S;
    /// `V = -sum_i m_i g . r_Ci`.
    fn potential_energy<S: Scalar>(p: &Params<S, N>, q: &[S; N]) -> S;
    /// Pose of every link frame (forward kinematics).
    fn link_poses<S: Scalar>(q: &[S; N]) -> [Pose<S>; N];
    /// `Qu = a(q) qdd + K(q, qd) − Qg(q)` with `∂Qu/∂q` and `∂Qu/∂qd`, from the
    /// symbolic derivative of the inverse dynamics (docs/method.md §1.17, eq. (1.44));
    /// `∂Qu/∂qdd` is [`Self::mass_matrix`].
    fn inverse_dynamics_derivatives<S: Scalar>(
        p: &Params<S, N>,
        q: &[S; N],
        qd: &[S; N],
        qdd: &[S; N],
    ) -> InverseDynamicsDerivatives<S, N>;
    /// `qdd = a(q)⁻¹ (tau − K(q, qd) + Qg(q))` with `∂qdd/∂q`, `∂qdd/∂qd` and
    /// `∂qdd/∂tau` by implicit differentiation of `Qu(q, qd, qdd) = tau`
    /// (docs/method.md §1.17, eqs. (1.45)–(1.46)): `∂qdd/∂x = −a⁻¹ ∂Qu/∂x` at
    /// `qdd = FD(q, qd, tau)` and `∂qdd/∂tau = a⁻¹`, solved through the `LDLᵀ`
    /// factorisation of `a` (eq. (1.35)), never by differentiating the factorisation.
    #[inline]
    fn forward_dynamics_derivatives<S: Scalar>(
        p: &Params<S, N>,
        q: &[S; N],
        qd: &[S; N],
        tau: &[S; N],
    ) -> ForwardDynamicsDerivatives<S, N> {
        let t = Self::joint_trig(q);
        let qdd = Self::forward_dynamics_with_trig(p, &t, q, qd, tau);
        let id = Self::inverse_dynamics_derivatives(p, q, qd, &qdd);
        let ldl = ldl::Ldl::factor(&Self::mass_matrix(p, q));
        ForwardDynamicsDerivatives {
            qdd,
            d_q: ldl.solve_columns(&id.d_q, -S::one()),
            d_qd: ldl.solve_columns(&id.d_qd, -S::one()),
            d_tau: ldl.inverse(),
        }
    }
}

/// The generated code: one module per robot, the registry and the dispatcher.
#[allow(
    clippy::all,
    clippy::pedantic,
    unused_variables,
    unused_parens,
    non_snake_case,
    non_upper_case_globals
)]
#[rustfmt::skip]
mod robots {
    // the generated file starts with its own `use crate::{…}`
    include!(concat!(env!("OUT_DIR"), "/robots.rs"));
}
pub use robots::*;
