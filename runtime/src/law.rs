//! The learning law of a case in a run (docs/method.md §3.4, §3.13, §3.14): which law,
//! on which output, shaped how, and the lifted operator it is as it runs.
//!
//! Every law fills the next trial's feed-forward as `uff_j = base_j + M_j · direction_j`
//! (eq. (3.38)), per sample `j` and joint, so that the gains `M` (constant or tuned by the
//! particle swarm) scale the law's step per joint:
//!
//! - the heuristic laws of §3.4 (`sign_d`, `d`, `p`, `pd`) take `direction` from the last
//!   trial's errors at the same sample (`crate::control`);
//! - the model-based laws (`norm_optimal`, `gradient`, `inverse`, §3.13.3–§3.13.4) take
//!   `direction = L e_y` (eq. (3.39)), the lifted law applied to the last trial's error of
//!   the output `y = q + τ qd` (`e_y = e + τ ed`, eq. (3.40)). With `y = q` the lifted `G`
//!   is numerically singular under zero-order hold (§3.13.7), so the choice of `τ > 0` is
//!   deliberate. With `M_j = β_j` the gains are the laws' step sizes; norm-optimal with
//!   `β = 1` is the exact norm-optimal update.
//!
//! A q-filter and a lead shape the direction of any law, `Δu = F S L e` (eq. (3.32)).
//!
//! **Which model.** The model-based laws use the nominal model only, linearised along the
//! desired trajectory or about the last recorded trial ([`crate::linearise`] with
//! `R::nominal_params()` as the controller's and the predicted robot's parameters), and
//! the measured errors. The simulated plant's parameters never enter a learning law.
//!
//! **Lifted layout** (§3.13.1): `Δu_k` acts at sample `k` (`k = 0..N−1`), `e_t` is the
//! error at sample `t = 1..N`; the update at the last sample `N` never acts, and the run
//! holds the direction of sample `N − 1` there (eq. (3.41)).
//!
//! [`lifted_operator`] gives the linear operator of a case's law on a lifted system built
//! with [`law_output`], `Δu = diag(M) F S L e`, for certificates (§3.13.6). For the
//! model-based laws and `p` it is exactly what the run applies. The runtime's heuristic
//! laws read the error of the same sample `k` at which `Δu_k` acts (`Δu_k = M e_k`, with
//! `e_0 = 0`): lifted, that is a one-sample delay, strictly causal, so `G L` is strictly
//! block lower-triangular and `ρ(I − G L) = 1` exactly (a lead of one sample aligns
//! `Δu_k` with `e_{k+1}`). The velocity error `ed` that `sign_d`, `d` and `pd` read is no
//! function of the lifted position error, so for those the operator is the D-type
//! surrogate (eq. (3.27), `Δu_k = M (e_{k+1} − e_k)/dt`), labelled as such
//! ([`LawOperator::surrogate`]).

use crate::control::LearningLaw;
use crate::lifted::{
    DType, Gradient, Inverse, LearningOperator, LiftedError, LtvSystem, NormOptimalDense,
    NormOptimalRiccati, Shaped, Weights, ZeroPhaseLowPass, DEFAULT_DENSE_LIMIT_BYTES,
};
use crate::linearise::ClosedLoopLinearisation;
use crate::observer::TrialSeries;
use faer::Mat;
use std::fmt;

/// The default `τ` of the output `y = q + τ qd` of the model-based laws, in s.
pub const DEFAULT_TAU: f64 = 0.05;

/// Above this many unknowns `N·n` of the normal matrix, `solver: auto` uses the Riccati
/// form (below it, the dense Cholesky).
pub const AUTO_DENSE_MAX_UNKNOWNS: usize = 1000;

/// How the norm-optimal update is solved (§3.13.3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Solver {
    /// Dense for at most [`AUTO_DENSE_MAX_UNKNOWNS`] unknowns, Riccati above.
    #[default]
    Auto,
    /// The dense normal matrix factored by Cholesky (refused above the memory limit).
    Dense,
    /// The Riccati (LQ tracking) form, O(N) memory.
    Riccati,
}

impl Solver {
    /// The names of experiment files (`learning.solver`), in the order of the variants.
    pub const NAMES: [&'static str; 3] = ["auto", "dense", "riccati"];

    /// Name used in experiment files.
    pub fn name(self) -> &'static str {
        match self {
            Solver::Auto => Self::NAMES[0],
            Solver::Dense => Self::NAMES[1],
            Solver::Riccati => Self::NAMES[2],
        }
    }

    /// Whether the update for `unknowns = N·n` is solved densely.
    pub fn is_dense(self, unknowns: usize) -> bool {
        match self {
            Solver::Auto => unknowns <= AUTO_DENSE_MAX_UNKNOWNS,
            Solver::Dense => true,
            Solver::Riccati => false,
        }
    }
}

