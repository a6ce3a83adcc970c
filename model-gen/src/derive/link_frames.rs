//! The link-frame form: link-frame geometry, the metric through composite
//! bodies, `Qg`, `K` and `Qu` by the link-frame Newton–Euler recursion.

use super::{xi, Builder, LinkSymbols, M3, V3};
use crate::expr::Id;

/// Link-frame geometry: `R_i = A_{i-1}^T A_i` (Rodrigues' formula, the identity
/// for a prismatic joint) and `d_i = rho_ii + xi_i q_i e_i`, the joint point
/// `O_i` relative to `O_{i-1}` in link `i-1`'s axes. At the reference
/// configuration every link frame is parallel to the inertial one, so `e_i`,
/// `rho_ii`, `rho_i` and `J_i` are link-frame constants.
pub(super) struct LinkFrames {
    rotation: Vec<Option<M3>>,
    offset: Vec<V3>,
    axis: Vec<V3>,
    prismatic: Vec<bool>,
}

impl LinkFrames {
    pub(super) fn new(b: &mut Builder<'_>, q: &[Id]) -> Self {
        let mut f = LinkFrames {
            rotation: Vec::new(),
            offset: Vec::new(),
            axis: Vec::new(),
            prismatic: Vec::new(),
        };
        for (i, link) in b.robot.links.iter().enumerate() {
            let joint = &link.joint;
            let axis = joint.axis.map(|x| b.g.constant(x));
            let mut offset = joint.origin.map(|x| b.g.constant(x));
            let prismatic = xi(joint.kind);
            let rotation = if prismatic {
                let slide = [0, 1, 2].map(|k| b.g.mul(q[i], axis[k]));
                offset = [0, 1, 2].map(|k| b.g.add(offset[k], slide[k]));
                None
            } else {
                Some(b.rodrigues(joint.axis, q[i]))
            };
            f.rotation.push(rotation);
            f.offset.push(offset);
            f.axis.push(axis);
            f.prismatic.push(prismatic);
        }
        f
    }

    /// `R_i^T v` (parent axes → link `i` axes).
    fn to_link(&self, b: &mut Builder<'_>, i: usize, v: V3) -> V3 {
        match &self.rotation[i] {
            Some(r) => b.mat_t_vec(r, v),
            None => v,
        }
    }

    /// `R_i v` (link `i` axes → parent axes).
    fn to_parent(&self, b: &mut Builder<'_>, i: usize, v: V3) -> V3 {
        match &self.rotation[i] {
            Some(r) => b.mat_vec(r, v),
            None => v,
        }
    }

    /// `R_i J R_i^T` for a symmetric `J` (link `i` axes → parent axes).
    fn inertia_to_parent(&self, b: &mut Builder<'_>, i: usize, j: &M3) -> M3 {
        match &self.rotation[i] {
            Some(r) => {
                let rj = b.mat_mul(r, j);
                let mut out = rj;
                for row in 0..3 {
                    for col in row..3 {
                        let x = b.dot(rj[row], r[col]);
                        out[row][col] = x;
                        out[col][row] = x;
                    }
                }
                out
            }
            None => *j,
        }
    }
}

impl Builder<'_> {
    /// `J_O = J_C + m (|c|^2 I - c c^T)`: inertia about the joint point.
    fn inertia_about_joint(&mut self, link: &LinkSymbols) -> M3 {
        let c = link.com;
        let mut out = link.inertia;
        let cc = [0, 1, 2].map(|k| self.g.mul(c[k], c[k]));
        for r in 0..3 {
            for col in r..3 {
                let shift = if r == col {
                    let (u, v) = ((r + 1) % 3, (r + 2) % 3);
                    self.g.add(cc[u], cc[v])
                } else {
                    let p = self.g.mul(c[r], c[col]);
                    self.g.neg(p)
                };
                let ms = self.g.mul(link.mass, shift);
                out[r][col] = self.g.add(link.inertia[r][col], ms);
                out[col][r] = out[r][col];
            }
        }
        out
    }
}

