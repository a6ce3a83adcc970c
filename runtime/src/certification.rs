//! Certificates of a run (docs/method.md §3.15, eqs. (3.42)–(3.45)): for every case,
//! the convergence certificates of §3.13.6 of the case's learning law at the gains of
//! trial 1, on the exact linearisation of the trial (§4.10) along the desired motion
//! (the runner computes them beside the case's later trials).
//!
//! - **nominal** (3.42): the law's operator `L` and `G` both from the nominal model,
//!   `T = I − G_N L` — what the learning can know;
//! - **robust** (3.43)–(3.44): the same `L` (built on the nominal model: the law never
//!   knows the plant) against the `G_p` of every plant `p` of the experiment's
//!   uncertainty set (`uncertainty.set`), `T_p = I − G_p L`; the worst `ρ` and the
//!   worst `‖·‖₂` over the set and the plant that attains each;
//! - **plant (simulation only)** (3.45): the same against the simulated plant's own
//!   `G` (`plant::true_params`), a diagnostic that no learning law ever uses.
//!
//! Every plant is linearised at the same operating points, the desired motion with
//! the nominal feed-forward ([`OperatingPoint::along_desired`]), with the controller
//! on the nominal model and the plant's parameters in the integrated step. The
//! plants of the set are drawn before any work from a ChaCha8 stream of the
//! experiment's seed (or gridded), evaluated in parallel and reduced in their order,
//! so the numbers do not depend on the thread count.

use crate::law::{law_output, lifted_operator, LearningSpec};
use crate::lifted::{
    certify_each, CertificateOptions, Estimate, LearningOperator, LiftedError, LtvSystem, Method,
};
use crate::linearise::{linearise, ClosedLoopLinearisation, OperatingPoint};
use crate::trajectory::JointTrajectory;
use crate::trial::TrialSettings;
use generated::{Params, RobotModel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::OnceLock;

/// Whether a run computes its cases' certificates (`certificates` in experiment files).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CertificateMode {
    /// Every case, before its trial 1 (the default).
    #[default]
    Auto,
    /// None (a run that does not need them saves their time).
    Off,
}

impl CertificateMode {
    /// The names of experiment files, in the order of the variants.
    pub const NAMES: [&'static str; 2] = ["auto", "off"];

    /// Name used in experiment files.
    pub fn name(self) -> &'static str {
        match self {
            CertificateMode::Auto => Self::NAMES[0],
            CertificateMode::Off => Self::NAMES[1],
        }
    }
}

/// The ChaCha8 stream of the experiment's seed that draws the plants of the
/// uncertainty set (the swarm uses stream 0).
pub const UNCERTAINTY_SET_STREAM: u64 = 0x5e7;

/// A closed range `[low, high]` of mass factors, `0 < low ≤ high`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaleRange {
    /// The smallest factor.
    pub low: f64,
    /// The largest factor.
    pub high: f64,
}

/// The mass factors of the set's plants: one range shared by all links (every link
/// scaled by the same factor), or one range per link.
#[derive(Clone, Debug, PartialEq)]
pub enum MassScaleRanges {
    /// One factor for all links, from this range.
    Shared(ScaleRange),
    /// Link `i`'s factor from range `i`.
    PerLink(Vec<ScaleRange>),
}

/// How the plants of the set are chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SetSampling {
    /// `samples` plants drawn uniformly from the box (seeded).
    Random {
        /// How many plants.
        samples: usize,
    },
    /// Every combination of `points` equally spaced factors per range, the ends
    /// included (one point for a range with `low = high`).
    Grid {
        /// Points per range.
        points: usize,
    },
}

/// The experiment's uncertainty set (`uncertainty.set`): the plants the robust
/// certificate is the worst case over. Each is the nominal robot with every link's
/// mass and central inertia scaled (as `uncertainty.mass_scale` does; no payload).
#[derive(Clone, Debug, PartialEq)]
pub struct UncertaintySet {
    /// The box of mass factors.
    pub mass_scale: MassScaleRanges,
    /// Drawn or gridded.
    pub sampling: SetSampling,
}

