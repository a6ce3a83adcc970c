//! Registry of the generated robots: a list with static metadata and an
//! `f64` dynamic-dispatch interface (for the CLI), plus a visitor that hands a
//! generic computation the robot's concrete type.
//!
//! The generated code provides `ROBOTS: &[RobotInfo]` and
//! `visit_robot(name, visitor)`.

use crate::{JointInfo, Params, RobotModel};
use std::marker::PhantomData;

/// A generic computation over any robot, run through `visit_robot`.
pub trait RobotVisitor {
    /// What the computation returns.
    type Output;
    /// Runs the computation for robot `R` with `N` joints.
    fn visit<R: RobotModel<N>, const N: usize>(self) -> Self::Output;
}

/// The robot's dynamics with its nominal parameters, on `f64` slices.
///
/// Slices must have length `dof()`; a wrong length is reported as an error.
pub trait DynRobot: Sync {
    /// Number of joints.
    fn dof(&self) -> usize;
    /// The mass matrix `a(q)`, row by row (docs/method.md §1.6).
    fn mass_matrix(&self, q: &[f64]) -> Result<Vec<Vec<f64>>, String>;
    /// `christoffel[a][b][c] = Gamma_ab,c`.
    fn christoffel(&self, q: &[f64]) -> Result<Vec<Vec<Vec<f64>>>, String>;
    /// `K(q, qd)`, the Coriolis and centrifugal terms (docs/method.md §1.7).
    fn coriolis_centrifugal(&self, q: &[f64], qd: &[f64]) -> Result<Vec<f64>, String>;
    /// `Qg(q)`, the generalised gravity force (docs/method.md §1.8).
    fn gravity(&self, q: &[f64]) -> Result<Vec<f64>, String>;
    /// `Qu = a(q) qdd + K(q, qd) - Qg(q)` (docs/method.md §1.9).
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<Vec<f64>, String>;
    /// `qdd = a(q)^-1 (tau - K + Qg)` (docs/method.md §1.13).
    fn forward_dynamics(&self, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<Vec<f64>, String>;
    /// Kinetic energy `0.5 qd^T a(q) qd` in J.
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> Result<f64, String>;
    /// Potential energy `V = -sum_i m_i g.r_Ci` in J.
    fn potential_energy(&self, q: &[f64]) -> Result<f64, String>;
    /// [`RobotModel::inverse_dynamics_derivatives`]: `value` is `Qu`, `d_tau` empty.
    fn inverse_dynamics_derivatives(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Result<DynDerivatives, String>;
    /// [`RobotModel::forward_dynamics_derivatives`]: `value` is `qdd`.
    fn forward_dynamics_derivatives(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Result<DynDerivatives, String>;
}

/// Derivatives of the inverse or forward dynamics on `f64` vectors, for
/// [`DynRobot`] (docs/method.md §1.17); matrix entry `[i][j]` is the derivative of
/// `value_i` with respect to the `j`-th coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct DynDerivatives {
    /// `Qu` (inverse dynamics) or `qdd` (forward dynamics).
    pub value: Vec<f64>,
    /// Derivatives with respect to `q`.
    pub d_q: Vec<Vec<f64>>,
    /// Derivatives with respect to `qd`.
    pub d_qd: Vec<Vec<f64>>,
    /// Derivatives with respect to `tau` (forward dynamics: `a⁻¹`); empty for the
    /// inverse dynamics.
    pub d_tau: Vec<Vec<f64>>,
}

fn rows<const N: usize>(m: &[[f64; N]; N]) -> Vec<Vec<f64>> {
    m.iter().map(|r| r.to_vec()).collect()
}

/// One registered robot.
#[derive(Clone, Copy)]
pub struct RobotInfo {
    /// Registry name (the `name:` of the robot file).
    pub name: &'static str,
    /// Number of joints.
    pub dof: usize,
    /// Path of the robot file relative to the workspace root.
    pub source: &'static str,
    /// Text of the robot file.
    pub yaml: &'static str,
    /// Link names in chain order.
    pub link_names: &'static [&'static str],
    /// Every joint, in chain order.
    pub joints: &'static [JointInfo],
    /// The dynamics with the nominal parameters, on `f64` slices.
    pub dynamics: &'static dyn DynRobot,
}

impl RobotInfo {
    /// The unit of each joint's position (`rad` or `m`), base to tip.
    pub fn position_units(&self) -> Vec<&'static str> {
        self.joints.iter().map(|j| j.kind.position_unit()).collect()
    }
}

impl std::fmt::Debug for RobotInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RobotInfo")
            .field("name", &self.name)
            .field("dof", &self.dof)
            .field("source", &self.source)
            .finish_non_exhaustive()
    }
}

