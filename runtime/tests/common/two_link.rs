//! Test double: a planar two-link arm (joints about `z`, gravity along `-y`)
//! with the textbook closed-form dynamics (Spong, Hutchinson & Vidyasagar,
//! "Robot Modeling and Control", §7.4), written independently of model-gen.
//!
//! Parameters: link `i` has mass `m_i = links[i].mass`, centre of mass at
//! distance `lc_i = links[i].com[0]` along the link, central inertia
//! `I_i = links[i].inertia[2]` about `z`, and armature `links[i].armature`.
//! Link 1 has the fixed length `LINK1_LENGTH`.

use generated::{
    InverseDynamicsDerivatives, JointInfo, JointKind, LinkParams, LinkShape, Params, Pose,
    RobotModel, Scalar,
};

pub const LINK1_LENGTH: f64 = 0.5;
const G: f64 = 9.81;

#[derive(Clone, Copy, Debug, Default)]
pub struct TwoLinkArm;

const JOINT: JointInfo = JointInfo {
    kind: JointKind::Revolute,
    axis: [0.0, 0.0, 1.0],
    origin: [0.0, 0.0, 0.0],
    lower: None,
    upper: None,
    velocity: None,
    effort: None,
};

struct Terms<S> {
    m: [[S; 2]; 2],
    /// `h = -m2 l1 lc2 sin q2`
    h: S,
    qg: [S; 2],
}

fn terms<S: Scalar>(p: &Params<S, 2>, q: &[S; 2]) -> Terms<S> {
    let l1 = S::from_f64(LINK1_LENGTH);
    let g = S::from_f64(G);
    let [a, b] = &p.links;
    let (s2, c2) = q[1].sin_cos();
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    let _ = (s1, s12);
    let (m1, lc1, i1) = (a.mass, a.com[0], a.inertia[2]);
    let (m2, lc2, i2) = (b.mass, b.com[0], b.inertia[2]);
    let two = S::from_f64(2.0);
    let m11 =
        m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + two * l1 * lc2 * c2) + i1 + i2 + a.armature;
    let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
    let m22 = m2 * lc2 * lc2 + i2 + b.armature;
    let h = -(m2 * l1 * lc2 * s2);
    // V = m1 g lc1 sin q1 + m2 g (l1 sin q1 + lc2 sin(q1 + q2)), Qg = -dV/dq
    let qg2 = -(m2 * lc2 * g * c12);
    let qg1 = -((m1 * lc1 + m2 * l1) * g * c1) + qg2;
    Terms {
        m: [[m11, m12], [m12, m22]],
        h,
        qg: [qg1, qg2],
    }
}

