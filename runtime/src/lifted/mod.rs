//! The lifted trial system and model-based learning laws with convergence certificates
//! (docs/method.md §3.13).
//!
//! Conventions (eqs. (3.16)–(3.17)): a trial's exact linearisation is the linear
//! time-varying system `x_0 = 0`, `x_{k+1} = A_k x_k + B_k u_k`, `y_{k+1} = C x_{k+1}`
//! for the control samples `k = 0..N−1` (`A_k` `s×s`, `B_k` `s×m`, `C` `p×s`). The
//! lifted map `G` takes `u = (u_0..u_{N−1})` to `y = (y_1..y_N)`; vectors are stacked
//! sample-major (`u[k·m + i]` is input `i` at sample `k`; `y[k·p + i]` is output `i` at
//! sample `k+1`). `G` is block lower-triangular with the diagonal blocks `C B_k`, and
//! from trial to trial the error changes as `e^{k+1} ≈ e^k − G Δu`.
//!
//! - [`system`]: [`LtvSystem`], `G` dense and matrix-free (forward and adjoint passes);
//! - [`laws`]: the [`LearningOperator`] trait, the gradient, inverse and D-type laws and
//!   dense given laws;
//! - [`norm_optimal`]: norm-optimal ILC, dense (Cholesky) and by the Riccati form;
//! - [`shaping`]: the zero-phase q-filter and the lead;
//! - [`certificate`]: spectral radius and induced norm of `I − G L` (with `spectrum`: the
//!   spectral radius of self-adjoint laws through `‖A⁻¹‖₂`);
//! - [`synthetic`]: PD-controlled double integrators with seeded time-varying coupling,
//!   for tests and benchmarks.

pub mod certificate;
mod error;
mod kernels;
mod lanczos;
pub mod laws;
pub mod norm_optimal;
pub mod shaping;
mod spectrum;
pub mod synthetic;
pub mod system;

pub use certificate::{
    certify, certify_each, induced_norm, spectral_radius, Certificate, CertificateOptions,
    ErrorMap, Estimate, Method, Strategy,
};
pub use error::LiftedError;
pub use laws::{
    DType, DenseLaw, Gradient, Inverse, LearningOperator, SelfAdjointForm, SelfAdjointKind,
    INVERSE_AMPLIFICATION_LIMIT, INVERSE_CONDITION_LIMIT,
};
pub use norm_optimal::{normal_matrix, NormOptimalDense, NormOptimalRiccati, Weights};
pub use shaping::{shape_update, Lead, Shaped, ZeroPhaseLowPass};
pub use system::{LtvSystem, DEFAULT_DENSE_LIMIT_BYTES};