/// Adapts a [`RobotModel`] to [`DynRobot`].
pub struct Dyn<R, const N: usize>(PhantomData<R>);

impl<R: RobotModel<N>, const N: usize> Dyn<R, N> {
    /// The adapter (a zero-sized value).
    pub const NEW: Self = Dyn(PhantomData);
}

fn array<const N: usize>(name: &str, v: &[f64]) -> Result<[f64; N], String> {
    v.try_into()
        .map_err(|_| format!("{name} has {} values, expected {N}", v.len()))
}

fn nominal<R: RobotModel<N>, const N: usize>() -> Params<f64, N> {
    R::nominal_params()
}

impl<R: RobotModel<N>, const N: usize> DynRobot for Dyn<R, N> {
    fn dof(&self) -> usize {
        N
    }
    fn mass_matrix(&self, q: &[f64]) -> Result<Vec<Vec<f64>>, String> {
        let q = array::<N>("q", q)?;
        Ok(R::mass_matrix(&nominal::<R, N>(), &q)
            .iter()
            .map(|r| r.to_vec())
            .collect())
    }
    fn christoffel(&self, q: &[f64]) -> Result<Vec<Vec<Vec<f64>>>, String> {
        let q = array::<N>("q", q)?;
        Ok(R::christoffel(&nominal::<R, N>(), &q)
            .iter()
            .map(|m| m.iter().map(|r| r.to_vec()).collect())
            .collect())
    }
    fn coriolis_centrifugal(&self, q: &[f64], qd: &[f64]) -> Result<Vec<f64>, String> {
        let (q, qd) = (array::<N>("q", q)?, array::<N>("qd", qd)?);
        Ok(R::coriolis_centrifugal(&nominal::<R, N>(), &q, &qd).to_vec())
    }
    fn gravity(&self, q: &[f64]) -> Result<Vec<f64>, String> {
        let q = array::<N>("q", q)?;
        Ok(R::gravity(&nominal::<R, N>(), &q).to_vec())
    }
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<Vec<f64>, String> {
        let (q, qd, qdd) = (
            array::<N>("q", q)?,
            array::<N>("qd", qd)?,
            array::<N>("qdd", qdd)?,
        );
        Ok(R::inverse_dynamics(&nominal::<R, N>(), &q, &qd, &qdd).to_vec())
    }
    fn forward_dynamics(&self, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<Vec<f64>, String> {
        let (q, qd, tau) = (
            array::<N>("q", q)?,
            array::<N>("qd", qd)?,
            array::<N>("tau", tau)?,
        );
        Ok(R::forward_dynamics(&nominal::<R, N>(), &q, &qd, &tau).to_vec())
    }
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> Result<f64, String> {
        let (q, qd) = (array::<N>("q", q)?, array::<N>("qd", qd)?);
        Ok(R::kinetic_energy(&nominal::<R, N>(), &q, &qd))
    }
    fn potential_energy(&self, q: &[f64]) -> Result<f64, String> {
        let q = array::<N>("q", q)?;
        Ok(R::potential_energy(&nominal::<R, N>(), &q))
    }
    fn inverse_dynamics_derivatives(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Result<DynDerivatives, String> {
        let (q, qd, qdd) = (
            array::<N>("q", q)?,
            array::<N>("qd", qd)?,
            array::<N>("qdd", qdd)?,
        );
        let d = R::inverse_dynamics_derivatives(&nominal::<R, N>(), &q, &qd, &qdd);
        Ok(DynDerivatives {
            value: d.torque.to_vec(),
            d_q: rows(&d.d_q),
            d_qd: rows(&d.d_qd),
            d_tau: Vec::new(),
        })
    }
    fn forward_dynamics_derivatives(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Result<DynDerivatives, String> {
        let (q, qd, tau) = (
            array::<N>("q", q)?,
            array::<N>("qd", qd)?,
            array::<N>("tau", tau)?,
        );
        let d = R::forward_dynamics_derivatives(&nominal::<R, N>(), &q, &qd, &tau);
        Ok(DynDerivatives {
            value: d.qdd.to_vec(),
            d_q: rows(&d.d_q),
            d_qd: rows(&d.d_qd),
            d_tau: rows(&d.d_tau),
        })
    }
}

/// Builds the registry entry of a robot type (used by the generated `ROBOTS`; not
/// meant to be called by hand).
#[doc(hidden)]
pub const fn info<R: RobotModel<N>, const N: usize>(
    link_names: &'static [&'static str],
    joints: &'static [JointInfo],
    dynamics: &'static dyn DynRobot,
) -> RobotInfo {
    RobotInfo {
        name: R::NAME,
        dof: N,
        source: R::SOURCE,
        yaml: R::YAML,
        link_names,
        joints,
        dynamics,
    }
}
