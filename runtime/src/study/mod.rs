//! Studies (`rodilc study`): sweeps of an experiment over seeds, robots, uncertainty,
//! learning laws or any other field, each point the base experiment with `--set`
//! overrides applied by the experiment reader (the same code path as `rodilc run
//! --set`), so that a point's results are those of the corresponding run
//! (docs/method.md §5 lists the results a point writes).
//!
//! - [`read`]: the study file (`experiments/studies/*.yaml`), read with the project's
//!   YAML reader and field tables;
//! - [`plan`]: the resolved point list, its stable hashes, the `points.jsonl` form
//!   and shards;
//! - [`results`]: the aggregation of finished point folders into `results.csv`,
//!   `summary.json` and the printed table (one code path for the one-machine runner
//!   and `rodilc study collect`).
//!
//! The format and the output folder are documented in `experiments/README.md`.

pub mod plan;
pub mod read;
pub mod results;

pub use plan::{Plan, PlanError, PlannedPoint, Shard};
pub use read::{read_study, Study};

/// Default upper bound on the number of points of a study.
pub const DEFAULT_MAX_POINTS: usize = 100_000;

/// The override path the seeds of a study are written to (the experiment's `seed`).
pub const SEED_FIELD: &str = "seed";

/// Version of the plan format (`points.jsonl`, `plan.jsonl`, `point.json`).
pub const PLAN_VERSION: u32 = 1;
