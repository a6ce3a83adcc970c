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
        what: &'static str,
        sample: usize,
        expected_rows: usize,
        expected_cols: usize,
        found_rows: usize,
        found_cols: usize,
    },
    /// A Jacobian entry is NaN or infinite.
    #[error(
        "{what} at sample {sample} has a non-finite entry ({value}) at row {row}, column {col}"
    )]
    NotFinite {
        what: &'static str,
        sample: usize,
        row: usize,
        col: usize,
        value: f64,
    },
    /// A vector or data slice has the wrong length.
    #[error("{what} has {found} values, expected {expected}")]
    Length {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    /// A weight is negative or not finite.
    #[error(
        "{which} weight of joint {joint} is {value}, expected a finite number ≥ 0\n\
         help: weights are per joint and may be zero but not negative"
    )]
    Weight {
        which: &'static str,
        joint: usize,
        value: f64,
    },
    /// A scalar parameter is out of range.
    #[error("{what} is {value}, expected {expected}")]
    Parameter {
        what: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// The q-filter's cutoff is at or above the Nyquist frequency.
    #[error(
        "q_filter cutoff {cutoff_hz} Hz is at or above the Nyquist frequency {nyquist_hz} Hz \
         (dt = {dt} s)\nhelp: choose a cutoff below 1/(2 dt), typically well below it"
    )]
    CutoffAboveNyquist {
        cutoff_hz: f64,
        nyquist_hz: f64,
        dt: f64,
    },
    /// The q-filter's order is not supported.
    #[error("q_filter order {order} is not supported, expected 1 or 2")]
    FilterOrder { order: usize },
    /// The lead does not fit in the trial.
    #[error("lead of {lead} samples does not fit a trial of {samples} control samples\nhelp: the lead must be shorter than the trial")]
    LeadTooLong { lead: usize, samples: usize },
    /// The inverse law needs as many inputs as outputs.
    #[error(
        "the inverse law needs as many inputs as outputs, the system has {inputs} inputs and \
         {outputs} outputs"
    )]
    NotSquare { inputs: usize, outputs: usize },
    /// A diagonal block `C B_k` of `G` is singular or too ill-conditioned to invert.
    #[error(
        "diagonal block C·B_k of G at sample {sample} is singular or ill-conditioned \
         (condition number {condition:.3e}, limit {limit:.1e}); input joint {joint} barely \
         moves the outputs one sample later\nhelp: the inverse law needs every input to act \
         on the outputs within one sample; use the norm-optimal or gradient law instead"
    )]
    SingularDiagonalBlock {
        sample: usize,
        joint: usize,
        condition: f64,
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
        amplification: f64,
        limit: f64,
        samples: usize,
    },
    /// A dense matrix would exceed the memory limit.
    #[error(
        "the dense {what} would be {rows}×{cols} and need {needed_mib:.1} MiB, above the \
         limit of {limit_mib:.1} MiB\nhelp: use the matrix-free path ({alternative}) or raise \
         the limit"
    )]
    DenseTooLarge {
        what: &'static str,
        rows: usize,
        cols: usize,
        needed_mib: f64,
        limit_mib: f64,
        alternative: &'static str,
    },
    /// `GᵀQG + R` (or a per-sample block of the Riccati recursion) is not positive definite.
    #[error(
        "{what} is not positive definite\nhelp: give every input joint a positive weight \
         (input weight r > 0), or outputs that every input reaches"
    )]
    NotPositiveDefinite { what: String },
    /// A decomposition or an iteration did not converge.
    #[error("{what} did not converge\nhelp: {help}")]
    NotConverged { what: String, help: &'static str },
}