/// Link-frame Newton–Euler recursion (the projected form of docs/method.md §1 in link
/// axes): forward velocities and accelerations, backward forces and moments
/// about the joint points, `Qu_i = e_i.n_i` (revolute) or `e_i.f_i`
/// (prismatic). Uses the first moment `h = m rho` and `J_O`, so the centre of
/// mass acceleration is never formed.
pub(super) fn link_frame_dynamics(
    b: &mut Builder<'_>,
    frames: &LinkFrames,
    links: &[LinkSymbols],
    qd: &[Id],
    qdd: Option<&[Id]>,
    with_gravity: bool,
) -> Vec<Id> {
    let n = qd.len();
    let zero = b.g.zero();
    let mut omega = [zero; 3];
    let mut omega_dot = [zero; 3];
    let mut acc = if with_gravity {
        let g = b.v3c(b.robot.gravity);
        g.map(|x| b.g.neg(x))
    } else {
        [zero; 3]
    };
    let mut forces = Vec::with_capacity(n);
    let mut moments = Vec::with_capacity(n);
    for i in 0..n {
        let e = frames.axis[i];
        let d = frames.offset[i];
        let wd_x_d = b.cross(omega_dot, d);
        let w_x_d = b.cross(omega, d);
        let w_w_d = b.cross(omega, w_x_d);
        let a0 = b.add3(acc, wd_x_d);
        let a_parent = b.add3(a0, w_w_d);
        let e_qd = b.scale3(qd[i], e);
        if frames.prismatic[i] {
            let w_x_e = b.cross(omega, e_qd);
            let two = b.c(2.0);
            let cor = b.scale3(two, w_x_e);
            acc = b.add3(a_parent, cor);
            if let Some(qdd) = qdd {
                let lin = b.scale3(qdd[i], e);
                acc = b.add3(acc, lin);
            }
        } else {
            let w = frames.to_link(b, i, omega);
            let wd = frames.to_link(b, i, omega_dot);
            let w_x_e = b.cross(w, e_qd);
            omega_dot = b.add3(wd, w_x_e);
            if let Some(qdd) = qdd {
                let ang = b.scale3(qdd[i], e);
                omega_dot = b.add3(omega_dot, ang);
            }
            omega = b.add3(w, e_qd);
            acc = frames.to_link(b, i, a_parent);
        }
        let link = &links[i];
        let h = b.scale3(link.mass, link.com);
        let j_o = b.inertia_about_joint(link);
        // F = m a_O + wd x h + w x (w x h)
        let m_a = b.scale3(link.mass, acc);
        let wd_x_h = b.cross(omega_dot, h);
        let w_x_h = b.cross(omega, h);
        let w_w_h = b.cross(omega, w_x_h);
        let f0 = b.add3(m_a, wd_x_h);
        let force = b.add3(f0, w_w_h);
        // N_O = J_O wd + w x J_O w + h x a_O
        let j_wd = b.mat_vec(&j_o, omega_dot);
        let j_w = b.mat_vec(&j_o, omega);
        let gyro = b.cross(omega, j_w);
        let h_x_a = b.cross(h, acc);
        let n0 = b.add3(j_wd, gyro);
        let moment = b.add3(n0, h_x_a);
        forces.push(force);
        moments.push(moment);
    }
    let mut out = vec![zero; n];
    let mut f_child = [zero; 3];
    let mut n_child = [zero; 3];
    for i in (0..n).rev() {
        let mut f = forces[i];
        let mut m = moments[i];
        if i + 1 < n {
            let fc = frames.to_parent(b, i + 1, f_child);
            let nc = frames.to_parent(b, i + 1, n_child);
            let d_x_f = b.cross(frames.offset[i + 1], fc);
            f = b.add3(f, fc);
            m = b.add3(m, nc);
            m = b.add3(m, d_x_f);
        }
        out[i] = if frames.prismatic[i] {
            b.dot(frames.axis[i], f)
        } else {
            b.dot(frames.axis[i], m)
        };
        f_child = f;
        n_child = m;
    }
    out
}

/// `Qg = -(K - Qg)` at zero velocity, from the link-frame recursion.
pub(super) fn link_frame_gravity(
    b: &mut Builder<'_>,
    frames: &LinkFrames,
    links: &[LinkSymbols],
) -> Vec<Id> {
    let zero = b.g.zero();
    let still = vec![zero; links.len()];
    let minus = link_frame_dynamics(b, frames, links, &still, None, true);
    minus.into_iter().map(|x| b.g.neg(x)).collect()
}