/// Where a model-based law's system is linearised (§4.10).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LinearisationPoint {
    /// Once per case, along the desired trajectory with its nominal feed-forward.
    #[default]
    Desired,
    /// Before each trial, about the last recorded trial (the desired trajectory where it
    /// diverged).
    LastTrial,
}

impl LinearisationPoint {
    /// The names of experiment files (`learning.linearise_about`).
    pub const NAMES: [&'static str; 2] = ["desired", "last_trial"];

    /// Name used in experiment files.
    pub fn name(self) -> &'static str {
        match self {
            LinearisationPoint::Desired => Self::NAMES[0],
            LinearisationPoint::LastTrial => Self::NAMES[1],
        }
    }
}

/// The zero-phase q-filter of a law (§3.13.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QFilter {
    /// The −3 dB frequency of one pass, in Hz (below the Nyquist frequency `1/(2 dt)`).
    pub cutoff_hz: f64,
    /// The order of one pass, 1 or 2.
    pub order: usize,
}

/// The law itself: a heuristic law of §3.4 or a model-based one of §3.13.
#[derive(Clone, Debug, PartialEq)]
pub enum Law {
    /// `sign_d`, `d`, `p` or `pd` (docs/method.md §3.4).
    Heuristic(LearningLaw),
    /// Norm-optimal ILC, `(GᵀQG + R) Δu = GᵀQ e` (eq. (3.21)).
    NormOptimal {
        /// The diagonal of `Q` per joint (≥ 0).
        output: Vec<f64>,
        /// The diagonal of `R` per joint (> 0).
        input: Vec<f64>,
        /// How the update is solved.
        solver: Solver,
    },
    /// The gradient law `Δu = Gᵀ Q e` (eq. (3.24), step `β` = the gains).
    Gradient {
        /// The diagonal of `Q` per joint (≥ 0).
        output: Vec<f64>,
    },
    /// The inverse law `Δu = G⁻¹ e` (eq. (3.25), step `β` = the gains).
    Inverse,
}

impl Law {
    /// The names of experiment files (`learning.law`).
    pub const NAMES: [&'static str; 7] = [
        "sign_d",
        "d",
        "p",
        "pd",
        "norm_optimal",
        "gradient",
        "inverse",
    ];

    /// Name used in experiment files.
    pub fn name(&self) -> &'static str {
        match self {
            Law::Heuristic(law) => law.name(),
            Law::NormOptimal { .. } => "norm_optimal",
            Law::Gradient { .. } => "gradient",
            Law::Inverse => "inverse",
        }
    }

    /// Whether the law needs the lifted model (norm-optimal, gradient, inverse).
    pub fn is_model_based(&self) -> bool {
        !matches!(self, Law::Heuristic(_))
    }
}

/// Where one field of a learning spec was written, for the messages of the checks that
/// need the model (run before trial 1). Not part of what the experiment is: any two are
/// equal.
#[derive(Clone, Debug, Default)]
pub struct FieldOrigin {
    /// The field path as messages name it, e.g. `cases.1.learning.law`.
    pub path: String,
    /// The file position or `--set` override it was written in; `None` when the field
    /// was not written (a default).
    pub origin: Option<robot::diagnostic::Origin>,
}

impl PartialEq for FieldOrigin {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Where the fields of a [`LearningSpec`] that the run-time checks name were written.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpecOrigins {
    /// `learning.law`.
    pub law: FieldOrigin,
    /// `learning.solver`.
    pub solver: FieldOrigin,
    /// `learning.tau`.
    pub tau: FieldOrigin,
}

/// One case's learning: the law, its output, its shaping and its linearisation (the
/// fields `learning.*` of an experiment file, a case's own block over the experiment's).
#[derive(Clone, Debug, PartialEq)]
pub struct LearningSpec {
    /// The law.
    pub law: Law,
    /// `τ` of the output `y = q + τ qd` of a model-based law, in s (unused by the
    /// heuristic laws).
    pub tau: f64,
    /// The zero-phase low-pass on the direction, if any.
    pub q_filter: Option<QFilter>,
    /// Samples of non-causal shift of the direction (0: none, eq. (3.31)).
    pub lead: usize,
    /// Where a model-based law is linearised.
    pub linearise_about: LinearisationPoint,
    /// Where the fields were written (for messages only; ignored by `==`).
    pub origins: SpecOrigins,
}

impl Default for LearningSpec {
    /// The paper's law: sign-D, unshaped.
    fn default() -> Self {
        LearningSpec {
            law: Law::Heuristic(LearningLaw::SignD),
            tau: DEFAULT_TAU,
            q_filter: None,
            lead: 0,
            linearise_about: LinearisationPoint::Desired,
            origins: SpecOrigins::default(),
        }
    }
}

impl LearningSpec {
    /// Whether a q-filter or a lead shapes the direction.
    pub fn is_shaped(&self) -> bool {
        self.q_filter.is_some() || self.lead > 0
    }