impl UncertaintySet {
    /// The ranges per link of a robot with `dof` links.
    fn ranges(&self, dof: usize) -> Vec<ScaleRange> {
        match &self.mass_scale {
            MassScaleRanges::Shared(r) => vec![*r],
            MassScaleRanges::PerLink(r) => {
                debug_assert_eq!(r.len(), dof);
                r.clone()
            }
        }
    }

    /// How many plants the set has (for the limit checked when the file is read).
    pub fn plant_count(&self) -> u64 {
        match self.sampling {
            SetSampling::Random { samples } => samples as u64,
            SetSampling::Grid { points } => {
                let ranges = match &self.mass_scale {
                    MassScaleRanges::Shared(r) => std::slice::from_ref(r),
                    MassScaleRanges::PerLink(r) => r.as_slice(),
                };
                ranges
                    .iter()
                    .map(|r| if r.low == r.high { 1 } else { points as u64 })
                    .fold(1u64, u64::saturating_mul)
            }
        }
    }

    /// The mass factors of every plant, `dof` per plant, in a fixed order: drawn from
    /// [`UNCERTAINTY_SET_STREAM`] of `seed`, or the grid with the first link's factor
    /// varying slowest.
    pub fn plants(&self, dof: usize, seed: u64) -> Vec<Vec<f64>> {
        let ranges = self.ranges(dof);
        let per_plant: Vec<Vec<f64>> = match self.sampling {
            SetSampling::Random { samples } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(UNCERTAINTY_SET_STREAM);
                (0..samples)
                    .map(|_| {
                        ranges
                            .iter()
                            .map(|r| r.low + (r.high - r.low) * rng.random::<f64>())
                            .collect()
                    })
                    .collect()
            }
            SetSampling::Grid { points } => {
                let axes: Vec<Vec<f64>> = ranges.iter().map(|r| grid_axis(*r, points)).collect();
                let mut plants = vec![Vec::new()];
                for axis in &axes {
                    plants = plants
                        .into_iter()
                        .flat_map(|p| {
                            axis.iter().map(move |&x| {
                                let mut q = p.clone();
                                q.push(x);
                                q
                            })
                        })
                        .collect();
                }
                plants
            }
        };
        match self.mass_scale {
            MassScaleRanges::Shared(_) => per_plant.into_iter().map(|p| vec![p[0]; dof]).collect(),
            MassScaleRanges::PerLink(_) => per_plant,
        }
    }

    /// `random` or `grid`.
    pub fn sampling_name(&self) -> &'static str {
        match self.sampling {
            SetSampling::Random { .. } => "random",
            SetSampling::Grid { .. } => "grid",
        }
    }
}

fn grid_axis(range: ScaleRange, points: usize) -> Vec<f64> {
    if range.low == range.high || points < 2 {
        return vec![range.low];
    }
    let step = (range.high - range.low) / (points - 1) as f64;
    (0..points)
        .map(|i| {
            if i + 1 == points {
                range.high
            } else {
                range.low + step * i as f64
            }
        })
        .collect()
}

/// One certified number, or why it could not be computed.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Quantity {
    /// The value and how it was obtained.
    Value {
        /// `ρ(T)` or `‖T‖₂`: exact to rounding for the exact and dense methods; for the
        /// Lanczos iteration a lower bound (docs/method.md §3.13.6).
        value: f64,
        /// An upper bound on the true value: `value` itself for the exact and dense
        /// methods, the bound (3.47) for the Lanczos iteration, the Ritz value plus its
        /// residual for Krylov–Schur; infinite (`null` in JSON) when an iteration stopped
        /// as soon as its lower bound passed 1, before (3.47) bounded anything.
        upper_bound: f64,
        /// `diagonal_blocks`, `dense_eigenvalues`, `dense_singular_values`,
        /// `krylov_schur`, `lanczos_bidiagonalisation`, `lanczos_on_inverse` (the
        /// spectral radius of a gradient or norm-optimal law, docs/method.md eq. (3.49))
        /// or `norm_bound` (a spectral radius
        /// bounded by the norm: `value` is 0, only `upper_bound` is known).
        method: &'static str,
    },
    /// The computation failed (a linearisation that failed, a law without a linear
    /// operator, an iteration that did not converge).
    Failed {
        /// The reason.
        error: String,
    },
}

