//! Synthetic linear time-varying trial systems for tests and benchmarks
//! (docs/method.md §3.13.7): per joint a double integrator under the digital PD of §3.3,
//! discretised exactly with zero-order hold, plus seeded random time-varying coupling.

use super::{LiftedError, LtvSystem};
use faer::Mat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A synthetic closed loop: `joints` double integrators `qdd = u`, the PD
/// `u = uff − kp q − kv qd` computed at the samples and held (ZOH) over `dt`, state
/// `x = (q_1..q_n, qd_1..qd_n)`, input `uff`, output `y = q` (or `q + τ qd`). With `perturbation > 0`,
/// every `A_k` and `B_k` gets a smooth-in-time plus random coupling of relative size
/// `perturbation` (seeded, so the same arguments give the same system).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdDoubleIntegrator {
    /// Number of joints `n` (`s = 2n`, `m = p = n`).
    pub joints: usize,
    /// Control samples `N`.
    pub samples: usize,
    /// Sample time in s.
    pub dt: f64,
    /// Proportional gain per joint (1/s²).
    pub kp: f64,
    /// Derivative gain per joint (1/s).
    pub kv: f64,
    /// Relative size of the time-varying coupling (0: an LTI, decoupled system).
    pub perturbation: f64,
    /// Seed of the random coupling.
    pub seed: u64,
    /// `τ` of the output `y = q + τ qd` (s); 0 for `y = q`. With `τ > 0` the output
    /// has relative degree one and no sampling zero near `z = −1` (§3.13.7).
    pub velocity_output: f64,
}

impl PdDoubleIntegrator {
    /// The paper's loop gains (`Kp = 10`, `Kv = 6.3`, §3.3) at `dt = 1 ms`.
    pub fn paper(joints: usize, samples: usize, perturbation: f64, seed: u64) -> Self {
        PdDoubleIntegrator {
            joints,
            samples,
            dt: 1e-3,
            kp: 10.0,
            kv: 6.3,
            perturbation,
            seed,
            velocity_output: 0.0,
        }
    }

    /// The Jacobians `A_k`, `B_k` and `C` (eq. (3.37)).
    pub fn matrices(&self) -> (Vec<Mat<f64>>, Vec<Mat<f64>>, Mat<f64>) {
        let (n, dt) = (self.joints, self.dt);
        let s = 2 * n;
        let half_dt2 = 0.5 * dt * dt;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        // fixed random coupling directions, modulated smoothly in time, plus white jitter
        let direction_a = Mat::<f64>::from_fn(s, s, |_, _| rng.random_range(-1.0..1.0));
        let direction_b = Mat::<f64>::from_fn(s, n, |_, _| rng.random_range(-1.0..1.0));
        let mut a = Vec::with_capacity(self.samples);
        let mut b = Vec::with_capacity(self.samples);
        for k in 0..self.samples {
            let phase = 2.0 * std::f64::consts::PI * k as f64 / self.samples.max(1) as f64;
            let smooth = self.perturbation * phase.sin();
            let mut a_k = Mat::<f64>::zeros(s, s);
            let mut b_k = Mat::<f64>::zeros(s, n);
            for j in 0..n {
                a_k[(j, j)] = 1.0 - self.kp * half_dt2;
                a_k[(j, n + j)] = dt - self.kv * half_dt2;
                a_k[(n + j, j)] = -self.kp * dt;
                a_k[(n + j, n + j)] = 1.0 - self.kv * dt;
                b_k[(j, j)] = half_dt2;
                b_k[(n + j, j)] = dt;
            }
            for col in 0..s {
                for row in 0..s {
                    let jitter = self.perturbation * rng.random_range(-0.5..0.5);
                    // rows of q move by O(dt²), rows of qd by O(dt) per unit coupling
                    let scale = if row < n { half_dt2 } else { dt };
                    a_k[(row, col)] += scale * (smooth * direction_a[(row, col)] + jitter);
                }
                if col < n {
                    for row in 0..s {
                        let jitter = self.perturbation * rng.random_range(-0.5..0.5);
                        let scale = if row < n { half_dt2 } else { dt };
                        b_k[(row, col)] += scale * (smooth * direction_b[(row, col)] + jitter);
                    }
                }
            }
            a.push(a_k);
            b.push(b_k);
        }
        let c = Mat::<f64>::from_fn(n, s, |i, j| {
            if i == j {
                1.0
            } else if j == n + i {
                self.velocity_output
            } else {
                0.0
            }
        });
        (a, b, c)
    }

    /// The system of [`Self::matrices`].
    pub fn system(&self) -> Result<LtvSystem, LiftedError> {
        let (a, b, c) = self.matrices();
        LtvSystem::new(&a, &b, &c)
    }
}