    /// The q-filter for samples `dt` apart.
    pub fn filter(&self, dt: f64) -> Result<Option<ZeroPhaseLowPass>, LiftedError> {
        self.q_filter
            .map(|f| ZeroPhaseLowPass::new(f.cutoff_hz, dt, f.order))
            .transpose()
    }
}

impl fmt::Display for LearningSpec {
    /// `norm_optimal`, `p + q_filter 5 Hz + lead 2`: the law and its shaping.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.law.name())?;
        if let Some(q) = &self.q_filter {
            write!(f, " + q_filter {} Hz", q.cutoff_hz)?;
        }
        if self.lead > 0 {
            write!(f, " + lead {}", self.lead)?;
        }
        Ok(())
    }
}

/// The output the law reads and is certified on, row-major `n × 2n` over the state
/// `x = (q, qd)`: `[I τI]` for a model-based law (eq. (3.40)), `[I 0]` for a heuristic one.
pub fn law_output(spec: &LearningSpec, dof: usize) -> Vec<f64> {
    let tau = if spec.law.is_model_based() {
        spec.tau
    } else {
        0.0
    };
    output_matrix(dof, tau)
}

/// `C = [I τI]` (`dof × 2·dof`, row-major) of the output `y = q + τ qd` (eq. (3.40)):
/// `τ = 0` reads the positions.
pub fn output_matrix(dof: usize, tau: f64) -> Vec<f64> {
    let mut c = vec![0.0; dof * 2 * dof];
    for i in 0..dof {
        c[i * 2 * dof + i] = 1.0;
        c[i * 2 * dof + dof + i] = tau;
    }
    c
}

/// The lifted system `x_{k+1} = A_k x_k + B_k u_k`, `y = C x` of a linearisation, with the
/// output `C` = [`law_output`] of `spec`.
pub fn law_system(
    spec: &LearningSpec,
    linearisation: &ClosedLoopLinearisation,
) -> Result<LtvSystem, LiftedError> {
    let n = linearisation.dof;
    LtvSystem::from_row_major(
        2 * n,
        n,
        n,
        &linearisation.a,
        &linearisation.b,
        &law_output(spec, n),
    )
}

/// A case's law as a linear operator on the lifted error.
pub struct LawOperator<'a> {
    /// `Δu = diag(gains) F S L e` (for `pd`: `F S (Γ_p Z + diag(gains) D) e`).
    pub operator: Box<dyn LearningOperator + 'a>,
    /// `Some(label)` when the operator is a linear surrogate of the law that runs.
    pub surrogate: Option<&'static str>,
}

impl fmt::Debug for LawOperator<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LawOperator")
            .field("operator", &self.operator)
            .field("surrogate", &self.surrogate)
            .finish()
    }
}

/// The label of the D-type surrogate of sign-D.
pub const SIGN_D_SURROGATE: &str = "D-type surrogate of sign-D";
/// The label of the D-type surrogate of the `d` law.
pub const D_SURROGATE: &str = "D-type surrogate of d (forward difference of the position error)";
/// The label of the surrogate of the `pd` law.
pub const PD_SURROGATE: &str = "pd with its D part by the D-type surrogate";