impl Quantity {
    /// The value, if it was computed.
    pub fn value(&self) -> Option<f64> {
        match self {
            Quantity::Value { value, .. } => Some(*value),
            Quantity::Failed { .. } => None,
        }
    }

    /// The upper bound, if the number was computed: below 1, it is certified.
    pub fn upper_bound(&self) -> Option<f64> {
        match self {
            Quantity::Value { upper_bound, .. } => Some(*upper_bound),
            Quantity::Failed { .. } => None,
        }
    }

    fn from_estimate(estimate: Result<Estimate, LiftedError>) -> Self {
        match estimate {
            Ok(e) => Quantity::Value {
                value: e.value,
                upper_bound: e.upper_bound,
                method: method_name(e.method),
            },
            Err(e) => Quantity::Failed {
                error: e.to_string(),
            },
        }
    }

    /// Whether the bounds straddle 1: the number decides neither way.
    pub fn undecided(&self) -> bool {
        matches!(self, Quantity::Value { value, upper_bound, .. } if *value < 1.0 && *upper_bound >= 1.0)
    }

    /// `0.999975 (diagonal blocks)`, `0.61387 to 0.61585 (lanczos
    /// bidiagonalisation)`, `0.99999994 to 0.99999994 (lanczos on inverse: 1 - upper
    /// bound = 6.2647e-8)` (below 1 by less than eight decimals show), `0.99999996 to
    /// 1.002 (lanczos bidiagonalisation: undecided, the bounds straddle 1)`, `at least
    /// 15.7 (…: above 1)`, `at most 0.93 (by the 2-norm)` (a spectral radius bounded by
    /// the norm), `undecided (…)` (neither converged nor bounded), or `not computed:
    /// REASON`.
    pub fn describe(&self) -> String {
        let (value, upper_bound, method) = match self {
            Quantity::Value {
                value,
                upper_bound,
                method,
            } => (*value, *upper_bound, *method),
            Quantity::Failed { error } => return format!("not computed: {error}"),
        };
        let bound_only = method == method_name(Method::NormBound);
        let method = method.replace('_', " ");
        if bound_only {
            return if !upper_bound.is_finite() {
                "undecided (Krylov-Schur did not converge, and the 2-norm exceeds 1)".to_string()
            } else if upper_bound < 1.0 {
                format!("at most {upper_bound:.8} (by the 2-norm)")
            } else {
                format!("at most {upper_bound:.8} (by the 2-norm: undecided)")
            };
        }
        if !upper_bound.is_finite() {
            // the iteration stopped as soon as its lower bound passed 1
            return format!("at least {value:.8} ({method}: above 1)");
        }
        if upper_bound == value {
            return format!("{value:.8} ({method})");
        }
        let remark = if self.undecided() {
            ": undecided, the bounds straddle 1".to_string()
        } else if upper_bound < 1.0 && 1.0 - upper_bound < 1e-4 {
            // eight decimals do not show how far below 1
            format!(": 1 - upper bound = {:.4e}", 1.0 - upper_bound)
        } else {
            String::new()
        };
        format!("{value:.8} to {upper_bound:.8} ({method}{remark})")
    }
}

fn method_name(method: Method) -> &'static str {
    match method {
        Method::DiagonalBlocks => "diagonal_blocks",
        Method::DenseEigenvalues => "dense_eigenvalues",
        Method::DenseSingularValues => "dense_singular_values",
        Method::KrylovSchur => "krylov_schur",
        Method::NormBound => "norm_bound",
        Method::LanczosOnInverse => "lanczos_on_inverse",
        Method::LanczosBidiagonalisation => "lanczos_bidiagonalisation",
    }
}

