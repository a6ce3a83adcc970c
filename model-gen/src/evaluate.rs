//! A robot file's dynamics at one state, without building it: the derivation
//! (docs/method.md §1) evaluated by the expression graph's interpreter, as the JSON
//! that `rodilc dynamics` prints for a compiled robot (same keys, same shapes, same
//! sign conventions, docs/method.md §1.9).

use serde_json::{json, Value};

use crate::derive::{derive, ldl_solve, Derivation, DeriveOptions};
use crate::expr::{Graph, Id, Var};
use robot::model::{InertialParams, Robot};

/// The state to evaluate at: `q` (one value per joint), `qd` (zeros when empty), and
/// optionally `qdd` (then `inverse_dynamics` is reported) and `tau` (then
/// `forward_dynamics`); with `derivatives`, their partial derivatives too.
///
/// It is also the one declaration of the state flags `--q --qd --qdd --tau
/// --derivatives` of both `model-gen eval` and `rodilc dynamics` (flattened into
/// their arguments), so the two commands read a state alike.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct State {
    /// Joint positions, comma separated (e.g. `--q 0.1,-0.2,0.3`)
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    pub q: Vec<f64>,
    /// Joint velocities (default zero)
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub qd: Vec<f64>,
    /// Joint accelerations: also print the inverse dynamics `Qu`
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub qdd: Option<Vec<f64>>,
    /// Joint torques / forces: also print the forward dynamics `qdd`
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub tau: Option<Vec<f64>>,
    /// Also print the partial derivatives of the inverse dynamics (with `--qdd`) and
    /// of the forward dynamics (with `--tau`), `[i][j] = ∂out_i/∂x_j`
    #[arg(long)]
    pub derivatives: bool,
}

/// Why a state cannot be evaluated.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum StateError {
    #[error("{flag}: expected {dof} values (one per joint of robot `{robot}`), found {found}")]
    /// A vector has the wrong number of values.
    Length {
        /// The command-line flag, e.g. `--q`.
        flag: &'static str,
        /// The robot's number of joints.
        dof: usize,
        /// The number of values given.
        found: usize,
        /// The robot's name.
        robot: String,
    },
    #[error(
        "{flag}: {value} is not a finite number; give finite values, e.g. `{flag} 0.1,0.2,0.3`"
    )]
    /// A value is not a finite number.
    NotFinite {
        /// The command-line flag, e.g. `--q`.
        flag: &'static str,
        /// The value as given.
        value: String,
    },
    #[error("--derivatives: nothing to differentiate\nhelp: give `--qdd` for the derivatives of the inverse dynamics, `--tau` for those of the forward dynamics")]
    /// `--derivatives` without `--qdd` or `--tau`.
    NothingToDifferentiate,
}

impl State {
    /// The state with `qd` filled in, or what is wrong with it.
    fn checked(&self, robot: &Robot) -> Result<State, StateError> {
        let dof = robot.dof();
        let qd = if self.qd.is_empty() {
            vec![0.0; dof]
        } else {
            self.qd.clone()
        };
        let given = [
            ("--q", Some(&self.q)),
            ("--qd", Some(&qd)),
            ("--qdd", self.qdd.as_ref()),
            ("--tau", self.tau.as_ref()),
        ];
        for (flag, values) in given {
            let Some(values) = values else { continue };
            if let Some(bad) = values.iter().find(|x| !x.is_finite()) {
                return Err(StateError::NotFinite {
                    flag,
                    value: bad.to_string(),
                });
            }
            if values.len() != dof {
                return Err(StateError::Length {
                    flag,
                    dof,
                    found: values.len(),
                    robot: robot.name.clone(),
                });
            }
        }
        if self.derivatives && self.qdd.is_none() && self.tau.is_none() {
            return Err(StateError::NothingToDifferentiate);
        }
        Ok(State { qd, ..self.clone() })
    }
}

/// The dynamics of `robot` at `state` with its nominal parameters, as the JSON object
/// `rodilc dynamics` prints: `robot`, `q`, `qd`, `mass_matrix`, `christoffel`
/// (`[a][b][c] = Γ_ab,c`), `coriolis_centrifugal`, `gravity` (the generalised gravity
/// force `Qg`), `kinetic_energy`, `potential_energy`, and `qdd` + `inverse_dynamics`,
/// `tau` + `forward_dynamics` when those are given; with `derivatives`,
/// `inverse_dynamics_d_q`, `inverse_dynamics_d_qd` (with `qdd`) and
/// `forward_dynamics_d_q`, `forward_dynamics_d_qd`, `forward_dynamics_d_tau` (with
/// `tau`), each `[i][j] = ∂out_i/∂x_j` (docs/method.md §1.17).
pub fn dynamics_json(robot: &Robot, state: &State) -> Result<Value, StateError> {
    let state = state.checked(robot)?;
    let derivation = derive(robot, &DeriveOptions::default());
    let params = robot.nominal_params();
    let qdd = state.qdd.clone().unwrap_or_default();
    let tau = state.tau.clone().unwrap_or_default();
    let e = derivation.evaluate(&params, &state.q, &state.qd, &qdd, &tau);
    let mut out = json!({
        "robot": robot.name,
        "q": state.q,
        "qd": state.qd,
        "mass_matrix": e.mass_matrix,
        "christoffel": e.christoffel,
        "coriolis_centrifugal": e.coriolis_centrifugal,
        "gravity": e.gravity,
        "kinetic_energy": e.kinetic_energy,
        "potential_energy": e.potential_energy,
    });
    if let Some(qdd) = &state.qdd {
        out["qdd"] = json!(qdd);
        out["inverse_dynamics"] = json!(e.inverse_dynamics);
        if state.derivatives {
            out["inverse_dynamics_d_q"] = json!(e.inverse_dynamics_d_q);
            out["inverse_dynamics_d_qd"] = json!(e.inverse_dynamics_d_qd);
        }
    }
    if let Some(tau) = &state.tau {
        out["tau"] = json!(tau);
        out["forward_dynamics"] = json!(e.forward_dynamics);
        if state.derivatives {
            let [d_q, d_qd, d_tau] =
                forward_dynamics_derivatives(&derivation, &params, &state, &e.forward_dynamics);
            out["forward_dynamics_d_q"] = json!(d_q);
            out["forward_dynamics_d_qd"] = json!(d_qd);
            out["forward_dynamics_d_tau"] = json!(d_tau);
        }
    }
    Ok(out)
}