/// The linear operator of `spec`'s law on `system` (built with [`law_output`]) with the
/// per-joint step sizes `gains` (`M`, `β`) and shaping: `Δu = diag(gains) F S L e`
/// (module documentation for what is exact and what is a surrogate).
pub fn lifted_operator<'a>(
    spec: &'a LearningSpec,
    system: &'a LtvSystem,
    gains: &[f64],
    dt: f64,
) -> Result<LawOperator<'a>, LiftedError> {
    let m = system.inputs();
    let filter = spec.filter(dt)?;
    let lead = crate::lifted::Lead::new(spec.lead);
    fn shaped<'a, L: LearningOperator + 'a>(
        inner: L,
        m: usize,
        filter: Option<ZeroPhaseLowPass>,
        lead: crate::lifted::Lead,
    ) -> Result<Box<dyn LearningOperator + 'a>, LiftedError> {
        Ok(Box::new(Shaped::new(inner, m, filter, lead)?))
    }
    let scaled = |inner: Box<dyn LearningOperator + 'a>| -> Result<_, LiftedError> {
        Ok(Box::new(PerJointScaled::new(inner, m, gains)?) as Box<dyn LearningOperator + 'a>)
    };
    let (operator, surrogate): (Box<dyn LearningOperator + 'a>, _) = match &spec.law {
        Law::Heuristic(LearningLaw::SignD) => (
            shaped(DType::new(system, gains, dt)?, m, filter, lead)?,
            Some(SIGN_D_SURROGATE),
        ),
        Law::Heuristic(LearningLaw::DType) => (
            shaped(DType::new(system, gains, dt)?, m, filter, lead)?,
            Some(D_SURROGATE),
        ),
        Law::Heuristic(LearningLaw::PType) => (
            shaped(SameSample::new(system, gains)?, m, filter, lead)?,
            None,
        ),
        Law::Heuristic(LearningLaw::PdType { proportional }) => {
            let sum = Sum(
                Box::new(SameSample::new(system, proportional)?),
                Box::new(DType::new(system, gains, dt)?),
            );
            (shaped(sum, m, filter, lead)?, Some(PD_SURROGATE))
        }
        Law::Gradient { output } => (
            scaled(shaped(
                Gradient::new(system, output, 1.0)?,
                m,
                filter,
                lead,
            )?)?,
            None,
        ),
        Law::Inverse => (
            scaled(shaped(Inverse::new(system, 1.0)?, m, filter, lead)?)?,
            None,
        ),
        Law::NormOptimal {
            output,
            input,
            solver,
        } => {
            let weights = Weights::new(system, output, input)?;
            let inner: Box<dyn LearningOperator + 'a> = if solver.is_dense(system.input_len()) {
                shaped(
                    NormOptimalDense::new(system, &weights, DEFAULT_DENSE_LIMIT_BYTES)?,
                    m,
                    filter,
                    lead,
                )?
            } else {
                shaped(NormOptimalRiccati::new(system, &weights)?, m, filter, lead)?
            };
            (scaled(inner)?, None)
        }
    };
    Ok(LawOperator {
        operator,
        surrogate,
    })
}

/// The error the law reads, lifted (eq. (3.17)): `e_t` (heuristic laws) or
/// `e_t + τ ed_t` (model-based laws) at samples `t = 1..N` of `series`; non-finite values
/// (the rest of a diverged trial) count as zero.
pub fn lifted_error(spec: &LearningSpec, series: &TrialSeries) -> Vec<f64> {
    let n = series.dof;
    let tau = if spec.law.is_model_based() {
        spec.tau
    } else {
        0.0
    };
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    (n..series.e.len())
        .map(|at| {
            let ed = if tau == 0.0 {
                0.0
            } else {
                tau * finite(series.ed[at])
            };
            finite(series.e[at]) + ed
        })
        .collect()
}

/// The direction of the next trial at samples `0..=N` (`n` values each) from the lifted
/// update `du` (samples `0..N−1`): the last sample holds the update of sample `N − 1`
/// (eq. (3.41)).
pub fn direction_from_update(du: &[f64], dof: usize) -> Vec<f64> {
    let mut out = du.to_vec();
    let last = du.len().saturating_sub(dof);
    out.extend_from_within(last..du.len());
    out
}

/// `Δu = diag(gains) L e`: a law scaled per joint.
#[derive(Debug)]
struct PerJointScaled<'a> {
    inner: Box<dyn LearningOperator + 'a>,
    gains: Vec<f64>,
}

impl<'a> PerJointScaled<'a> {
    fn new(
        inner: Box<dyn LearningOperator + 'a>,
        inputs: usize,
        gains: &[f64],
    ) -> Result<Self, LiftedError> {
        check_gains(inputs, gains)?;
        Ok(PerJointScaled {
            inner,
            gains: gains.to_vec(),
        })
    }
}

fn check_gains(inputs: usize, gains: &[f64]) -> Result<(), LiftedError> {
    if gains.len() != inputs {
        return Err(LiftedError::Length {
            what: "the gains (one per joint)",
            expected: inputs,
            found: gains.len(),
        });
    }
    for (joint, &value) in gains.iter().enumerate() {
        if !(value.is_finite() && value >= 0.0) {
            return Err(LiftedError::Weight {
                which: "gain",
                joint,
                value,
            });
        }
    }
    Ok(())
}

fn scale(v: &mut [f64], gains: &[f64]) {
    for block in v.chunks_exact_mut(gains.len()) {
        block.iter_mut().zip(gains).for_each(|(x, g)| *x *= g);
    }
}

impl LearningOperator for PerJointScaled<'_> {
    fn error_len(&self) -> usize {
        self.inner.error_len()
    }
    fn update_len(&self) -> usize {
        self.inner.update_len()
    }
    fn apply(&self, e: &[f64], du: &mut [f64]) {
        self.inner.apply(e, du);
        scale(du, &self.gains);
    }
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        let mut scaled = w.to_vec();
        scale(&mut scaled, &self.gains);
        self.inner.apply_transpose(&scaled, out);
    }
    fn self_adjoint(&self) -> Option<crate::lifted::laws::SelfAdjointForm> {
        self.inner.self_adjoint()?.scaled(&self.gains)
    }
    fn causal_diagonal(&self) -> Option<Vec<Mat<f64>>> {
        let mut blocks = self.inner.causal_diagonal()?;
        for block in &mut blocks {
            for i in 0..block.nrows() {
                for j in 0..block.ncols() {
                    block[(i, j)] *= self.gains[i];
                }
            }
        }
        Some(blocks)
    }
}

