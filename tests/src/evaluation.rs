//! The dynamics of one robot at one state as one value, [`Evaluation`] (the type of
//! model-gen's interpreter, `Derivation::evaluate`), from each implementation the
//! tests compare: the interpreter itself, the compiled kernels
//! ([`compiled_evaluation`]) and the independent reference
//! ([`reference_evaluation`]); and one field-by-field comparison of two of them
//! ([`check_evaluations`]), with the tolerance and floors every such test uses.

use crate::compare::{central_differences, flatten, Checker, DIFFERENCE_TOLERANCE};
use crate::random::State;
use crate::ReferenceModel;
use generated::{Params, RobotModel};
use nalgebra::Vector3;
use robot::model::{InertialParams, Robot};

pub use model_gen::derive::Evaluation;

/// Relative tolerance of every comparison: both sides are exact formulas
/// in f64 and differ by round-off (~1e-14 measured), while a modelling error (a
/// wrong sign, axis, lever arm or missing term) is O(1e-2) or larger.
pub const TOLERANCE: f64 = 1e-9;

/// Characteristic sizes of one robot at one state: the floors are 1e-3 of them, so
/// they only matter where a quantity vanishes altogether.
pub struct Scales {
    /// The largest entry of `a(q)`.
    pub inertia: f64,
    /// `sum_i m_i (|g| + 1)`: a force scale.
    pub force: f64,
    /// `sum_i m_i |g| (|r_Ci| + 1)`: an energy scale.
    pub energy: f64,
    /// `|qd|^2`.
    pub qd2: f64,
}

/// The scales of `robot` with `params` at state `st`.
pub fn scales(
    robot: &Robot,
    reference: &ReferenceModel,
    params: &[InertialParams],
    st: &State,
) -> Scales {
    let g = Vector3::from(robot.gravity).norm();
    let com = reference.centres_of_mass(params, &st.q);
    Scales {
        inertia: reference.mass_matrix(params, &st.q).amax(),
        force: params.iter().map(|p| p.mass * (g + 1.0)).sum(),
        energy: params
            .iter()
            .zip(&com)
            .map(|(p, c)| p.mass * g * (c.norm() + 1.0))
            .sum(),
        qd2: st.qd.iter().map(|v| v * v).sum(),
    }
}

/// The reference's values (nalgebra CRBA / RNEA / Cholesky, link frames); the
/// derivatives of the inverse dynamics by central differences of its RNEA.
pub fn reference_evaluation(
    reference: &ReferenceModel,
    params: &[InertialParams],
    st: &State,
) -> Evaluation {
    let a = reference.mass_matrix(params, &st.q);
    let rows =
        |m: &nalgebra::Matrix3<f64>| std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
    let rnea = |q: &[f64], qd: &[f64]| {
        let qu = reference.inverse_dynamics(params, q, qd, &st.qdd);
        qu.as_slice().to_vec()
    };
    Evaluation {
        mass_matrix: a.row_iter().map(|r| r.iter().copied().collect()).collect(),
        christoffel: reference.christoffel_polarized(params, &st.q),
        coriolis_centrifugal: reference
            .coriolis_centrifugal(params, &st.q, &st.qd)
            .as_slice()
            .to_vec(),
        gravity: reference.gravity(params, &st.q).as_slice().to_vec(),
        inverse_dynamics: reference
            .inverse_dynamics(params, &st.q, &st.qd, &st.qdd)
            .as_slice()
            .to_vec(),
        forward_dynamics: reference
            .forward_dynamics(params, &st.q, &st.qd, &st.tau)
            .expect("reference a is positive definite")
            .as_slice()
            .to_vec(),
        kinetic_energy: reference.kinetic_energy(params, &st.q, &st.qd),
        potential_energy: reference.potential_energy(params, &st.q),
        link_poses: reference
            .kinematics(&st.q)
            .iter()
            .map(|f| (rows(&f.rotation), [f.origin.x, f.origin.y, f.origin.z]))
            .collect(),
        inverse_dynamics_d_q: central_differences(&st.q, |q| rnea(q, &st.qd)),
        inverse_dynamics_d_qd: central_differences(&st.qd, |qd| rnea(&st.q, qd)),
    }
}