/// `ρ(T)` and `‖T‖₂` of one error map `T` (eqs. (3.34)–(3.35)).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Numbers {
    /// `ρ(T)`: below 1, the error converges on the linear model.
    pub spectral_radius: Quantity,
    /// `‖T‖₂`: below 1, `‖e‖₂` on the law's output decreases in every trial on the
    /// linear model.
    pub norm: Quantity,
}

impl Numbers {
    fn failed(error: &str) -> Self {
        let failed = Quantity::Failed {
            error: error.to_string(),
        };
        Numbers {
            spectral_radius: failed.clone(),
            norm: failed,
        }
    }
}

/// One plant of the uncertainty set and its numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlantNumbers {
    /// The plant's mass factor per link.
    pub mass_scale: Vec<f64>,
    /// `ρ` and `‖·‖₂` of `I − G_p L`.
    #[serde(flatten)]
    pub numbers: Numbers,
}

/// The worst case of one number over the set: the largest value (for an iterative
/// method, of its lower bounds), the largest upper bound (below 1: certified for every
/// plant of the set) and the plant that has that upper bound.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Worst {
    /// The largest value.
    pub value: f64,
    /// The largest upper bound.
    pub upper_bound: f64,
    /// The mass factors of the first plant (in the set's order) with the largest upper
    /// bound.
    pub mass_scale: Vec<f64>,
}

/// The robust certificate (eqs. (3.43)–(3.44)): the worst case over the uncertainty
/// set.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustCertificate {
    /// `random` or `grid`.
    pub sampling: &'static str,
    /// The number of plants.
    pub plants: usize,
    /// The largest `ρ` over the plants whose `ρ` was computed (`None` if none was).
    pub worst_spectral_radius: Option<Worst>,
    /// The largest `‖·‖₂` over the plants whose norm was computed.
    pub worst_norm: Option<Worst>,
    /// Plants for which a number could not be computed.
    pub failures: usize,
    /// Every plant, in the set's order.
    pub samples: Vec<PlantNumbers>,
}

impl RobustCertificate {
    fn from_samples(sampling: &'static str, samples: Vec<PlantNumbers>) -> Self {
        let worst = |pick: fn(&Numbers) -> &Quantity| {
            let mut worst: Option<Worst> = None;
            for s in &samples {
                let Quantity::Value {
                    value, upper_bound, ..
                } = *pick(&s.numbers)
                else {
                    continue;
                };
                match &mut worst {
                    None => {
                        worst = Some(Worst {
                            value,
                            upper_bound,
                            mass_scale: s.mass_scale.clone(),
                        })
                    }
                    Some(w) => {
                        w.value = w.value.max(value);
                        if upper_bound > w.upper_bound {
                            w.upper_bound = upper_bound;
                            w.mass_scale = s.mass_scale.clone();
                        }
                    }
                }
            }
            worst
        };
        let failures = samples
            .iter()
            .filter(|s| {
                s.numbers.spectral_radius.value().is_none() || s.numbers.norm.value().is_none()
            })
            .count();
        RobustCertificate {
            sampling,
            plants: samples.len(),
            worst_spectral_radius: worst(|n| &n.spectral_radius),
            worst_norm: worst(|n| &n.norm),
            failures,
            samples,
        }
    }
}

/// Which gains a case's certificates are for.
pub const CONSTANT_GAINS: &str = "the case's gains";
/// The gains of a PSO case's certificates: the swarm's choice for trial 1.
pub const TRIAL_ONE_GAINS: &str = "at trial 1's gains";

