//! The world-frame form of docs/method.md §1, literally: quasi-base vectors, the
//! metric and gravity as their sums, `K` and `Qu` by the projected form.

use super::{xi, Builder, Kinematics, LinkSymbols, V3};
use crate::expr::Id;
use robot::model::JointKind;

/// Quasi-base vectors in the world frame: `translational[a][i] = T_a(i)` and
/// `rotational_local[a][i] = Omega_a(i)` in link `i`'s axes (`None` when zero).
pub(super) struct QuasiBase {
    translational: Vec<Vec<V3>>,
    rotational_local: Vec<Vec<Option<V3>>>,
}

pub(super) fn quasi_base_vectors(b: &mut Builder<'_>, kin: &Kinematics) -> QuasiBase {
    let n = kin.axis.len();
    let zero = b.g.zero();
    let mut translational: Vec<Vec<V3>> = vec![Vec::new(); n];
    let mut rotational_local: Vec<Vec<Option<V3>>> = vec![Vec::new(); n];
    for a in 0..n {
        let prismatic = xi(b.robot.links[a].joint.kind);
        for i in 0..n {
            if a > i {
                translational[a].push([zero; 3]);
                rotational_local[a].push(None);
                continue;
            }
            let e = kin.axis[a];
            if prismatic {
                translational[a].push(e);
                rotational_local[a].push(None);
            } else {
                let r = b.sub3(kin.com[i], kin.joint_point[a]);
                let t = b.cross(e, r);
                translational[a].push(t);
                let local = if a == i {
                    // A_i^T E_i = e_i: the joint axis is fixed by its own rotation
                    b.v3c(b.robot.links[i].joint.axis)
                } else {
                    b.mat_t_vec(&kin.rotation[i], e)
                };
                rotational_local[a].push(Some(local));
            }
        }
    }
    QuasiBase {
        translational,
        rotational_local,
    }
}

/// The metric tensor as the literal sums `a_ab = sum_i m_i T_a(i).T_b(i) +
/// Omega_a(i).J_i Omega_b(i)`, plus armature on the diagonal.
pub(super) fn quasi_base_metric(
    b: &mut Builder<'_>,
    quasi: &QuasiBase,
    links: &[LinkSymbols],
) -> Vec<Vec<Id>> {
    let n = links.len();
    let zero = b.g.zero();
    let (translational, rotational_local) = (&quasi.translational, &quasi.rotational_local);
    let mut mass_matrix = vec![vec![zero; n]; n];
    for a in 0..n {
        for bb in a..n {
            let mut sum = zero;
            for i in bb..n {
                let tt = b.dot(translational[a][i], translational[bb][i]);
                let mt = b.g.mul(links[i].mass, tt);
                sum = b.g.add(sum, mt);
                if let (Some(wa), Some(wb)) = (rotational_local[a][i], rotational_local[bb][i]) {
                    let jw = b.mat_vec(&links[i].inertia, wb);
                    let r = b.dot(wa, jw);
                    sum = b.g.add(sum, r);
                }
            }
            if a == bb {
                sum = b.g.add(sum, links[a].armature);
            }
            mass_matrix[a][bb] = sum;
            mass_matrix[bb][a] = sum;
        }
    }
    mass_matrix
}

/// `Qg_c = sum_{i>=c} m_i g.T_c(i) = E_c.((sum_i m_i R_c(i)) x g)` for a
/// revolute joint, `(sum_i m_i) E_c.g` for a prismatic one, the sums
/// accumulated from the tip.
pub(super) fn world_frame_gravity(
    b: &mut Builder<'_>,
    kin: &Kinematics,
    links: &[LinkSymbols],
    gravity_vec: V3,
) -> Vec<Id> {
    let n = links.len();
    let zero = b.g.zero();
    let mut gravity = vec![zero; n];
    let mut first_moment = [zero; 3];
    let mut total_mass = zero;
    for c in (0..n).rev() {
        let m_r = b.scale3(links[c].mass, kin.com[c]);
        first_moment = b.add3(first_moment, m_r);
        total_mass = b.g.add(total_mass, links[c].mass);
        gravity[c] = if xi(b.robot.links[c].joint.kind) {
            let eg = b.dot(kin.axis[c], gravity_vec);
            b.g.mul(total_mass, eg)
        } else {
            let m_o = b.scale3(total_mass, kin.joint_point[c]);
            let h = b.sub3(first_moment, m_o);
            let h_x_g = b.cross(h, gravity_vec);
            b.dot(kin.axis[c], h_x_g)
        };
    }
    gravity
}