/// The heuristic laws' same-sample reading, lifted: `Δu_k = diag(w) e_k` with `e_0 = 0`,
/// i.e. `Δu_k` takes the lifted error entry of sample `k` (index `k − 1`), a one-sample
/// delay (strictly causal: its diagonal blocks are zero).
#[derive(Debug, Clone)]
struct SameSample {
    samples: usize,
    weights: Vec<f64>,
}

impl SameSample {
    fn new(system: &LtvSystem, weights: &[f64]) -> Result<Self, LiftedError> {
        if system.inputs() != system.outputs() {
            return Err(LiftedError::NotSquare {
                inputs: system.inputs(),
                outputs: system.outputs(),
            });
        }
        check_gains(system.inputs(), weights)?;
        Ok(SameSample {
            samples: system.samples(),
            weights: weights.to_vec(),
        })
    }
}

impl LearningOperator for SameSample {
    fn error_len(&self) -> usize {
        self.samples * self.weights.len()
    }
    fn update_len(&self) -> usize {
        self.samples * self.weights.len()
    }
    fn apply(&self, e: &[f64], du: &mut [f64]) {
        let m = self.weights.len();
        du[..m].fill(0.0);
        for k in 1..self.samples {
            for i in 0..m {
                du[k * m + i] = self.weights[i] * e[(k - 1) * m + i];
            }
        }
    }
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        let m = self.weights.len();
        for t in 0..self.samples {
            for i in 0..m {
                out[t * m + i] = if t + 1 < self.samples {
                    self.weights[i] * w[(t + 1) * m + i]
                } else {
                    0.0
                };
            }
        }
    }
    fn causal_diagonal(&self) -> Option<Vec<Mat<f64>>> {
        let m = self.weights.len();
        Some(vec![Mat::zeros(m, m); self.samples])
    }
}

/// The sum of two laws on the same lifted spaces.
#[derive(Debug)]
struct Sum<'a>(
    Box<dyn LearningOperator + 'a>,
    Box<dyn LearningOperator + 'a>,
);

impl LearningOperator for Sum<'_> {
    fn error_len(&self) -> usize {
        self.0.error_len()
    }
    fn update_len(&self) -> usize {
        self.0.update_len()
    }
    fn apply(&self, e: &[f64], du: &mut [f64]) {
        self.0.apply(e, du);
        let mut second = vec![0.0; du.len()];
        self.1.apply(e, &mut second);
        du.iter_mut().zip(second).for_each(|(a, b)| *a += b);
    }
    fn apply_transpose(&self, w: &[f64], out: &mut [f64]) {
        self.0.apply_transpose(w, out);
        let mut second = vec![0.0; out.len()];
        self.1.apply_transpose(w, &mut second);
        out.iter_mut().zip(second).for_each(|(a, b)| *a += b);
    }
    fn causal_diagonal(&self) -> Option<Vec<Mat<f64>>> {
        let (a, b) = (self.0.causal_diagonal()?, self.1.causal_diagonal()?);
        Some(a.into_iter().zip(b).map(|(a, b)| a + b).collect())
    }
}