/// The certificates of one case (docs/method.md §3.15).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseCertificates {
    /// `C` of the output `y = C x` the law reads, row-major (`p × 2n`; `[I 0]`: `q`).
    pub output: Vec<f64>,
    /// The linear law certified in place of a nonlinear one (sign-D: `D-type
    /// surrogate`), `None` when the law itself is linear.
    pub surrogate: Option<&'static str>,
    /// The learning gains `diag(M)` certified.
    pub gains: Vec<f64>,
    /// Which gains they are: [`CONSTANT_GAINS`] or [`TRIAL_ONE_GAINS`].
    pub gains_source: &'static str,
    /// `T = I − G_N L` on the nominal model (3.42).
    pub nominal: Numbers,
    /// The worst case over `uncertainty.set` (3.43)–(3.44), when the experiment has one.
    pub robust: Option<RobustCertificate>,
    /// `T = I − G_plant L` with the simulated plant (3.45): simulation only.
    pub plant: Numbers,
}

impl CaseCertificates {
    /// Whether `output` is `C = [I 0]` (the law reads `q`).
    pub fn reads_positions(&self, dof: usize) -> bool {
        self.output == position_output(dof)
    }

    /// The certificates as lines of the run's table (a robot with `dof` joints).
    pub fn table(&self, dof: usize) -> String {
        let output = if self.reads_positions(dof) {
            "y = q".to_string()
        } else {
            "y = C x (C in summary.json)".to_string()
        };
        let law = match self.surrogate {
            Some(surrogate) => format!("its {surrogate}"),
            None => "the law".to_string(),
        };
        let gains: Vec<String> = self.gains.iter().map(|g| format!("{g:.5}")).collect();
        let mut out = format!(
            "certificates of {law} on {output}, {} [{}] (T = I - G L; rho < 1: converges, ||T||_2 < 1: monotone, on the linear model):\n",
            self.gains_source,
            gains.join(", ")
        );
        let mut line = |what: &str, numbers: &Numbers| {
            out.push_str(&format!(
                "  {what:<26} rho {}   ||T||_2 {}\n",
                numbers.spectral_radius.describe(),
                numbers.norm.describe()
            ));
        };
        line("nominal", &self.nominal);
        line("plant (simulation only)", &self.plant);
        if let Some(robust) = &self.robust {
            let worst = |w: &Option<Worst>| match w {
                Some(w) => {
                    let scale: Vec<String> =
                        w.mass_scale.iter().map(|x| format!("{x:.4}")).collect();
                    let value = if !w.upper_bound.is_finite() {
                        format!("at least {:.8}, unbounded", w.value)
                    } else if w.upper_bound == w.value {
                        format!("{:.8}", w.value)
                    } else {
                        format!("{:.8} to {:.8}", w.value, w.upper_bound)
                    };
                    format!("{value} at mass scale [{}]", scale.join(", "))
                }
                None => "not computed".to_string(),
            };
            out.push_str(&format!(
                "  {:<26} rho {}   ||T||_2 {}\n",
                format!("robust ({} {} plants)", robust.plants, robust.sampling),
                worst(&robust.worst_spectral_radius),
                worst(&robust.worst_norm)
            ));
            if robust.failures > 0 {
                out.push_str(&format!(
                    "  ({} of the {} plants could not be certified)\n",
                    robust.failures, robust.plants
                ));
            }
        }
        out
    }
}

/// `C = [I 0]`, row-major `n × 2n`: the output `y = q`.
pub fn position_output(dof: usize) -> Vec<f64> {
    crate::law::output_matrix(dof, 0.0)
}

/// The closed loop of a run: the controller on the nominal model, the trial's
/// settings, the desired motion and the operating points along it.
struct ClosedLoop<'a, R, const N: usize> {
    nominal: Params<f64, N>,
    settings: &'a TrialSettings<N>,
    trajectory: &'a JointTrajectory<N>,
    points: Vec<OperatingPoint<N>>,
    robot: std::marker::PhantomData<fn() -> R>,
}

impl<R: RobotModel<N>, const N: usize> ClosedLoop<'_, R, N> {
    /// The closed loop with `robot` integrated, linearised along the desired motion.
    fn linearised(&self, robot: &Params<f64, N>) -> Result<ClosedLoopLinearisation, String> {
        linearise::<R, N>(
            &self.nominal,
            robot,
            self.settings,
            self.trajectory,
            &self.points,
        )
        .map_err(|e| format!("linearisation: {e}"))
    }
}

