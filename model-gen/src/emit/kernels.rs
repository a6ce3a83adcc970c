//! The generated kernels of a robot as a table: one [`KernelSpec`] per function
//! (its name, arguments, the derivation output it returns, its `_with_trig`
//! twin), walked in emission order, followed by `joint_trig`.

use std::collections::BTreeSet;
use std::time::Instant;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::{
    angles_used, body, index, matrix, operand, split, trig_statement, vector, FunctionStats,
    OpCounts, Trig,
};
use crate::derive::Outputs;
use crate::expr::{Graph, Id};

/// An argument of a kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Arg {
    /// `p: &Params<S, N>`, the inertial parameters.
    Params,
    /// `t: &JointTrig<S, N>`, the sin/cos of `q` computed by `joint_trig`.
    JointTrig,
    Q,
    Qd,
    Qdd,
    Tau,
}

impl Arg {
    /// The parameter in a signature.
    fn parameter(self, n: &Literal) -> TokenStream {
        match self {
            Arg::Params => quote!(p: &Params<S, #n>),
            Arg::JointTrig => quote!(t: &JointTrig<S, #n>),
            Arg::Q => quote!(q: &[S; #n]),
            Arg::Qd => quote!(qd: &[S; #n]),
            Arg::Qdd => quote!(qdd: &[S; #n]),
            Arg::Tau => quote!(tau: &[S; #n]),
        }
    }

    /// The parameter's name, as a part of a split kernel is passed it.
    fn name(self) -> TokenStream {
        match self {
            Arg::Params => quote!(p),
            Arg::JointTrig => quote!(t),
            Arg::Q => quote!(q),
            Arg::Qd => quote!(qd),
            Arg::Qdd => quote!(qdd),
            Arg::Tau => quote!(tau),
        }
    }

    /// The value a kernel passes when it forwards its own arguments, the sin/cos
    /// of `q` coming from `joint_trig`.
    fn forwarded(self) -> TokenStream {
        match self {
            Arg::Params => quote!(p),
            Arg::JointTrig => quote!(&Self::joint_trig(q)),
            Arg::Q => quote!(q),
            Arg::Qd => quote!(qd),
            Arg::Qdd => quote!(qdd),
            Arg::Tau => quote!(tau),
        }
    }
}

/// The derivation output a kernel returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Output {
    MassMatrix,
    Christoffel,
    CoriolisCentrifugal,
    Gravity,
    InverseDynamics,
    ForwardDynamics,
    KineticEnergy,
    PotentialEnergy,
    LinkPoses,
    InverseDynamicsDerivatives,
}

impl Output {
    fn return_type(self, n: &Literal) -> TokenStream {
        match self {
            Output::MassMatrix => quote!([[S; #n]; #n]),
            Output::Christoffel => quote!([[[S; #n]; #n]; #n]),
            Output::CoriolisCentrifugal
            | Output::Gravity
            | Output::InverseDynamics
            | Output::ForwardDynamics => quote!([S; #n]),
            Output::KineticEnergy | Output::PotentialEnergy => quote!(S),
            Output::LinkPoses => quote!([Pose<S>; #n]),
            Output::InverseDynamicsDerivatives => quote!(InverseDynamicsDerivatives<S, #n>),
        }
    }

    /// The output's nodes, which the kernel's statements compute.
    fn roots(self, o: &Outputs) -> Vec<Id> {
        match self {
            Output::MassMatrix => o.mass_matrix.iter().flatten().copied().collect(),
            Output::Christoffel => o.christoffel.iter().flatten().flatten().copied().collect(),
            Output::CoriolisCentrifugal => o.coriolis_centrifugal.clone(),
            Output::Gravity => o.gravity.clone(),
            Output::InverseDynamics => o.inverse_dynamics.clone(),
            Output::ForwardDynamics => o.forward_dynamics.clone(),
            Output::KineticEnergy => vec![o.kinetic_energy],
            Output::PotentialEnergy => vec![o.potential_energy],
            Output::LinkPoses => o
                .link_poses
                .iter()
                .flat_map(|p| {
                    p.rotation
                        .iter()
                        .flatten()
                        .chain(p.translation.iter())
                        .copied()
                })
                .collect(),
            Output::InverseDynamicsDerivatives => {
                let jacobians = o
                    .inverse_dynamics_d_q
                    .iter()
                    .chain(&o.inverse_dynamics_d_qd);
                let entries = jacobians.flatten().copied();
                o.inverse_dynamics.iter().copied().chain(entries).collect()
            }
        }
    }

    /// The expression the kernel returns, after its statements.
    fn value(self, g: &Graph, o: &Outputs) -> TokenStream {
        match self {
            Output::MassMatrix => matrix(g, &o.mass_matrix),
            Output::Christoffel => {
                let planes = o.christoffel.iter().map(|m| matrix(g, m));
                quote!([#(#planes),*])
            }
            Output::CoriolisCentrifugal => vector(g, &o.coriolis_centrifugal),
            Output::Gravity => vector(g, &o.gravity),
            Output::InverseDynamics => vector(g, &o.inverse_dynamics),
            Output::ForwardDynamics => vector(g, &o.forward_dynamics),
            Output::KineticEnergy => operand(g, o.kinetic_energy),
            Output::PotentialEnergy => operand(g, o.potential_energy),
            Output::LinkPoses => {
                let poses = o.link_poses.iter().map(|p| {
                    let rows: Vec<Vec<Id>> = p.rotation.iter().map(|r| r.to_vec()).collect();
                    let r = matrix(g, &rows);
                    let t = vector(g, &p.translation);
                    quote!(Pose { rotation: #r, translation: #t })
                });
                quote!([#(#poses),*])
            }
            Output::InverseDynamicsDerivatives => {
                let torque = vector(g, &o.inverse_dynamics);
                let d_q = matrix(g, &o.inverse_dynamics_d_q);
                let d_qd = matrix(g, &o.inverse_dynamics_d_qd);
                quote!(InverseDynamicsDerivatives { torque: #torque, d_q: #d_q, d_qd: #d_qd })
            }
        }
    }
}

/// One generated function of `RobotModel`.
#[derive(Debug)]
struct KernelSpec {
    name: &'static str,
    doc: &'static str,
    args: &'static [Arg],
    output: Output,
    /// The `_with_trig` variant of this kernel (same output, the sin/cos of `q`
    /// from a `JointTrig` argument). When this kernel needs exactly the angles
    /// `joint_trig` computes, the twin after `joint_trig` is the same code bit
    /// for bit, so this kernel forwards to it instead of repeating the body.
    twin: Option<&'static KernelSpec>,
}

impl KernelSpec {
    /// Where the kernel gets the sin/cos of its joint angles.
    fn trig(&self) -> Trig {
        if self.args.contains(&Arg::JointTrig) {
            Trig::Given
        } else {
            Trig::Compute
        }
    }

    fn signature(&self, n: &Literal) -> TokenStream {
        let name = format_ident!("{}", self.name);
        let parameters = self.args.iter().map(|a| a.parameter(n));
        let return_type = self.output.return_type(n);
        quote!(fn #name<S: Scalar>(#(#parameters),*) -> #return_type)
    }

    /// `Self::name(..)` with the caller's arguments, the sin/cos from `joint_trig`.
    fn forwarding_call(&self) -> TokenStream {
        let name = format_ident!("{}", self.name);
        let args = self.args.iter().map(|a| a.forwarded());
        quote!(Self::#name(#(#args),*))
    }
}

// The controller's inverse dynamics and the plant's first RK4 stage run at the
// same q: these variants take the angles' sin/cos from `joint_trig`.
const INVERSE_DYNAMICS_WITH_TRIG: KernelSpec = KernelSpec {
    name: "inverse_dynamics_with_trig",
    doc: "[`Self::inverse_dynamics`] with the sin/cos of `q` from [`Self::joint_trig`].",
    args: &[Arg::Params, Arg::JointTrig, Arg::Q, Arg::Qd, Arg::Qdd],
    output: Output::InverseDynamics,
    twin: None,
};

const FORWARD_DYNAMICS_WITH_TRIG: KernelSpec = KernelSpec {
    name: "forward_dynamics_with_trig",
    doc: "[`Self::forward_dynamics`] with the sin/cos of `q` from [`Self::joint_trig`].",
    args: &[Arg::Params, Arg::JointTrig, Arg::Q, Arg::Qd, Arg::Tau],
    output: Output::ForwardDynamics,
    twin: None,
};

/// The kernels in emission order (`joint_trig` follows them).
const KERNELS: &[KernelSpec] = &[
    KernelSpec {
        name: "mass_matrix",
        doc: "Metric tensor `a(q)` (docs/method.md §1.6, eq. (1.13)).",
        args: &[Arg::Params, Arg::Q],
        output: Output::MassMatrix,
        twin: None,
    },
    KernelSpec {
        name: "christoffel",
        doc: "Christoffel symbols of the first kind, `[a][b][c] = Gamma_ab,c` (docs/method.md §1.7, eq. (1.14)).",
        args: &[Arg::Params, Arg::Q],
        output: Output::Christoffel,
        twin: None,
    },
    KernelSpec {
        name: "coriolis_centrifugal",
        doc: "`K_c = sum_ab Gamma_ab,c qd_a qd_b` (docs/method.md §1.7, eq. (1.15)).",
        args: &[Arg::Params, Arg::Q, Arg::Qd],
        output: Output::CoriolisCentrifugal,
        twin: None,
    },
    KernelSpec {
        name: "gravity",
        doc: "Generalised gravity force `Qg_c = sum_i m_i g.T_c(i)` (docs/method.md §1.8, eq. (1.18)).",
        args: &[Arg::Params, Arg::Q],
        output: Output::Gravity,
        twin: None,
    },
    KernelSpec {
        name: "inverse_dynamics",
        doc: "`Qu = a(q) qdd + K(q, qd) - Qg(q)` (docs/method.md §1.9, eq. (1.20)).",
        args: &[Arg::Params, Arg::Q, Arg::Qd, Arg::Qdd],
        output: Output::InverseDynamics,
        twin: Some(&INVERSE_DYNAMICS_WITH_TRIG),
    },
    KernelSpec {
        name: "forward_dynamics",
        doc: "`qdd = a(q)^-1 (Qu - K + Qg)` by `LDL^T` (docs/method.md §1.13).",
        args: &[Arg::Params, Arg::Q, Arg::Qd, Arg::Tau],
        output: Output::ForwardDynamics,
        twin: Some(&FORWARD_DYNAMICS_WITH_TRIG),
    },
    INVERSE_DYNAMICS_WITH_TRIG,
    FORWARD_DYNAMICS_WITH_TRIG,
    KernelSpec {
        name: "kinetic_energy",
        doc: "Kinetic energy `0.5 qd^T a(q) qd`.",
        args: &[Arg::Params, Arg::Q, Arg::Qd],
        output: Output::KineticEnergy,
        twin: None,
    },
    KernelSpec {
        name: "potential_energy",
        doc: "Potential energy `V = -sum_i m_i g.r_Ci`.",
        args: &[Arg::Params, Arg::Q],
        output: Output::PotentialEnergy,
        twin: None,
    },
    KernelSpec {
        name: "link_poses",
        doc: "Pose of every link frame: `A_i` and `r_Oi` (docs/method.md §1.4).",
        args: &[Arg::Q],
        output: Output::LinkPoses,
        twin: None,
    },
    KernelSpec {
        name: "inverse_dynamics_derivatives",
        doc: "`Qu` and its partial derivatives `d_q[i][j] = dQu_i/dq_j`, `d_qd[i][j] = dQu_i/dqd_j`, by symbolic differentiation (docs/method.md §1.17, eq. (1.44)).",
        args: &[Arg::Params, Arg::Q, Arg::Qd, Arg::Qdd],
        output: Output::InverseDynamicsDerivatives,
        twin: None,
    },
];

/// The items and statistics of every kernel, then of `joint_trig`.
pub(super) fn emit_kernels(
    g: &Graph,
    o: &Outputs,
    dof: usize,
) -> (Vec<TokenStream>, Vec<FunctionStats>) {
    let n = index(dof);
    let shared = joint_trig_angles(g, o);
    let (mut items, mut functions): (Vec<_>, Vec<_>) = KERNELS
        .iter()
        .map(|spec| emit_kernel(spec, g, o, &n, &shared))
        .unzip();
    let (item, stats) = emit_joint_trig(&shared, dof);
    items.push(item);
    functions.push(stats);
    (items, functions)
}

/// The angles whose sin/cos `joint_trig` computes: those the kernels taking a
/// `JointTrig` (the controller's inverse dynamics and the plant's forward
/// dynamics) use.
fn joint_trig_angles(g: &Graph, o: &Outputs) -> BTreeSet<u16> {
    KERNELS
        .iter()
        .filter(|spec| spec.trig() == Trig::Given)
        .flat_map(|spec| angles_used(g, &spec.output.roots(o)))
        .collect()
}

fn emit_kernel(
    spec: &KernelSpec,
    g: &Graph,
    o: &Outputs,
    n: &Literal,
    shared: &BTreeSet<u16>,
) -> (TokenStream, FunctionStats) {
    let start = Instant::now();
    let roots = spec.output.roots(o);
    let b = body(g, &roots, spec.trig());
    let forward_to = spec
        .twin
        .filter(|_| spec.trig() == Trig::Compute && angles_used(g, &roots) == *shared);
    let code = match forward_to {
        Some(twin) => twin.forwarding_call(),
        None => {
            let parameters: Vec<TokenStream> = spec.args.iter().map(|a| a.parameter(n)).collect();
            let arguments: Vec<TokenStream> = spec.args.iter().map(|a| a.name()).collect();
            let statements = split::statements(g, &b, &roots, &parameters, &arguments);
            let value = spec.output.value(g, o);
            quote!(#(#statements)* #value)
        }
    };
    let doc = spec.doc;
    let signature = spec.signature(n);
    let item = quote! {
        #[doc = #doc]
        #[inline]
        #signature {
            #code
        }
    };
    let stats = FunctionStats {
        name: spec.name,
        ops: b.ops,
        emit_time: start.elapsed(),
    };
    (item, stats)
}

/// `joint_trig`: the sin/cos of the `shared` angles, zero for the others.
fn emit_joint_trig(shared: &BTreeSet<u16>, dof: usize) -> (TokenStream, FunctionStats) {
    let start = Instant::now();
    let n = index(dof);
    let statement = trig_statement(shared, Trig::Compute);
    let entry = |prefix: &str| {
        let items = (0..dof).map(|j| {
            if shared.contains(&(j as u16)) {
                let x = format_ident!("{}{}", prefix, j);
                quote!(#x)
            } else {
                quote!(S::zero())
            }
        });
        quote!([#(#items),*])
    };
    let (sin, cos) = (entry("s"), entry("c"));
    let item = quote! {
        #[doc = "Sine and cosine of the angles [`Self::inverse_dynamics_with_trig`] and [`Self::forward_dynamics_with_trig`] use (zero for the others)."]
        #[inline]
        fn joint_trig<S: Scalar>(q: &[S; #n]) -> JointTrig<S, #n> {
            #statement
            JointTrig { sin: #sin, cos: #cos }
        }
    };
    let stats = FunctionStats {
        name: "joint_trig",
        ops: OpCounts {
            trig: shared.len(),
            ..OpCounts::default()
        },
        emit_time: start.elapsed(),
    };
    (item, stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_twin_takes_the_same_arguments_plus_the_joint_trig() {
        for spec in KERNELS {
            let Some(twin) = spec.twin else { continue };
            assert_eq!(spec.trig(), Trig::Compute, "{}", spec.name);
            assert_eq!(twin.trig(), Trig::Given, "{}", twin.name);
            assert_eq!(twin.output, spec.output, "{}", twin.name);
            let without_trig: Vec<Arg> = twin
                .args
                .iter()
                .copied()
                .filter(|&a| a != Arg::JointTrig)
                .collect();
            assert_eq!(without_trig, spec.args, "{}", twin.name);
            assert!(
                KERNELS.iter().any(|k| k.name == twin.name),
                "{} is emitted",
                twin.name
            );
        }
    }
}
