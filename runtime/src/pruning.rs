//! Pruning hopeless candidates (docs/method.md §4.11, eqs. 4.10–4.11).
//!
//! The cost `J` of a trial is a sum of non-negative terms plus a running
//! maximum, so the cost of the samples simulated so far, `J_{<=j}` (eq. 4.10),
//! never decreases with `j` and ends at `J`; in floating point too, since
//! adding a non-negative number and multiplying by a non-negative weight are
//! monotone under rounding. The swarm moves a particle's personal best only on
//! `J < pbest_n`, and the swarm's best only on `J < gbest <= pbest_n` (§3.9,
//! [`crate::pso::ParticleSwarm::tell`]). A candidate with
//! `J_{<=j} >= pbest_n` (eq. 4.11) therefore changes neither, whatever its
//! remaining samples: it is stopped, and its lower bound `J_{<=j}` is told to
//! the swarm in place of `J`, which leaves every best, and so every later
//! position, bit for bit as the full simulation would. In the initial
//! iteration every `pbest_n` is `+inf` and nothing is pruned.
//!
//! The trial is simulated in spans that end at [`span_ends`]: each check
//! halves the samples left, since a candidate's partial cost reaches its
//! personal best late if at all (the costs of a swarm differ by a few per cent
//! and accumulate over the whole trial). After each span the survivors are packed, in particle order, into as few SIMD batches
//! as they fill; the batches of a span run in parallel. Packing depends on the
//! survivors only, never on the thread count, and a lane's arithmetic does not
//! depend on its neighbours with a fixed-step integrator, so every exact cost
//! is bit for bit the unpruned one. The adaptive integrator shares its step
//! across a batch: there the swarm is evaluated unpruned.

use crate::integrator::IntegrationMethod;
use crate::run::BatchScalar;
use crate::trial::{BatchSimulator, LaneState, TrialInputs, TrialSettings};
use generated::{RobotModel, Scalar};
use rayon::prelude::*;

/// How many times per trial the partial costs are checked.
pub const CHECKS_PER_TRIAL: usize = 5;

/// The sample after the last of each span of a trial of `samples` samples:
/// `samples - samples / 2^k` for `k = 1..=CHECKS_PER_TRIAL` (the ones that
/// differ), then `samples`.
pub fn span_ends(samples: usize) -> Vec<usize> {
    let mut ends: Vec<usize> = (1..=CHECKS_PER_TRIAL)
        .map(|k| samples - (samples >> k))
        .filter(|&end| end > 0 && end < samples)
        .collect();
    ends.push(samples);
    ends.dedup();
    ends
}

/// Whether candidates of trials with `settings` may be pruned: a fixed-step
/// integrator and non-negative weights (the experiment reader enforces them).
pub fn applies<const N: usize>(settings: &TrialSettings<N>) -> bool {
    let w = &settings.weights;
    matches!(settings.method, IntegrationMethod::Rk4 { .. })
        && [w.input_change, w.error, w.max_error]
            .iter()
            .all(|&x| x >= 0.0)
}

/// One evaluation of the swarm with pruning.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PrunedEvaluation {
    /// Per particle: its exact cost `J` (`+inf` when diverged), or, when
    /// pruned, the lower bound `J_{<=j}` at which it was stopped.
    pub costs: Vec<f64>,
    /// Per particle: whether it was pruned (its cost is a lower bound).
    pub pruned: Vec<bool>,
    /// Batch-samples simulated (one SIMD batch advanced by one sample), to set
    /// against `ceil(particles / lanes) x samples` without pruning.
    pub batch_samples: usize,
}

/// Evaluates every particle at `positions` by simulating trial `inputs`,
/// pruning a particle `n` once its partial cost reaches `personal_best[n]`
/// (eq. 4.11). `simulator`'s settings must satisfy [`applies`].
pub fn evaluate_pruned<R: RobotModel<N>, const N: usize>(
    simulator: &BatchSimulator<R, BatchScalar, N>,
    inputs: &TrialInputs<N>,
    positions: &[Vec<f64>],
    personal_best: &[f64],
) -> PrunedEvaluation {
    let settings = simulator.settings();
    assert!(applies(settings), "pruning needs a fixed-step integrator");
    assert_eq!(positions.len(), personal_best.len());
    let samples = settings.samples();
    let mut out = PrunedEvaluation {
        costs: vec![f64::INFINITY; positions.len()],
        pruned: vec![false; positions.len()],
        batch_samples: 0,
    };
    // nothing can be pruned while every personal best is +inf: one span
    let ends = if personal_best.iter().all(|b| *b == f64::INFINITY) {
        vec![samples]
    } else {
        span_ends(samples)
    };
    let mut particles: Vec<usize> = (0..positions.len()).collect();
    let mut lanes: Vec<LaneState<N>> = positions
        .iter()
        .map(|p| LaneState::start(inputs, std::array::from_fn(|i| p[i])))
        .collect();
    let mut start = 0;
    for end in ends {
        if lanes.is_empty() {
            break;
        }
        lanes
            .par_chunks_mut(BatchScalar::LANES)
            .for_each(|batch| simulator.simulate_span(inputs, batch, start..end));
        out.batch_samples += lanes.len().div_ceil(BatchScalar::LANES) * (end - start);
        let last = end == samples;
        let mut kept = 0;
        for k in 0..lanes.len() {
            let (n, lane) = (particles[k], lanes[k]);
            let cost = lane.cost_so_far(settings);
            let finished = last || lane.diverged_at.is_some();
            if finished || cost >= personal_best[n] {
                out.costs[n] = cost;
                out.pruned[n] = !finished;
            } else {
                particles[kept] = n;
                lanes[kept] = lane;
                kept += 1;
            }
        }
        particles.truncate(kept);
        lanes.truncate(kept);
        start = end;
    }
    out
}
