//! Seeded random robots, parameter sets and states for the cross-checks.
//!
//! Random robots mix the cases a generator must get right: revolute and prismatic
//! joints, axis-aligned and oblique axes (so structural zeros and dense
//! expressions both occur), zero and nonzero offsets, centres of mass and
//! products of inertia, armature present or not, gravity along `-z` or oblique.
//! Inertia tensors are built from a random mass distribution (principal second
//! moments `s_x, s_y, s_z > 0`, principal inertia `(s_y + s_z, s_x + s_z, s_x + s_y)`,
//! random rotation), so they are symmetric positive definite and satisfy the
//! triangle inequality, as validation requires.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use robot::model::{Body, InertialParams, Joint, JointKind, JointLimits, Link, Robot};
use std::path::PathBuf;

pub use rand::SeedableRng;

/// The RNG used by every test: `ChaCha8Rng::seed_from_u64(seed)`.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

fn uniform_vector(rng: &mut ChaCha8Rng, half_width: f64) -> Vector3<f64> {
    Vector3::from_fn(|_, _| rng.random_range(-half_width..half_width))
}

/// A unit vector: a signed coordinate axis with probability 0.4, else oblique.
pub fn random_axis(rng: &mut ChaCha8Rng) -> [f64; 3] {
    if rng.random_bool(0.4) {
        let mut e = [0.0; 3];
        e[rng.random_range(0..3)] = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        e
    } else {
        loop {
            let v = uniform_vector(rng, 1.0);
            let norm = v.norm();
            if norm > 0.2 && norm <= 1.0 {
                return (v / norm).into();
            }
        }
    }
}

/// A vector with each component zero with probability `p_zero`, else in `[-w, w)`.
fn sparse_vector(rng: &mut ChaCha8Rng, p_zero: f64, w: f64) -> [f64; 3] {
    std::array::from_fn(|_| {
        if rng.random_bool(p_zero) {
            0.0
        } else {
            rng.random_range(-w..w)
        }
    })
}

/// A random rotation (uniform enough for testing: axis–angle with a random axis).
fn random_rotation(rng: &mut ChaCha8Rng) -> Matrix3<f64> {
    let axis = Unit::new_normalize(Vector3::from(random_axis(rng)));
    Rotation3::from_axis_angle(&axis, rng.random_range(-3.1..3.1)).into_inner()
}

/// A physically valid central inertia tensor for a body of mass `mass`.
pub fn random_inertia(rng: &mut ChaCha8Rng, mass: f64) -> [[f64; 3]; 3] {
    let s: [f64; 3] = std::array::from_fn(|_| mass * rng.random_range(0.001..0.05));
    let principal = Matrix3::from_diagonal(&Vector3::new(s[1] + s[2], s[0] + s[2], s[0] + s[1]));
    let j = if rng.random_bool(0.3) {
        principal
    } else {
        let r = random_rotation(rng);
        let j = r * principal * r.transpose();
        0.5 * (j + j.transpose())
    };
    std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)]))
}

/// A random open chain with `dof` joints.
pub fn random_robot(rng: &mut ChaCha8Rng, dof: usize, name: &str) -> Robot {
    let gravity = if rng.random_bool(0.7) {
        [0.0, 0.0, -9.81]
    } else {
        let g = Vector3::from(random_axis(rng)) * 9.81;
        g.into()
    };
    let links = (0..dof)
        .map(|i| {
            let kind = if rng.random_bool(0.3) {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            let mass = rng.random_range(0.3..5.0);
            Link {
                name: format!("link{}", i + 1),
                joint: Joint {
                    kind,
                    axis: random_axis(rng),
                    origin: sparse_vector(rng, 0.4, 0.5),
                    limits: JointLimits::default(),
                },
                armature: if rng.random_bool(0.5) {
                    0.0
                } else {
                    rng.random_range(0.01..1.0)
                },
                body: Body {
                    mass,
                    com: sparse_vector(rng, 0.4, 0.3),
                    inertia: random_inertia(rng, mass),
                },
                shape: None,
            }
        })
        .collect();
    Robot {
        name: name.to_string(),
        source: PathBuf::from(format!("random/{name}.yaml")),
        gravity,
        links,
        snap_tolerance: robot::canonical::DEFAULT_SNAP_TOLERANCE,
    }
}

/// A state: `q` in `[-pi, pi)` for revolute and `[-0.5, 0.5)` m for prismatic joints,
/// `qd` in `[-2, 2)`, `qdd` and `tau` in `[-3, 3)`.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Joint positions.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qd: Vec<f64>,
    /// Joint accelerations.
    pub qdd: Vec<f64>,
    /// Joint efforts.
    pub tau: Vec<f64>,
}

/// A random state of a robot with joints `kinds` (ranges as in [`State`]).
pub fn random_state(rng: &mut ChaCha8Rng, kinds: &[JointKind]) -> State {
    let q = kinds
        .iter()
        .map(|k| match k {
            JointKind::Revolute => rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            JointKind::Prismatic => rng.random_range(-0.5..0.5),
        })
        .collect();
    let mut v = |w: f64| -> Vec<f64> { kinds.iter().map(|_| rng.random_range(-w..w)).collect() };
    State {
        q,
        qd: v(2.0),
        qdd: v(3.0),
        tau: v(3.0),
    }
}

/// Joint kinds of a robot.
pub fn joint_kinds(robot: &Robot) -> Vec<JointKind> {
    robot.links.iter().map(|l| l.joint.kind).collect()
}

/// A different but physically valid parameter set with the same structural zeros:
/// each link's mass and inertia scaled by a factor in `[0.8, 1.4)`, each nonzero
/// centre-of-mass component and nonzero armature scaled by a factor in `[0.7, 1.3)`.
/// Entries that are zero stay zero (generated code does not read them).
pub fn perturbed_params(rng: &mut ChaCha8Rng, nominal: &[InertialParams]) -> Vec<InertialParams> {
    nominal
        .iter()
        .map(|p| {
            let f = rng.random_range(0.8..1.4);
            let mut out = *p;
            out.mass *= f;
            for j in &mut out.inertia {
                *j *= f;
            }
            for c in &mut out.com {
                *c *= rng.random_range(0.7..1.3);
            }
            out.armature *= rng.random_range(0.7..1.3);
            out
        })
        .collect()
}

/// Every link's mass and inertia scaled by `factor` (docs/method.md §2's uncertain plant uses 1.15).
pub fn mass_scaled(nominal: &[InertialParams], factor: f64) -> Vec<InertialParams> {
    nominal
        .iter()
        .map(|p| {
            let mut out = *p;
            out.mass *= factor;
            for j in &mut out.inertia {
                *j *= factor;
            }
            out
        })
        .collect()
}
