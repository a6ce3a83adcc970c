//! Shaping of a learning update (docs/method.md §3.13.5): the zero-phase low-pass
//! q-filter (a Butterworth filter run forward, then backward, eqs. (3.28)–(3.30))
//! and the lead (a non-causal shift by `L` samples, eq. (3.31)), applied per joint
//! along time to any law's `Δu`. Both are linear, so a shaped law is again a
//! [`LearningOperator`] with a transpose, and its certificates hold.

use super::laws::{check_len, check_scalar, LearningOperator};
use super::LiftedError;
use faer::Mat;

/// A Butterworth low-pass of order 1 or 2 (bilinear transform with the cutoff
/// pre-warped), in direct form II transposed, started at its steady state for the first
/// input value so that a constant passes unchanged, edges included.
#[derive(Debug, Clone, PartialEq)]
pub struct ZeroPhaseLowPass {
    b: [f64; 3],
    a: [f64; 3],
    /// The filter state that holds a unit constant input steady.
    steady_state: [f64; 2],
    cutoff_hz: f64,
    order: usize,
}

impl ZeroPhaseLowPass {
    /// A zero-phase low-pass for samples `dt` apart; `cutoff_hz` is the −3 dB frequency of
    /// one pass (the forward–backward filter has gain 1/2 there, eq. (3.30)).
    pub fn new(cutoff_hz: f64, dt: f64, order: usize) -> Result<Self, LiftedError> {
        check_scalar(
            "the sample time dt",
            dt,
            dt > 0.0,
            "a finite number > 0 (s)",
        )?;
        check_scalar(
            "q_filter cutoff",
            cutoff_hz,
            cutoff_hz > 0.0,
            "a finite frequency > 0 (Hz)",
        )?;
        let nyquist_hz = 0.5 / dt;
        if cutoff_hz >= nyquist_hz {
            return Err(LiftedError::CutoffAboveNyquist {
                cutoff_hz,
                nyquist_hz,
                dt,
            });
        }
        let k = (std::f64::consts::PI * cutoff_hz * dt).tan();
        let (b, a) = match order {
            1 => {
                let norm = 1.0 / (1.0 + k);
                ([k * norm, k * norm, 0.0], [1.0, (k - 1.0) * norm, 0.0])
            }
            2 => {
                let sqrt2 = std::f64::consts::SQRT_2;
                let norm = 1.0 / (1.0 + sqrt2 * k + k * k);
                let b0 = k * k * norm;
                (
                    [b0, 2.0 * b0, b0],
                    [
                        1.0,
                        2.0 * (k * k - 1.0) * norm,
                        (1.0 - sqrt2 * k + k * k) * norm,
                    ],
                )
            }
            _ => return Err(LiftedError::FilterOrder { order }),
        };
        // DF-II transposed at rest under x = y = 1: z1 = 1 − b0, z2 = b2 − a2
        let steady_state = [1.0 - b[0], b[2] - a[2]];
        Ok(ZeroPhaseLowPass {
            b,
            a,
            steady_state,
            cutoff_hz,
            order,
        })
    }

    /// The cutoff in Hz.
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }
    /// The order of one pass (1 or 2).
    pub fn order(&self) -> usize {
        self.order
    }

    /// One causal pass over `x` from the state `initial · steady_state`.
    fn pass(&self, x: &[f64], initial: f64, out: &mut [f64]) {
        let (b, a) = (self.b, self.a);
        let mut z = [
            initial * self.steady_state[0],
            initial * self.steady_state[1],
        ];
        for (xi, yi) in x.iter().zip(out.iter_mut()) {
            let y = b[0] * xi + z[0];
            z[0] = b[1] * xi - a[1] * y + z[1];
            z[1] = b[2] * xi - a[2] * y;
            *yi = y;
        }
    }

    /// `P x = T x + h x_0`: the forward pass started at the steady state of `x_0`.
    fn forward(&self, x: &[f64], out: &mut [f64]) {
        let first = x.first().copied().unwrap_or(0.0);
        self.pass(x, first, out);
    }

    /// `Pᵀ w = Tᵀ w + e_0 (hᵀ w)`, with `Tᵀ = J T J` (a time-invariant causal filter is
    /// persymmetric) and `h` the response of the steady initial state alone.
    fn forward_transpose(&self, w: &[f64], out: &mut [f64]) {
        let reversed: Vec<f64> = w.iter().rev().copied().collect();
        let mut filtered = vec![0.0; w.len()];
        self.pass(&reversed, 0.0, &mut filtered);
        for (o, f) in out.iter_mut().zip(filtered.iter().rev()) {
            *o = *f;
        }
        let zeros = vec![0.0; w.len()];
        let mut h = vec![0.0; w.len()];
        self.pass(&zeros, 1.0, &mut h);
        if let Some(first) = out.first_mut() {
            *first += h.iter().zip(w).map(|(h, w)| h * w).sum::<f64>();
        }
    }

    /// The zero-phase filter `F = J P J P` (forward, then backward from the end) on one
    /// signal (eq. (3.29)).
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut forward = vec![0.0; x.len()];
        self.forward(x, &mut forward);
        forward.reverse();
        let mut out = vec![0.0; x.len()];
        self.forward(&forward, &mut out);
        out.reverse();
        out
    }

    /// `Fᵀ = Pᵀ J Pᵀ J` on one signal.
    pub fn filter_transpose(&self, w: &[f64]) -> Vec<f64> {
        let reversed: Vec<f64> = w.iter().rev().copied().collect();
        let mut first = vec![0.0; w.len()];
        self.forward_transpose(&reversed, &mut first);
        first.reverse();
        let mut out = vec![0.0; w.len()];
        self.forward_transpose(&first, &mut out);
        out
    }
}