/// The certificates of every case of one run on robot `R`: the nominal and the
/// plant's linearisations are computed once, when first needed, and shared by the
/// cases.
pub struct Certifier<'a, R, const N: usize> {
    closed_loop: ClosedLoop<'a, R, N>,
    plant: Params<f64, N>,
    set: Option<&'a UncertaintySet>,
    seed: u64,
    options: CertificateOptions,
    nominal_lin: OnceLock<Result<ClosedLoopLinearisation, String>>,
    plant_lin: OnceLock<Result<ClosedLoopLinearisation, String>>,
}

impl<'a, R: RobotModel<N>, const N: usize> Certifier<'a, R, N> {
    /// The certifier of a run: the nominal model, the simulated plant, the trial's
    /// settings and desired motion, the uncertainty set and the experiment's seed.
    pub fn new(
        nominal: Params<f64, N>,
        plant: Params<f64, N>,
        settings: &'a TrialSettings<N>,
        trajectory: &'a JointTrajectory<N>,
        set: Option<&'a UncertaintySet>,
        seed: u64,
    ) -> Self {
        let points = OperatingPoint::along_desired::<R>(
            trajectory,
            settings.intervals,
            settings.control,
            &nominal,
        );
        Certifier {
            closed_loop: ClosedLoop {
                nominal,
                settings,
                trajectory,
                points,
                robot: std::marker::PhantomData,
            },
            plant,
            set,
            seed,
            options: CertificateOptions::default(),
            nominal_lin: OnceLock::new(),
            plant_lin: OnceLock::new(),
        }
    }

    /// The lifted system on `output` of the closed loop with plant `params`, whose
    /// linearisation is computed once, into `cache`.
    fn lifted_system(
        &self,
        cache: &OnceLock<Result<ClosedLoopLinearisation, String>>,
        params: &Params<f64, N>,
        output: &[f64],
    ) -> Result<LtvSystem, String> {
        cache
            .get_or_init(|| self.closed_loop.linearised(params))
            .as_ref()
            .map_err(Clone::clone)
            .and_then(|l| system(l, output))
    }

    /// The certificates of the law of `spec` at `gains` (`gains_source` says which).
    pub fn certify_case(
        &self,
        spec: &LearningSpec,
        gains: &[f64],
        gains_source: &'static str,
    ) -> CaseCertificates {
        let closed_loop = &self.closed_loop;
        let output = law_output(spec, N);
        let nominal_system = self.lifted_system(&self.nominal_lin, &closed_loop.nominal, &output);
        let dt = closed_loop.settings.dt();
        let law = nominal_system.as_ref().map_err(Clone::clone).and_then(|s| {
            lifted_operator(spec, s, gains, dt).map_err(|e| format!("the law's operator: {e}"))
        });
        let plants = self.set.map(|set| (set, set.plants(N, self.seed)));
        let built = nominal_system
            .as_ref()
            .map_err(Clone::clone)
            .and_then(|system| law.map(|law| (system, law)));
        let (nominal_system, law) = match built {
            Ok(pair) => pair,
            Err(error) => {
                let failed = |mass_scale| PlantNumbers {
                    mass_scale,
                    numbers: Numbers::failed(&error),
                };
                return CaseCertificates {
                    output,
                    surrogate: None,
                    gains: gains.to_vec(),
                    gains_source,
                    nominal: Numbers::failed(&error),
                    robust: plants.map(|(set, plants)| {
                        let samples = plants.into_iter().map(failed).collect();
                        RobustCertificate::from_samples(set.sampling_name(), samples)
                    }),
                    plant: Numbers::failed(&error),
                };
            }
        };
        let operator = law.operator.as_ref();
        let options = &self.options;
        // the nominal and the plant's numbers side by side: each is a sequence of Lanczos
        // or Krylov-Schur steps that does not parallelise
        let (nominal, plant) = rayon::join(
            || numbers(Ok(nominal_system), operator, options),
            || {
                let plant_system = self.lifted_system(&self.plant_lin, &self.plant, &output);
                numbers(
                    plant_system.as_ref().map_err(Clone::clone),
                    operator,
                    options,
                )
            },
        );
        let robust = plants.map(|(set, plants)| {
            // in parallel, collected in the set's order
            let samples: Vec<PlantNumbers> = plants
                .into_par_iter()
                .map(|mass_scale| {
                    let factors: [f64; N] = std::array::from_fn(|i| mass_scale[i]);
                    let params = closed_loop.nominal.with_mass_scale(&factors);
                    let system = closed_loop
                        .linearised(&params)
                        .and_then(|l| system(&l, &output));
                    PlantNumbers {
                        mass_scale,
                        numbers: numbers(system.as_ref().map_err(Clone::clone), operator, options),
                    }
                })
                .collect();
            RobustCertificate::from_samples(set.sampling_name(), samples)
        });
        CaseCertificates {
            output,
            surrogate: law.surrogate,
            gains: gains.to_vec(),
            gains_source,
            nominal,
            robust,
            plant,
        }
    }
}

