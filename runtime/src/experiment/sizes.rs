//! The limits of every size an experiment file controls: they are checked when the
//! file is read, before any work, so that no input can exhaust memory, overflow a
//! size computation or run without end. `experiments/README.md` lists them.

/// Most learning trials of a case.
pub const MAX_TRIALS: u64 = 100_000;
/// Most particles of a swarm.
pub const MAX_PARTICLES: u64 = 10_000;
/// Most swarm iterations per trial.
pub const MAX_ITERATIONS: u64 = 10_000;
/// Most RK4 steps per control sample.
pub const MAX_SUBSTEPS: u64 = 10_000;
/// Most Dormand–Prince steps per control sample.
pub const MAX_STEPS_PER_INTERVAL: u64 = 10_000_000;
/// Most control samples per trial, `N = T / dt` (e.g. 100 s at 10 µs).
pub const MAX_INTERVALS: usize = 10_000_000;
/// Most plants of an uncertainty set (`uncertainty.set`): each costs a linearisation
/// of the trial and two certificates per case.
pub const MAX_SET_PLANTS: u64 = 1024;
/// Most grid points per range of a gridded uncertainty set.
pub const MAX_GRID_POINTS: u64 = 1024;
/// Most memory a run's signals may take (8 GiB).
pub const MAX_RUN_BYTES: u64 = 8 << 30;

/// Memory a run's per-sample signals take, in bytes: per case the trial inputs (desired
/// state, feed-forward base, direction and previous input, `5 n` values per sample),
/// the recorded series (`9 n + 1`) and the copy kept of the final trial (`9 n + 1`),
/// plus one series per worker batch (`9 n + 1`, counted once). An estimate made before
/// anything is allocated; the Rerun recording adds its own, decimated, buffers.
pub fn estimated_run_bytes(intervals: usize, dof: usize, cases: usize) -> u64 {
    let samples = intervals as u64 + 1;
    let series = 9 * dof as u64 + 1;
    let per_case = 5 * dof as u64 + 2 * series;
    samples
        .saturating_mul(8)
        .saturating_mul(per_case.saturating_mul(cases as u64).saturating_add(series))
}