/// The metric tensor through composite bodies in link frames: the sums
/// `sum_{i>=b} m_i T_a(i).T_b(i) + Omega_a(i).J_i Omega_b(i)` of docs/method.md §1 grouped
/// by the composite body of links `b..n` (mass, first moment and inertia about
/// `O_b`); column `b` is the force and moment that body needs for a unit
/// acceleration of joint `b`, carried down to each joint `a <= b`.
pub(super) fn composite_metric(
    b: &mut Builder<'_>,
    frames: &LinkFrames,
    links: &[LinkSymbols],
) -> Vec<Vec<Id>> {
    let n = links.len();
    let zero = b.g.zero();
    let bodies = composite_bodies(b, frames, links);
    let mut a = vec![vec![zero; n]; n];
    for col in 0..n {
        let e = frames.axis[col];
        // force and moment (about O_col) for a unit acceleration of joint `col`
        let (mut f, mut nm) = if frames.prismatic[col] {
            let f = b.scale3(bodies.mass[col], e);
            let nm = b.cross(bodies.moment[col], e);
            (f, nm)
        } else {
            let f = b.cross(e, bodies.moment[col]);
            let nm = b.mat_vec(&bodies.inertia[col], e);
            (f, nm)
        };
        for row in (0..=col).rev() {
            if row < col {
                // carry from frame row+1 down to frame row
                let fp = frames.to_parent(b, row + 1, f);
                let np = frames.to_parent(b, row + 1, nm);
                let d_x_f = b.cross(frames.offset[row + 1], fp);
                f = fp;
                nm = b.add3(np, d_x_f);
            }
            let x = if frames.prismatic[row] {
                b.dot(frames.axis[row], f)
            } else {
                b.dot(frames.axis[row], nm)
            };
            let x = if row == col {
                b.g.add(x, links[col].armature)
            } else {
                x
            };
            a[row][col] = x;
            a[col][row] = x;
        }
    }
    a
}

/// Per link `i`, the composite body of links `i..n` in link `i`'s axes: its
/// mass, first moment about `O_i` and inertia about `O_i`.
struct CompositeBodies {
    mass: Vec<Id>,
    moment: Vec<V3>,
    inertia: Vec<M3>,
}

/// The composite bodies, accumulated from the tip.
fn composite_bodies(
    b: &mut Builder<'_>,
    frames: &LinkFrames,
    links: &[LinkSymbols],
) -> CompositeBodies {
    let n = links.len();
    let zero = b.g.zero();
    let mut mass = vec![zero; n];
    let mut moment = vec![[zero; 3]; n];
    let mut inertia = vec![[[zero; 3]; 3]; n];
    for i in (0..n).rev() {
        let link = &links[i];
        let mut m = link.mass;
        let mut h = b.scale3(link.mass, link.com);
        let mut j = b.inertia_about_joint(link);
        if i + 1 < n {
            // child composite, rotated into link i's axes and shifted to O_i
            let d = frames.offset[i + 1];
            let mc = mass[i + 1];
            let hc = frames.to_parent(b, i + 1, moment[i + 1]);
            let jc = frames.inertia_to_parent(b, i + 1, &inertia[i + 1]);
            add_shifted_inertia(b, &mut j, jc, mc, hc, d);
            let md = b.scale3(mc, d);
            let shifted = b.add3(hc, md);
            h = b.add3(h, shifted);
            m = b.g.add(m, mc);
        }
        mass[i] = m;
        moment[i] = h;
        inertia[i] = j;
    }
    CompositeBodies {
        mass,
        moment,
        inertia,
    }
}

/// `j += J about O_i` of a body with mass `mc`, first moment `hc` and inertia
/// `jc` about its own origin `O_c = O_i + d` (all in link i's axes):
/// `Jc + mc (|d|^2 I - d d^T) + 2 (d.hc) I - hc d^T - d hc^T`.
fn add_shifted_inertia(b: &mut Builder<'_>, j: &mut M3, jc: M3, mc: Id, hc: V3, d: V3) {
    let dd = b.dot(d, d);
    let dh = b.dot(d, hc);
    let two = b.c(2.0);
    let dh2 = b.g.mul(two, dh);
    for row in 0..3 {
        for col in row..3 {
            let ddt = b.g.mul(d[row], d[col]);
            let mut shift = if row == col {
                b.g.sub(dd, ddt)
            } else {
                b.g.neg(ddt)
            };
            shift = b.g.mul(mc, shift);
            let p1 = b.g.mul(hc[row], d[col]);
            let p2 = b.g.mul(d[row], hc[col]);
            let cross_terms = b.g.add(p1, p2);
            let mut x = b.g.add(jc[row][col], shift);
            x = b.g.sub(x, cross_terms);
            if row == col {
                x = b.g.add(x, dh2);
            }
            let total = b.g.add(j[row][col], x);
            j[row][col] = total;
            j[col][row] = total;
        }
    }
}
