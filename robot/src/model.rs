//! Validated robot model: the output of the parse + validate stages and the input
//! of the derivation (docs/method.md §1).
//!
//! Everything here is expressed in the *reference configuration* (`q = 0`), in
//! inertial axes, SI units. A `Robot` is only ever built by validation, so every
//! value in it is finite, axes are unit vectors, masses are positive and inertia
//! tensors are symmetric positive definite and satisfy the triangle inequality.

use std::path::PathBuf;

/// Joint type: `xi_i = 1` for prismatic, `0` for revolute (docs/method.md §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// A rotation about the axis (`xi_i = 0`); `q_i` in rad.
    Revolute,
    /// A translation along the axis (`xi_i = 1`); `q_i` in m.
    Prismatic,
}

impl JointKind {
    /// The name used in robot files.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// Optional joint limits (position in rad or m, velocity, effort).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointLimits {
    /// Lower position limit in rad (m for prismatic).
    pub lower: Option<f64>,
    /// Upper position limit in rad (m for prismatic).
    pub upper: Option<f64>,
    /// Velocity limit in rad/s (m/s for prismatic), positive.
    pub velocity: Option<f64>,
    /// Effort limit in N m (N for prismatic), positive.
    pub effort: Option<f64>,
}

/// Joint `i`: connects link `i-1` to link `i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// `e_i`: unit vector of the rotation axis / sliding direction (normalised by validation).
    pub axis: [f64; 3],
    /// `rho_ii`: position of the joint point `O_i` relative to `O_{i-1}` (`O_0` = base origin).
    pub origin: [f64; 3],
    /// Position, velocity and effort limits (all optional).
    pub limits: JointLimits,
}

/// Inertial parameters of one link.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// `m_i` in kg.
    pub mass: f64,
    /// `rho_i`: centre of mass `C_i` relative to the joint point `O_i`.
    pub com: [f64; 3],
    /// `J_i`: central inertia tensor (about `C_i`, reference axes), symmetric.
    pub inertia: [[f64; 3]; 3],
}

/// Geometric shape of a link, kept for visualisation and URDF export.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Homogeneous solid truncated cone laid from the joint point along `direction`.
    Frustum {
        /// Unit vector from the joint point towards the tip.
        direction: [f64; 3],
        /// Length along `direction` in m.
        length: f64,
        /// Radius at the joint end in m.
        base_radius: f64,
        /// Radius at the far end in m.
        tip_radius: f64,
    },
}

#[derive(Clone, Debug, PartialEq)]
/// Link `i` of the chain with the joint `i` that moves it.
pub struct Link {
    /// The link's name (unique in the robot).
    pub name: String,
    /// The joint that moves this link relative to the previous one.
    pub joint: Joint,
    /// Reflected rotor inertia, added to `a_ii` (docs/method.md §2). Zero when absent.
    pub armature: f64,
    /// The link's inertial parameters (given, or computed from its shape).
    pub body: Body,
    /// The shape the body was computed from, if the file gave one.
    pub shape: Option<Shape>,
}

#[derive(Clone, Debug, PartialEq)]
/// A validated serial robot in its reference configuration (docs/method.md §1).
pub struct Robot {
    /// Registry name: a valid Rust identifier in snake_case.
    pub name: String,
    /// File the robot was read from (for `@generated` headers and messages).
    pub source: PathBuf,
    /// `g`, e.g. `(0, 0, -9.81)`.
    pub gravity: [f64; 3],
    /// Links in chain order, base first. Never empty.
    pub links: Vec<Link>,
    /// The relative tolerance its geometry was snapped to exact zeros with
    /// (docs/method.md §1.16): the file's `snap_tolerance`, by default
    /// [`crate::canonical::DEFAULT_SNAP_TOLERANCE`].
    pub snap_tolerance: f64,
}

impl Robot {
    /// Degrees of freedom: one per link.
    pub fn dof(&self) -> usize {
        self.links.len()
    }
}

/// Numeric inertial parameters of one link, in the order the generated code takes
/// them (`generated::LinkParams`): mass, centre of mass relative to `O_i`, central
/// inertia `[xx, yy, zz, xy, xz, yz]` in reference axes, armature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InertialParams {
    /// `m_i` in kg.
    pub mass: f64,
    /// `rho_i`: centre of mass relative to the joint point `O_i`, in m.
    pub com: [f64; 3],
    /// Central inertia `[xx, yy, zz, xy, xz, yz]` in kg m^2, reference axes.
    pub inertia: [f64; 6],
    /// Reflected rotor inertia in kg m^2 (kg for a prismatic joint).
    pub armature: f64,
}

impl Link {
    /// This link's parameters as written in the robot file.
    pub fn inertial_params(&self) -> InertialParams {
        let j = &self.body.inertia;
        InertialParams {
            mass: self.body.mass,
            com: self.body.com,
            inertia: [j[0][0], j[1][1], j[2][2], j[0][1], j[0][2], j[1][2]],
            armature: self.armature,
        }
    }
}

impl Robot {
    /// The nominal parameter set (the robot file's values), one entry per link.
    pub fn nominal_params(&self) -> Vec<InertialParams> {
        self.links.iter().map(Link::inertial_params).collect()
    }
}