/// The next trial's feed-forward terms at samples `0..=N` (`n` values each, eq. (3.38)):
/// `(base, direction)` with `uff_j = base_j + M_j direction_j`, learned from the last
/// trial `series` by `spec`'s law. A model-based law needs its lifted `system` (built
/// with [`law_system`] from the nominal model) and reads `e_y` ([`lifted_error`]); a
/// heuristic law reads the errors of each sample ([`LearningLaw::next_feedforward_terms`]).
/// Shaping (`F S`, eq. (3.32)) acts on samples `0..N−1`; sample `N` holds sample
/// `N − 1`'s shaped value (eq. (3.41)). Unshaped heuristic laws are exactly §3.4's.
pub fn next_feedforward(
    spec: &LearningSpec,
    system: Option<&LtvSystem>,
    series: &TrialSeries,
    dt: f64,
) -> Result<(Vec<f64>, Vec<f64>), LiftedError> {
    let n = series.dof;
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    let law = match &spec.law {
        Law::Heuristic(law) => law,
        _ => {
            let system = system.ok_or(LiftedError::EmptyHorizon)?;
            let ones = vec![1.0; n];
            let operator = lifted_operator(spec, system, &ones, dt)?;
            let du = operator.operator.update(&lifted_error(spec, series))?;
            let base = series.u_ff.iter().map(|&u| finite(u)).collect();
            return Ok((base, direction_from_update(&du, n)));
        }
    };
    let samples = series.t.len();
    let (mut base, mut direction) = (vec![0.0; n * samples], vec![0.0; n * samples]);
    for at in 0..n * samples {
        let (b, d) =
            law.next_feedforward_terms(at % n, series.u_ff[at], series.e[at], series.ed[at]);
        base[at] = b;
        direction[at] = d;
    }
    if !spec.is_shaped() || samples < 2 {
        return Ok((base, direction));
    }
    let filter = spec.filter(dt)?;
    let lead = crate::lifted::Lead::new(spec.lead);
    let acting = n * (samples - 1);
    let mut shaped = direction[..acting].to_vec();
    crate::lifted::shape_update(&mut shaped, n, filter.as_ref(), lead)?;
    direction = direction_from_update(&shaped, n);
    if let LearningLaw::PdType { proportional } = law {
        // the P part Γ_p e is part of the update too: shaped alike
        let mut increment: Vec<f64> = (0..acting)
            .map(|at| proportional[at % n] * finite(series.e[at]))
            .collect();
        crate::lifted::shape_update(&mut increment, n, filter.as_ref(), lead)?;
        let increment = direction_from_update(&increment, n);
        for (at, b) in base.iter_mut().enumerate() {
            *b = series.u_ff[at] + increment[at];
        }
    }
    Ok((base, direction))
}

/// The lifted system of a model-based law on robot `R`, from the nominal model only
/// (module documentation): linearised along the desired trajectory (`about: None`) or
/// about a recorded trial.
pub fn nominal_system<R: generated::RobotModel<N>, const N: usize>(
    spec: &LearningSpec,
    settings: &crate::trial::TrialSettings<N>,
    trajectory: &crate::trajectory::JointTrajectory<N>,
    about: Option<&TrialSeries>,
) -> Result<LtvSystem, ModelError> {
    use crate::linearise::{linearise, linearise_along_desired, OperatingPoint};
    let nominal = R::nominal_params();
    let linearisation = match about {
        None => linearise_along_desired::<R, N>(&nominal, settings, trajectory)?,
        Some(series) => {
            let points = OperatingPoint::from_series(series);
            linearise::<R, N>(&nominal, &nominal, settings, trajectory, &points)?
        }
    };
    Ok(law_system(spec, &linearisation)?)
}