/// The lead: `(S v)_k = v_{min(k+L, N−1)}` per joint, the last value held at the end of
/// the trial (eq. (3.31)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lead {
    samples: usize,
}

impl Lead {
    /// A lead of `samples` samples (0: none).
    pub fn new(samples: usize) -> Self {
        Lead { samples }
    }
    /// `L`, in samples.
    pub fn samples(&self) -> usize {
        self.samples
    }
    /// The shifted signal.
    pub fn shift(&self, v: &[f64]) -> Vec<f64> {
        let n = v.len();
        (0..n)
            .map(|k| v[(k + self.samples).min(n.saturating_sub(1))])
            .collect()
    }
    /// `Sᵀ w`: each value goes back to the sample it was taken from.
    pub fn shift_transpose(&self, w: &[f64]) -> Vec<f64> {
        let n = w.len();
        let mut out = vec![0.0; n];
        for (k, wk) in w.iter().enumerate() {
            out[(k + self.samples).min(n.saturating_sub(1))] += wk;
        }
        out
    }
}

/// A law whose update is shaped per joint: `Δu = F S L e` (lead `S`, then q-filter `F`,
/// eq. (3.32)).
#[derive(Debug, Clone)]
pub struct Shaped<L> {
    inner: L,
    inputs: usize,
    filter: Option<ZeroPhaseLowPass>,
    lead: Lead,
}

impl<L: LearningOperator> Shaped<L> {
    /// Shapes `inner` (with `inputs` = `m` inputs per sample) by an optional q-filter and
    /// a lead; the lead must be shorter than the trial.
    pub fn new(
        inner: L,
        inputs: usize,
        filter: Option<ZeroPhaseLowPass>,
        lead: Lead,
    ) -> Result<Self, LiftedError> {
        let samples = inner.update_len().checked_div(inputs).unwrap_or(0);
        if lead.samples() > 0 && lead.samples() >= samples {
            return Err(LiftedError::LeadTooLong {
                lead: lead.samples(),
                samples,
            });
        }
        Ok(Shaped {
            inner,
            inputs,
            filter,
            lead,
        })
    }

    /// The law being shaped.
    pub fn inner(&self) -> &L {
        &self.inner
    }

    /// Applies `op` to each joint's time series of the lifted vector `v` in place.
    fn per_joint(&self, v: &mut [f64], op: impl Fn(&[f64]) -> Vec<f64>) {
        let m = self.inputs;
        for joint in 0..m {
            let series: Vec<f64> = v.iter().skip(joint).step_by(m).copied().collect();
            for (slot, value) in v.iter_mut().skip(joint).step_by(m).zip(op(&series)) {
                *slot = value;
            }
        }
    }

    /// `F S` applied to an update `du` in place (usable on any law's update).
    pub fn shape(&self, du: &mut [f64]) {
        if self.lead.samples() > 0 {
            self.per_joint(du, |x| self.lead.shift(x));
        }
        if let Some(filter) = &self.filter {
            self.per_joint(du, |x| filter.filter(x));
        }
    }

    /// `Sᵀ Fᵀ` applied in place.
    fn shape_transpose(&self, w: &mut [f64]) {
        if let Some(filter) = &self.filter {
            self.per_joint(w, |x| filter.filter_transpose(x));
        }
        if self.lead.samples() > 0 {
            self.per_joint(w, |x| self.lead.shift_transpose(x));
        }
    }
}

impl<L: LearningOperator> LearningOperator for Shaped<L> {
    fn error_len(&self) -> usize {
        self.inner.error_len()
    }
    fn update_len(&self) -> usize {
        self.inner.update_len()
    }
    fn apply(&self, e: &[f64], du: &mut [f64]) {
        self.inner.apply(e, du);
        self.shape(du);
    }
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        let mut shaped = w.to_vec();
        self.shape_transpose(&mut shaped);
        self.inner.apply_transpose(&shaped, out);
    }
    fn causal_diagonal(&self) -> Option<Vec<Mat<f64>>> {
        if self.filter.is_none() && self.lead.samples() == 0 {
            self.inner.causal_diagonal()
        } else {
            None
        }
    }
    fn self_adjoint(&self) -> Option<super::laws::SelfAdjointForm> {
        // unshaped, the law is its inner law; a filter or lead breaks the symmetry
        if self.filter.is_none() && self.lead.samples() == 0 {
            self.inner.self_adjoint()
        } else {
            None
        }
    }
}

/// Shapes a bare update (e.g. of a heuristic law) per joint: `inputs` values per sample.
pub fn shape_update(
    du: &mut [f64],
    inputs: usize,
    filter: Option<&ZeroPhaseLowPass>,
    lead: Lead,
) -> Result<(), LiftedError> {
    let samples = du.len().checked_div(inputs).unwrap_or(0);
    check_len(
        "the update Δu (a multiple of the inputs per sample)",
        samples * inputs,
        du.len(),
    )?;
    if lead.samples() > 0 && lead.samples() >= samples {
        return Err(LiftedError::LeadTooLong {
            lead: lead.samples(),
            samples,
        });
    }
    for joint in 0..inputs {
        let mut series: Vec<f64> = du.iter().skip(joint).step_by(inputs).copied().collect();
        if lead.samples() > 0 {
            series = lead.shift(&series);
        }
        if let Some(filter) = filter {
            series = filter.filter(&series);
        }
        for (slot, value) in du.iter_mut().skip(joint).step_by(inputs).zip(series) {
            *slot = value;
        }
    }
    Ok(())
}