/// `Qu_c = sum_{i >= c} m_i T_c(i).(a_Ci - g) + Omega_c(i).(J_i^w wd_i + w_i x
/// J_i^w w_i)` accumulated from the tip as the force `f_c` and moment `n_c`
/// (about `O_c`) of links `c..n`; `Qu_c = E_c.n_c` (revolute) or `E_c.f_c`
/// (prismatic). Without `qdd` and gravity this is `K(q, qd)`.
pub(super) fn projected_dynamics(
    b: &mut Builder<'_>,
    kin: &Kinematics,
    links: &[LinkSymbols],
    qd: &[Id],
    qdd: Option<&[Id]>,
    with_gravity: bool,
) -> Vec<Id> {
    let n = qd.len();
    let zero = b.g.zero();
    let kinds: Vec<JointKind> = b.robot.links.iter().map(|l| l.joint.kind).collect();
    // forward: angular velocity/acceleration, acceleration of O_i and C_i
    let mut omega = [zero; 3];
    let mut omega_dot = [zero; 3];
    let mut acc_point = if with_gravity {
        // a fictitious upward acceleration of the base carries gravity
        let g = b.v3c(b.robot.gravity);
        g.map(|x| b.g.neg(x))
    } else {
        [zero; 3]
    };
    let mut prev_point = [zero; 3];
    let mut forces: Vec<V3> = Vec::with_capacity(n);
    let mut moments: Vec<V3> = Vec::with_capacity(n);
    for i in 0..n {
        let e = kin.axis[i];
        // O_{i-1} -> O_i, moving with link i-1 (plus the slide of a prismatic joint)
        let d = b.sub3(kin.joint_point[i], prev_point);
        let wd_x_d = b.cross(omega_dot, d);
        let w_x_d = b.cross(omega, d);
        let w_w_d = b.cross(omega, w_x_d);
        let mut acc = b.add3(acc_point, wd_x_d);
        acc = b.add3(acc, w_w_d);
        let e_qd = b.scale3(qd[i], e);
        if xi(kinds[i]) {
            let w_x_e = b.cross(omega, e_qd);
            let two = b.c(2.0);
            let cor = b.scale3(two, w_x_e);
            acc = b.add3(acc, cor);
            if let Some(qdd) = qdd {
                let lin = b.scale3(qdd[i], e);
                acc = b.add3(acc, lin);
            }
        } else {
            let w_x_e = b.cross(omega, e_qd);
            omega_dot = b.add3(omega_dot, w_x_e);
            if let Some(qdd) = qdd {
                let ang = b.scale3(qdd[i], e);
                omega_dot = b.add3(omega_dot, ang);
            }
            omega = b.add3(omega, e_qd);
        }
        // centre of mass
        let p = kin.com_offset[i];
        let wd_x_p = b.cross(omega_dot, p);
        let w_x_p = b.cross(omega, p);
        let w_w_p = b.cross(omega, w_x_p);
        let acc_com0 = b.add3(acc, wd_x_p);
        let acc_com = b.add3(acc_com0, w_w_p);
        let force = b.scale3(links[i].mass, acc_com);
        // rotational part in link axes: J (A^T wd) + (A^T w) x J (A^T w)
        let rot = &kin.rotation[i];
        let w_local = b.mat_t_vec(rot, omega);
        let wd_local = b.mat_t_vec(rot, omega_dot);
        let j_wd = b.mat_vec(&links[i].inertia, wd_local);
        let j_w = b.mat_vec(&links[i].inertia, w_local);
        let gyro = b.cross(w_local, j_w);
        let local = b.add3(j_wd, gyro);
        let moment_c = b.mat_vec(rot, local);
        // moment about O_i
        let p_x_f = b.cross(p, force);
        let moment = b.add3(moment_c, p_x_f);
        forces.push(force);
        moments.push(moment);
        acc_point = acc;
        prev_point = kin.joint_point[i];
    }
    // backward: accumulate from the tip
    let mut out = vec![zero; n];
    let mut f_next = [zero; 3];
    let mut n_next = [zero; 3];
    for i in (0..n).rev() {
        let f = b.add3(forces[i], f_next);
        let mut m = b.add3(moments[i], n_next);
        if i + 1 < n {
            let d = b.sub3(kin.joint_point[i + 1], kin.joint_point[i]);
            let d_x_f = b.cross(d, f_next);
            m = b.add3(m, d_x_f);
        }
        out[i] = if xi(kinds[i]) {
            b.dot(kin.axis[i], f)
        } else {
            b.dot(kin.axis[i], m)
        };
        f_next = f;
        n_next = m;
    }
    out
}