/// Why a law's model could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The closed loop could not be linearised.
    #[error("cannot linearise the closed loop: {0}")]
    Linearisation(#[from] crate::linearise::LinearisationError),
    /// The lifted system or the law refused it.
    #[error("{0}")]
    Lifted(#[from] LiftedError),
}

/// The check of a case's law against its model, before any trial (docs/method.md §3.14):
/// as a diagnostic that names the field (`learning.law`, `learning.solver`) where the
/// experiment file `source` wrote it, joints counted from 1.
pub fn model_diagnostic(
    spec: &LearningSpec,
    error: &ModelError,
    source: &str,
) -> robot::diagnostic::Diagnostic {
    let (field, message, help) = describe_model_error(spec, error);
    let origin = field
        .origin
        .clone()
        .unwrap_or(robot::diagnostic::Origin::File {
            line: None,
            column: None,
        });
    robot::diagnostic::Diagnostic {
        severity: robot::diagnostic::Severity::Error,
        file: source.into(),
        origin,
        field_path: field.path.clone(),
        message,
        help: Some(help),
    }
}

fn describe_model_error<'s>(
    spec: &'s LearningSpec,
    error: &ModelError,
) -> (&'s FieldOrigin, String, String) {
    let law = &spec.origins.law;
    let other_laws = "use `law: norm_optimal` or `law: gradient`, which need no inverse of G";
    let lifted = match error {
        ModelError::Linearisation(e) => {
            let message = format!("`{}` needs the linearised model: {e}", spec.law.name());
            return (
                law,
                message,
                "check the controller and the trajectory".into(),
            );
        }
        ModelError::Lifted(e) => e,
    };
    match lifted {
        LiftedError::SingularDiagonalBlock {
            sample,
            joint,
            condition,
            limit,
        } => (
            law,
            format!(
                "`inverse` needs an invertible G, but its diagonal block C·B_k at sample {sample} \
                 is singular or ill-conditioned (condition number {condition:.3e}, limit \
                 {limit:.1e}): joint {} barely moves the output y = q + τ qd one sample later",
                joint + 1
            ),
            other_laws.into(),
        ),
        LiftedError::UnstableInverse {
            amplification,
            limit,
            samples,
        } => (
            law,
            format!(
                "`inverse` needs a stable inverse of G, but its zero dynamics grow by \
                 {amplification:.3e} over the {samples} samples of the trial (limit {limit:.1e}) \
                 with tau = {} s",
                spec.tau
            ),
            format!(
                "with y = q (tau 0) the sampling zero of the zero-order hold lies outside the \
                 unit circle: give `tau` > 0 (default {DEFAULT_TAU} s), or {other_laws}"
            ),
        ),
        LiftedError::DenseTooLarge {
            rows,
            cols,
            needed_mib,
            limit_mib,
            ..
        } => (
            &spec.origins.solver,
            format!(
                "`solver: dense` needs the {rows}×{cols} normal matrix GᵀQG + R, \
                 {needed_mib:.1} MiB, above the limit of {limit_mib:.0} MiB"
            ),
            "use `solver: riccati` (the same update in O(N) memory) or `solver: auto`".into(),
        ),
        other => {
            let text = other.to_string();
            let (message, help) = match text.split_once("\nhelp: ") {
                Some((m, h)) => (m.to_string(), h.to_string()),
                None => (text, "check the law's fields".to_string()),
            };
            (law, format!("`{}`: {message}", spec.law.name()), help)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lifted::synthetic::PdDoubleIntegrator;
    use robot::diagnostic::Origin;

    fn inverse_spec() -> LearningSpec {
        LearningSpec {
            law: Law::Inverse,
            origins: SpecOrigins {
                law: FieldOrigin {
                    path: "cases.1.learning.law".into(),
                    origin: Some(Origin::File {
                        line: Some(12),
                        column: Some(20),
                    }),
                },
                ..SpecOrigins::default()
            },
            ..LearningSpec::default()
        }
    }

    /// The lifted module counts joints from 0, experiment files from 1.
    #[test]
    fn a_singular_diagonal_block_names_the_law_field_and_the_joint_from_one() {
        let (a, mut b, c) = PdDoubleIntegrator::paper(3, 20, 0.0, 1).matrices();
        for row in 0..6 {
            b[7][(row, 1)] = 0.0;
        }
        let system = LtvSystem::new(&a, &b, &c).unwrap();
        let spec = inverse_spec();
        let error = lifted_operator(&spec, &system, &[1.0; 3], 1e-3).unwrap_err();
        let d = model_diagnostic(&spec, &ModelError::Lifted(error), "laws.yaml");
        assert_eq!(
            d.to_string(),
            "error: laws.yaml:12:20: cases.1.learning.law: `inverse` needs an invertible G, but \
             its diagonal block C·B_k at sample 7 is singular or ill-conditioned (condition \
             number inf, limit 1.0e12): joint 2 barely moves the output y = q + τ qd one \
             sample later\n  help: use `law: norm_optimal` or `law: gradient`, which need no \
             inverse of G"
        );
    }

    #[test]
    fn an_unstable_inverse_names_the_law_field_and_suggests_tau() {
        let system = PdDoubleIntegrator::paper(3, 400, 0.3, 5).system().unwrap();
        let spec = LearningSpec {
            tau: 0.0,
            ..inverse_spec()
        };
        let error = lifted_operator(&spec, &system, &[1.0; 3], 1e-3).unwrap_err();
        let text = model_diagnostic(&spec, &ModelError::Lifted(error), "laws.yaml").to_string();
        assert!(
            text.starts_with(
                "error: laws.yaml:12:20: cases.1.learning.law: `inverse` needs a stable \
                 inverse of G, but its zero dynamics grow by "
            ),
            "{text}"
        );
        assert!(
            text.ends_with(
                " over the 400 samples of the trial (limit 1.0e8) with tau = 0 s\n  help: with \
                 y = q (tau 0) the sampling zero of the zero-order hold lies outside the unit \
                 circle: give `tau` > 0 (default 0.05 s), or use `law: norm_optimal` or `law: \
                 gradient`, which need no inverse of G"
            ),
            "{text}"
        );
    }

    /// The operators this module adds are linear maps with their transposes:
    /// `⟨L e, w⟩ = ⟨e, Lᵀ w⟩`.
    #[test]
    fn the_law_operators_have_consistent_transposes() {
        let system = PdDoubleIntegrator::paper(2, 30, 0.2, 3).system().unwrap();
        let len = system.output_len();
        let e: Vec<f64> = (0..len).map(|i| ((i * 7 + 3) % 11) as f64 - 5.0).collect();
        let w: Vec<f64> = (0..len).map(|i| ((i * 5 + 1) % 13) as f64 - 6.0).collect();
        for law in [
            Law::Heuristic(LearningLaw::PType),
            Law::Heuristic(LearningLaw::PdType {
                proportional: vec![0.3, 0.7],
            }),
            Law::Gradient {
                output: vec![1.0, 2.0],
            },
            Law::NormOptimal {
                output: vec![1.0, 1.0],
                input: vec![1e-6, 1e-6],
                solver: Solver::Riccati,
            },
        ] {
            let spec = LearningSpec {
                law,
                lead: 2,
                q_filter: Some(QFilter {
                    cutoff_hz: 40.0,
                    order: 1,
                }),
                ..LearningSpec::default()
            };
            let op = lifted_operator(&spec, &system, &[0.5, 2.0], 1e-3).unwrap();
            let (mut le, mut ltw) = (vec![0.0; len], vec![0.0; len]);
            op.operator.apply(&e, &mut le);
            op.operator.apply_transpose(&w, &mut ltw);
            let lhs: f64 = le.iter().zip(&w).map(|(a, b)| a * b).sum();
            let rhs: f64 = e.iter().zip(&ltw).map(|(a, b)| a * b).sum();
            assert!(
                (lhs - rhs).abs() <= 1e-9 * lhs.abs().max(1e-12),
                "{spec}: {lhs} {rhs}"
            );
        }
    }

    /// `p` reads the error of the sample its update acts at: a one-sample delay, `e_0 = 0`.
    #[test]
    fn the_p_law_is_a_one_sample_delay_scaled_per_joint() {
        let system = PdDoubleIntegrator::paper(2, 4, 0.0, 1).system().unwrap();
        let spec = LearningSpec {
            law: Law::Heuristic(LearningLaw::PType),
            ..LearningSpec::default()
        };
        let op = lifted_operator(&spec, &system, &[2.0, 3.0], 1e-3).unwrap();
        assert_eq!(op.surrogate, None);
        let du = op
            .operator
            .update(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0])
            .unwrap();
        assert_eq!(du, [0.0, 0.0, 2.0, 6.0, 6.0, 12.0, 10.0, 18.0]);
        assert_eq!(
            law_output(&spec, 2),
            [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
        );
        let sign_d = LearningSpec::default();
        let op = lifted_operator(&sign_d, &system, &[1.0, 1.0], 1e-3).unwrap();
        assert_eq!(op.surrogate, Some("D-type surrogate of sign-D"));
    }

    /// A gradient law keeps its self-adjoint form with a step per joint (`G B Gᵀ Q` is
    /// `Q`-self-adjoint for any diagonal `B`), a norm-optimal one only with one step for
    /// all joints; the certificate of eq. (3.49) then brackets the dense spectral radius.
    #[test]
    fn per_joint_steps_keep_the_gradient_law_self_adjoint() {
        use crate::lifted::{certify, CertificateOptions, Method, SelfAdjointKind, Strategy};
        // y = q + 0.05 qd at 10 ms: G has a stable inverse, so eq. (3.49) applies
        let system = PdDoubleIntegrator {
            dt: 0.01,
            velocity_output: 0.05,
            ..PdDoubleIntegrator::paper(3, 120, 0.3, 7)
        }
        .system()
        .unwrap();
        let gradient = LearningSpec {
            law: Law::Gradient {
                output: vec![1.0, 2.0, 0.5],
            },
            ..LearningSpec::default()
        };
        let norm_optimal = LearningSpec {
            law: Law::NormOptimal {
                output: vec![1.0; 3],
                input: vec![1e-6; 3],
                solver: Solver::Riccati,
            },
            ..LearningSpec::default()
        };
        let unequal = [40.0, 90.0, 25.0];
        let op = lifted_operator(&gradient, &system, &unequal, 1e-3).unwrap();
        let form = op.operator.self_adjoint().unwrap();
        assert_eq!(
            form.kind,
            SelfAdjointKind::Gradient {
                steps: unequal.to_vec()
            }
        );
        let scaled = lifted_operator(&norm_optimal, &system, &[0.5; 3], 1e-3).unwrap();
        assert!(matches!(
            scaled.operator.self_adjoint().unwrap().kind,
            SelfAdjointKind::NormOptimal { step, .. } if step == 0.5
        ));
        let unequal_norm_optimal = lifted_operator(&norm_optimal, &system, &unequal, 1e-3).unwrap();
        assert_eq!(unequal_norm_optimal.operator.self_adjoint(), None);
        let options = |strategy| CertificateOptions {
            strategy,
            ..CertificateOptions::default()
        };
        for law in [&op, &scaled] {
            let dense = certify(&system, law.operator.as_ref(), &options(Strategy::Dense)).unwrap();
            let iterative = certify(
                &system,
                law.operator.as_ref(),
                &options(Strategy::MatrixFree),
            )
            .unwrap();
            let (rho, estimate) = (dense.spectral_radius.value, iterative.spectral_radius);
            assert_eq!(estimate.method, Method::LanczosOnInverse);
            assert!(
                estimate.value <= rho + 1e-10 && rho <= estimate.upper_bound + 1e-10,
                "dense {rho}, iterative {estimate:?}"
            );
        }
    }
}