/// `ρ` and `‖·‖₂` of `I − G L` for the `G` of `system`.
fn numbers(
    system: Result<&LtvSystem, String>,
    law: &dyn LearningOperator,
    options: &CertificateOptions,
) -> Numbers {
    match system {
        Ok(system) => {
            let (spectral_radius, norm) = certify_each(system, law, options);
            Numbers {
                spectral_radius: Quantity::from_estimate(spectral_radius),
                norm: Quantity::from_estimate(norm),
            }
        }
        Err(error) => Numbers::failed(&error),
    }
}

/// The lifted system of a linearisation on the output `C = output` (row-major).
fn system(lin: &ClosedLoopLinearisation, output: &[f64]) -> Result<LtvSystem, String> {
    let states = lin.states();
    LtvSystem::from_row_major(
        states,
        lin.dof,
        output.len() / states,
        &lin.a,
        &lin.b,
        output,
    )
    .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::Quantity;

    fn value(value: f64, upper_bound: f64, method: &'static str) -> String {
        Quantity::Value {
            value,
            upper_bound,
            method,
        }
        .describe()
    }

    /// Each kind of number reads as what it decides.
    #[test]
    fn a_number_is_described_by_what_it_decides() {
        let cases = [
            (
                value(0.999975, 0.999975, "diagonal_blocks"),
                "0.99997500 (diagonal blocks)",
            ),
            (
                value(0.9408235, 0.9410434, "lanczos_on_inverse"),
                "0.94082350 to 0.94104340 (lanczos on inverse)",
            ),
            (
                value(0.99999993710, 0.99999993735, "lanczos_on_inverse"),
                "0.99999994 to 0.99999994 (lanczos on inverse: 1 - upper bound = 6.2650e-8)",
            ),
            (
                value(0.99999996, 1.002, "lanczos_bidiagonalisation"),
                "0.99999996 to 1.00200000 (lanczos bidiagonalisation: undecided, the bounds \
                 straddle 1)",
            ),
            (
                value(15.7311, f64::INFINITY, "lanczos_bidiagonalisation"),
                "at least 15.73110000 (lanczos bidiagonalisation: above 1)",
            ),
            (
                value(0.0, 0.9463524, "norm_bound"),
                "at most 0.94635240 (by the 2-norm)",
            ),
            (
                value(0.0, 1.0019738, "norm_bound"),
                "at most 1.00197380 (by the 2-norm: undecided)",
            ),
            (
                value(0.0, f64::INFINITY, "norm_bound"),
                "undecided (Krylov-Schur did not converge, and the 2-norm exceeds 1)",
            ),
            (
                Quantity::Failed {
                    error: "linearisation: diverged".to_string(),
                }
                .describe(),
                "not computed: linearisation: diverged",
            ),
        ];
        for (described, expected) in cases {
            assert_eq!(described, expected);
        }
    }
}
