//! Errors of the lifted-system module (docs/method.md §3.13).

use thiserror::Error;

/// Bad input to the lifted-system computations: each message says what was expected and
/// ends with a `help:` line where there is something to do about it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LiftedError {
    /// The trial has no control samples.
    #[error("the lifted system needs at least one control sample, found none")]
    EmptyHorizon,
    /// A Jacobian block has the wrong shape.
    #[error(
        "{what} at sample {sample} is {found_rows}×{found_cols}, expected \
         {expected_rows}×{expected_cols}"
    )]
    Shape {
        /// Which matrix (`A_k`, `B_k` or `C`).
        what: &'static str,
        /// The sample `k` of the block.
        sample: usize,
        /// The rows the system needs.
        expected_rows: usize,
        /// The columns the system needs.
        expected_cols: usize,
        /// The rows given.
        found_rows: usize,
        /// The columns given.
        found_cols: usize,
    },
    /// A Jacobian entry is NaN or infinite.
    #[error(
        "{what} at sample {sample} has a non-finite entry ({value}) at row {row}, column {col}"
    )]
    NotFinite {
        /// Which matrix (`A_k`, `B_k` or `C`).
        what: &'static str,
        /// The sample `k` of the block.
        sample: usize,
        /// Row of the entry in its block.
        row: usize,
        /// Column of the entry in its block.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// A vector or data slice has the wrong length.
    #[error("{what} has {found} values, expected {expected}")]
    Length {
        /// Which vector or data slice.
        what: &'static str,
        /// The length needed.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A weight is negative or not finite.
    #[error(
        "{which} weight of joint {joint} is {value}, expected a finite number ≥ 0\n\
         help: weights are per joint and may be zero but not negative"
    )]
    Weight {
        /// Which weights: `output` (Q), `input` (R) or the D-type gains.
        which: &'static str,
        /// The joint, counted from 0.
        joint: usize,
        /// The weight given.
        value: f64,
    },
    /// A scalar parameter is out of range.
    #[error("{what} is {value}, expected {expected}")]
    Parameter {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The range it must lie in.
        expected: &'static str,
    },
    /// The q-filter's cutoff is at or above the Nyquist frequency.
    #[error(
        "q_filter cutoff {cutoff_hz} Hz is at or above the Nyquist frequency {nyquist_hz} Hz \
         (dt = {dt} s)\nhelp: choose a cutoff below 1/(2 dt), typically well below it"
    )]
    CutoffAboveNyquist {
        /// The cutoff given, in Hz.
        cutoff_hz: f64,
        /// The Nyquist frequency `1/(2 dt)`, in Hz.
        nyquist_hz: f64,
        /// The sample time, in s.
        dt: f64,
    },
    /// The q-filter's order is not supported.
    #[error("q_filter order {order} is not supported, expected 1 or 2")]
    FilterOrder {
        /// The order given.
        order: usize,
    },
    /// The lead does not fit in the trial.
    #[error("lead of {lead} samples does not fit a trial of {samples} control samples\nhelp: the lead must be shorter than the trial")]
    LeadTooLong {
        /// The lead given, in samples.
        lead: usize,
        /// The trial's control samples.
        samples: usize,
    },
    /// The inverse law needs as many inputs as outputs.
    #[error(
        "the inverse law needs as many inputs as outputs, the system has {inputs} inputs and \
         {outputs} outputs"
    )]
    NotSquare {
        /// Inputs per sample (`m`).
        inputs: usize,
        /// Outputs per sample (`p`).
        outputs: usize,
    },
    /// A diagonal block `C B_k` of `G` is singular or too ill-conditioned to invert.
    #[error(
        "diagonal block C·B_k of G at sample {sample} is singular or ill-conditioned \
         (condition number {condition:.3e}, limit {limit:.1e}); input joint {joint} barely \
         moves the outputs one sample later\nhelp: the inverse law needs every input to act \
         on the outputs within one sample; use the norm-optimal or gradient law instead"
    )]
    SingularDiagonalBlock {
        /// The sample `k` of the block.
        sample: usize,
        /// The input joint (counted from 0) that barely acts on the outputs.
        joint: usize,
        /// The block's condition number.
        condition: f64,
        /// The largest condition number accepted.
        limit: f64,
    },
    /// The inverse of `G` is numerically unstable (a zero of the trial system outside the
    /// unit circle).
    #[error(
        "the inverse of G is unstable: its zero dynamics grow by {amplification:.3e} over the \
         {samples} samples of the trial (limit {limit:.1e})\nhelp: the outputs have a \
         sampling zero outside the unit circle (usual for y = q under zero-order hold); use \
         the norm-optimal or gradient law, or an output with relative degree one"
    )]
    UnstableInverse {
        /// How much the zero dynamics grow over the trial.
        amplification: f64,
        /// The largest growth accepted.
        limit: f64,
        /// The trial's control samples.
        samples: usize,
    },
    /// A dense matrix would exceed the memory limit.
    #[error(
        "the dense {what} would be {rows}×{cols} and need {needed_mib:.1} MiB, above the \
         limit of {limit_mib:.1} MiB\nhelp: use the matrix-free path ({alternative}) or raise \
         the limit"
    )]
    DenseTooLarge {
        /// Which matrix.
        what: &'static str,
        /// Its rows.
        rows: usize,
        /// Its columns.
        cols: usize,
        /// The memory it would need, in MiB.
        needed_mib: f64,
        /// The memory limit, in MiB.
        limit_mib: f64,
        /// The matrix-free type to use instead.
        alternative: &'static str,
    },
    /// `GᵀQG + R` (or a per-sample block of the Riccati recursion) is not positive definite.
    #[error(
        "{what} is not positive definite\nhelp: give every input joint a positive weight \
         (input weight r > 0), or outputs that every input reaches"
    )]
    NotPositiveDefinite {
        /// Which matrix.
        what: String,
    },
    /// A decomposition or an iteration did not converge.
    #[error("{what} did not converge\nhelp: {help}")]
    NotConverged {
        /// Which decomposition or iteration.
        what: String,
        /// What to do about it.
        help: &'static str,
    },
}