impl RobotModel<2> for TwoLinkArm {
    const NAME: &'static str = "two_link_test_double";
    const SOURCE: &'static str = "runtime/tests/common/two_link.rs";
    const YAML: &'static str = "";
    const GRAVITY: [f64; 3] = [0.0, -G, 0.0];
    const LINK_NAMES: [&'static str; 2] = ["upper", "fore"];
    const JOINTS: [JointInfo; 2] = [
        JOINT,
        JointInfo {
            origin: [LINK1_LENGTH, 0.0, 0.0],
            ..JOINT
        },
    ];
    const SHAPES: [LinkShape; 2] = [LinkShape::None, LinkShape::None];

    fn nominal_params() -> Params<f64, 2> {
        let link = |mass: f64, lc: f64, izz: f64| LinkParams {
            mass,
            com: [lc, 0.0, 0.0],
            inertia: [0.0, izz, izz, 0.0, 0.0, 0.0],
            armature: 0.2,
        };
        Params {
            links: [link(2.0, 0.25, 0.04), link(1.0, 0.2, 0.015)],
        }
    }

    fn mass_matrix<S: Scalar>(p: &Params<S, 2>, q: &[S; 2]) -> [[S; 2]; 2] {
        terms(p, q).m
    }

    fn christoffel<S: Scalar>(p: &Params<S, 2>, q: &[S; 2]) -> [[[S; 2]; 2]; 2] {
        let h = terms(p, q).h;
        let z = S::zero();
        // Gamma[a][b][c]: only d a / d q2 is nonzero (d a11 = 2h, d a12 = h)
        [[[z, -h], [h, z]], [[h, z], [h, z]]]
    }

    fn coriolis_centrifugal<S: Scalar>(p: &Params<S, 2>, q: &[S; 2], qd: &[S; 2]) -> [S; 2] {
        let h = terms(p, q).h;
        let two = S::from_f64(2.0);
        [
            h * (two * qd[0] * qd[1] + qd[1] * qd[1]),
            -(h * qd[0] * qd[0]),
        ]
    }

    fn gravity<S: Scalar>(p: &Params<S, 2>, q: &[S; 2]) -> [S; 2] {
        terms(p, q).qg
    }

    fn inverse_dynamics<S: Scalar>(
        p: &Params<S, 2>,
        q: &[S; 2],
        qd: &[S; 2],
        qdd: &[S; 2],
    ) -> [S; 2] {
        let t = terms(p, q);
        let k = Self::coriolis_centrifugal(p, q, qd);
        std::array::from_fn(|c| t.m[c][0] * qdd[0] + t.m[c][1] * qdd[1] + k[c] - t.qg[c])
    }

    fn forward_dynamics<S: Scalar>(
        p: &Params<S, 2>,
        q: &[S; 2],
        qd: &[S; 2],
        tau: &[S; 2],
    ) -> [S; 2] {
        let t = terms(p, q);
        let k = Self::coriolis_centrifugal(p, q, qd);
        let r = [tau[0] - k[0] + t.qg[0], tau[1] - k[1] + t.qg[1]];
        let det = t.m[0][0] * t.m[1][1] - t.m[0][1] * t.m[1][0];
        [
            (t.m[1][1] * r[0] - t.m[0][1] * r[1]) / det,
            (t.m[0][0] * r[1] - t.m[1][0] * r[0]) / det,
        ]
    }

    fn kinetic_energy<S: Scalar>(p: &Params<S, 2>, q: &[S; 2], qd: &[S; 2]) -> S {
        let m = terms(p, q).m;
        S::from_f64(0.5)
            * (m[0][0] * qd[0] * qd[0]
                + S::from_f64(2.0) * m[0][1] * qd[0] * qd[1]
                + m[1][1] * qd[1] * qd[1])
    }

    fn potential_energy<S: Scalar>(p: &Params<S, 2>, q: &[S; 2]) -> S {
        let g = S::from_f64(G);
        let l1 = S::from_f64(LINK1_LENGTH);
        let [a, b] = &p.links;
        let (s1, _) = q[0].sin_cos();
        let (s12, _) = (q[0] + q[1]).sin_cos();
        a.mass * g * a.com[0] * s1 + b.mass * g * (l1 * s1 + b.com[0] * s12)
    }

    fn link_poses<S: Scalar>(q: &[S; 2]) -> [Pose<S>; 2] {
        let rot = |angle: S| {
            let (s, c) = angle.sin_cos();
            let (z, o) = (S::zero(), S::one());
            [[c, -s, z], [s, c, z], [z, z, o]]
        };
        let (s1, c1) = q[0].sin_cos();
        let l1 = S::from_f64(LINK1_LENGTH);
        let z = S::zero();
        [
            Pose {
                rotation: rot(q[0]),
                translation: [z, z, z],
            },
            Pose {
                rotation: rot(q[0] + q[1]),
                translation: [l1 * c1, l1 * s1, z],
            },
        ]
    }

    fn inverse_dynamics_derivatives<S: Scalar>(
        p: &Params<S, 2>,
        q: &[S; 2],
        qd: &[S; 2],
        qdd: &[S; 2],
    ) -> InverseDynamicsDerivatives<S, 2> {
        // with b = m2 l1 lc2: a11 = .. + 2 b c2, a12 = .. + b c2, h = -b s2, so
        // d a11/dq2 = -2 b s2, d a12/dq2 = -b s2, dh/dq2 = -b c2; Qg as in `terms`
        let g = S::from_f64(G);
        let l1 = S::from_f64(LINK1_LENGTH);
        let two = S::from_f64(2.0);
        let [a, b] = &p.links;
        let (s1, _) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let (s12, _) = (q[0] + q[1]).sin_cos();
        let bb = b.mass * l1 * b.com[0];
        let h = -(bb * s2);
        let (da11, da12, dh) = (-(two * bb * s2), -(bb * s2), -(bb * c2));
        // dQg/dq1 and dQg/dq2 (Qg_2 depends on q1 + q2 only)
        let dqg2 = b.mass * b.com[0] * g * s12;
        let dqg1_dq1 = (a.mass * a.com[0] + b.mass * l1) * g * s1 + dqg2;
        let d_q = [
            [
                -dqg1_dq1,
                da11 * qdd[0] + da12 * qdd[1] + dh * (two * qd[0] * qd[1] + qd[1] * qd[1]) - dqg2,
            ],
            [-dqg2, da12 * qdd[0] - dh * qd[0] * qd[0] - dqg2],
        ];
        let d_qd = [
            [two * h * qd[1], two * h * (qd[0] + qd[1])],
            [-(two * h * qd[0]), S::zero()],
        ];
        InverseDynamicsDerivatives {
            torque: Self::inverse_dynamics(p, q, qd, qdd),
            d_q,
            d_qd,
        }
    }
}
