//! Classical fixed-step fourth-order Runge–Kutta for `qdd = f(q, qd)`, used by the
//! energy-conservation checks (docs/method.md §1: zero-torque motion conserves `T + V`).

/// One RK4 step of the first-order system `(q, qd)' = (qd, f(q, qd))`.
pub fn rk4_step(
    f: &impl Fn(&[f64], &[f64]) -> Vec<f64>,
    q: &[f64],
    qd: &[f64],
    dt: f64,
) -> (Vec<f64>, Vec<f64>) {
    let axpy = |x: &[f64], s: f64, y: &[f64]| -> Vec<f64> {
        x.iter().zip(y).map(|(a, b)| a + s * b).collect()
    };
    let k1v = qd.to_vec();
    let k1a = f(q, qd);
    let (q2, v2) = (axpy(q, 0.5 * dt, &k1v), axpy(qd, 0.5 * dt, &k1a));
    let k2a = f(&q2, &v2);
    let (q3, v3) = (axpy(q, 0.5 * dt, &v2), axpy(qd, 0.5 * dt, &k2a));
    let k3a = f(&q3, &v3);
    let (q4, v4) = (axpy(q, dt, &v3), axpy(qd, dt, &k3a));
    let k4a = f(&q4, &v4);
    let n = q.len();
    let mut q_next = vec![0.0; n];
    let mut qd_next = vec![0.0; n];
    for i in 0..n {
        q_next[i] = q[i] + dt / 6.0 * (k1v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        qd_next[i] = qd[i] + dt / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]);
    }
    (q_next, qd_next)
}