/// `∂qdd/∂q`, `∂qdd/∂qd`, `∂qdd/∂tau` by eqs. (1.45)–(1.46) of docs/method.md §1.17:
/// the symbolic `LDLᵀ` solve (1.35)–(1.36) with `a` applied to the columns of
/// `−∂Qu/∂q`, `−∂Qu/∂qd` and of the identity, evaluated at `qdd = FD(q, qd, tau)`.
fn forward_dynamics_derivatives(
    derivation: &Derivation,
    params: &[InertialParams],
    state: &State,
    qdd: &[f64],
) -> [Vec<Vec<f64>>; 3] {
    let mut g = derivation.graph.clone();
    let o = &derivation.outputs;
    let n = derivation.dof;
    let solved = |g: &mut Graph, column: &dyn Fn(&mut Graph, usize) -> Id| {
        let rhs: Vec<Id> = (0..n).map(|i| column(g, i)).collect();
        ldl_solve(g, &o.mass_matrix, &rhs)
    };
    let mut columns: Vec<[Vec<Id>; 3]> = Vec::with_capacity(n);
    for j in 0..n {
        let d_q = solved(&mut g, &|g, i| g.neg(o.inverse_dynamics_d_q[i][j]));
        let d_qd = solved(&mut g, &|g, i| g.neg(o.inverse_dynamics_d_qd[i][j]));
        let d_tau = solved(&mut g, &|g, i| g.constant(if i == j { 1.0 } else { 0.0 }));
        columns.push([d_q, d_qd, d_tau]);
    }
    let at = |v: &[f64], i: u16| v.get(usize::from(i)).copied().unwrap_or(0.0);
    let tau = state.tau.clone().unwrap_or_default();
    let values = g.evaluate(|var| match var {
        Var::Q(i) => at(&state.q, i),
        Var::Qd(i) => at(&state.qd, i),
        Var::Qdd(i) => at(qdd, i),
        Var::Tau(i) => at(&tau, i),
        Var::Mass(i) => params[usize::from(i)].mass,
        Var::Com(i, k) => params[usize::from(i)].com[usize::from(k)],
        Var::Inertia(i, k) => params[usize::from(i)].inertia[usize::from(k)],
        Var::Armature(i) => params[usize::from(i)].armature,
    });
    [0, 1, 2].map(|k| {
        (0..n)
            .map(|i| (0..n).map(|j| values[columns[j][k][i].index()]).collect())
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_arm() -> Robot {
        robot::load::load_robot_file(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/paper_arm.yaml"),
        )
        .unwrap()
    }

    #[test]
    fn bad_states_are_named_by_their_flag() {
        let robot = paper_arm();
        let state = |q: Vec<f64>, tau: Option<Vec<f64>>| State {
            q,
            tau,
            ..State::default()
        };
        assert_eq!(
            dynamics_json(&robot, &state(vec![0.0; 2], None))
                .unwrap_err()
                .to_string(),
            "--q: expected 3 values (one per joint of robot `paper_arm`), found 2"
        );
        assert_eq!(
            dynamics_json(&robot, &state(vec![0.0; 3], Some(vec![0.0, f64::NAN, 0.0])))
                .unwrap_err()
                .to_string(),
            "--tau: NaN is not a finite number; give finite values, e.g. `--tau 0.1,0.2,0.3`"
        );
    }

    #[test]
    fn at_rest_the_motors_carry_the_weight_and_free_fall_is_gravity() {
        // Qu(q, 0, 0) = -Qg, and with no torque a(q) qdd = Qg
        let robot = paper_arm();
        let state = State {
            q: vec![0.2, -0.5, 0.9],
            qdd: Some(vec![0.0; 3]),
            tau: Some(vec![0.0; 3]),
            ..State::default()
        };
        let out = dynamics_json(&robot, &state).unwrap();
        let v = |key: &str| -> Vec<f64> { serde_json::from_value(out[key].clone()).unwrap() };
        let a: Vec<Vec<f64>> = serde_json::from_value(out["mass_matrix"].clone()).unwrap();
        let (qg, qu, qdd) = (v("gravity"), v("inverse_dynamics"), v("forward_dynamics"));
        for i in 0..3 {
            assert!((qu[i] + qg[i]).abs() < 1e-12, "{qu:?} {qg:?}");
            let aq: f64 = (0..3).map(|j| a[i][j] * qdd[j]).sum();
            assert!((aq - qg[i]).abs() < 1e-12, "{aq} vs {}", qg[i]);
        }
        assert_eq!(v("qd"), [0.0; 3]);
    }
}