/// The compiled kernels' values.
pub fn compiled_evaluation<R: RobotModel<N>, const N: usize>(
    p: &Params<f64, N>,
    st: &State,
) -> Evaluation {
    let arr = |v: &[f64]| -> [f64; N] { std::array::from_fn(|i| v[i]) };
    let (q, qd, qdd, tau) = (arr(&st.q), arr(&st.qd), arr(&st.qdd), arr(&st.tau));
    let d = R::inverse_dynamics_derivatives(p, &q, &qd, &qdd);
    Evaluation {
        mass_matrix: R::mass_matrix(p, &q).iter().map(|r| r.to_vec()).collect(),
        christoffel: R::christoffel(p, &q)
            .iter()
            .map(|m| m.iter().map(|r| r.to_vec()).collect())
            .collect(),
        coriolis_centrifugal: R::coriolis_centrifugal(p, &q, &qd).to_vec(),
        gravity: R::gravity(p, &q).to_vec(),
        inverse_dynamics: R::inverse_dynamics(p, &q, &qd, &qdd).to_vec(),
        forward_dynamics: R::forward_dynamics(p, &q, &qd, &tau).to_vec(),
        kinetic_energy: R::kinetic_energy(p, &q, &qd),
        potential_energy: R::potential_energy(p, &q),
        link_poses: R::link_poses(&q)
            .iter()
            .map(|pose| (pose.rotation, pose.translation))
            .collect(),
        inverse_dynamics_d_q: d.d_q.iter().map(|r| r.to_vec()).collect(),
        inverse_dynamics_d_qd: d.d_qd.iter().map(|r| r.to_vec()).collect(),
    }
}

fn gamma_flat(g: &[Vec<Vec<f64>>]) -> Vec<f64> {
    g.iter().flat_map(|m| flatten(m)).collect()
}

/// Compares every field of `got` with `want` (relative [`TOLERANCE`], floors from `sc`);
/// the derivatives of the inverse dynamics to [`DIFFERENCE_TOLERANCE`], since the
/// reference's are central differences.
pub fn check_evaluations(
    ch: &mut Checker,
    what: &str,
    ctx: &str,
    got: &Evaluation,
    want: &Evaluation,
    sc: &Scales,
) {
    let mut check = |quantity: &str, ctx: &str, x: &[f64], y: &[f64], floor: f64| {
        ch.check(&format!("{what} {quantity}"), ctx, x, y, TOLERANCE, floor);
    };
    let (x, y) = (got, want);
    check(
        "mass_matrix",
        ctx,
        &flatten(&x.mass_matrix),
        &flatten(&y.mass_matrix),
        0.0,
    );
    check(
        "christoffel",
        ctx,
        &gamma_flat(&x.christoffel),
        &gamma_flat(&y.christoffel),
        1e-3 * sc.inertia,
    );
    check(
        "coriolis_centrifugal",
        ctx,
        &x.coriolis_centrifugal,
        &y.coriolis_centrifugal,
        1e-3 * sc.inertia * sc.qd2,
    );
    check("gravity", ctx, &x.gravity, &y.gravity, 1e-3 * sc.force);
    check(
        "inverse_dynamics",
        ctx,
        &x.inverse_dynamics,
        &y.inverse_dynamics,
        1e-3 * sc.force,
    );
    check(
        "forward_dynamics",
        ctx,
        &x.forward_dynamics,
        &y.forward_dynamics,
        1e-3,
    );
    check(
        "kinetic_energy",
        ctx,
        &[x.kinetic_energy],
        &[y.kinetic_energy],
        0.0,
    );
    check(
        "potential_energy",
        ctx,
        &[x.potential_energy],
        &[y.potential_energy],
        1e-3 * sc.energy,
    );
    let count = |e: &Evaluation| [e.link_poses.len() as f64];
    check("link_poses count", ctx, &count(x), &count(y), 0.0);
    for (i, ((rx, tx), (ry, ty))) in x.link_poses.iter().zip(&y.link_poses).enumerate() {
        let link = format!("{ctx}, link {i}");
        check(
            "link_poses rotation",
            &link,
            &flatten(rx),
            &flatten(ry),
            1.0,
        );
        check("link_poses translation", &link, tx, ty, 1e-3);
    }
    for (quantity, x, y) in [
        (
            "dQu/dq",
            &got.inverse_dynamics_d_q,
            &want.inverse_dynamics_d_q,
        ),
        (
            "dQu/dqd",
            &got.inverse_dynamics_d_qd,
            &want.inverse_dynamics_d_qd,
        ),
    ] {
        ch.check(
            &format!("{what} {quantity}"),
            ctx,
            &flatten(x),
            &flatten(y),
            DIFFERENCE_TOLERANCE,
            1e-3 * sc.force,
        );
    }
}
