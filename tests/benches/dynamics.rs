//! Speed of the generated dynamics against the test-suite reference: for every shipped robot, the generated `mass_matrix`,
//! `coriolis_centrifugal`, `gravity`, `inverse_dynamics`, `forward_dynamics`,
//! `inverse_dynamics_derivatives` and `forward_dynamics_derivatives` (docs/method.md
//! §1.17; the former beside central differences of the reference RNEA) in
//! scalar `f64` and as a `wide::f64x4` batch (reported per state: a batch call's time
//! divided by 4), side by side with the nalgebra CRBA / RNEA of `rodilc_tests::reference`
//! on the same states and parameters; and, as the floor under all of them, one
//! `sin_cos` per joint.
//!
//! Run: `cargo bench -p rodilc-tests --bench dynamics` (about a minute). Each call
//! takes the next of 64 seeded random states, so no result is constant-folded or
//! cached. Medians are in `target/criterion/<robot>/<function>/<variant>/new/estimates.json`,
//! raw samples (for the minimum per-call time) in `.../new/sample.json`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode};
use generated::{Params, RobotModel, RobotVisitor};
use rodilc_tests::random::{joint_kinds, random_state, rng, State};
use rodilc_tests::ReferenceModel;
use std::hint::black_box;
use std::time::{Duration, Instant};
use wide::f64x4;

const STATES: usize = 64;

fn arr<const N: usize>(v: &[f64]) -> [f64; N] {
    std::array::from_fn(|i| v[i])
}

/// Cycles through `items`, timing `f` on each; the loop overhead is one index update.
fn cycle<'a, T, O>(items: &'a [T], mut f: impl FnMut(&T) -> O + 'a) -> impl FnMut() -> O + 'a {
    let mut i = 0;
    move || {
        i = (i + 1) % items.len();
        f(black_box(&items[i]))
    }
}

struct Bench<'a> {
    c: &'a mut Criterion,
}

struct Scalar<const N: usize> {
    q: [f64; N],
    qd: [f64; N],
    qdd: [f64; N],
    tau: [f64; N],
}

struct Batch<const N: usize> {
    q: [f64x4; N],
    qd: [f64x4; N],
    qdd: [f64x4; N],
    tau: [f64x4; N],
}

/// Times `f` on batches of 4 states and reports the time per state.
fn per_state<T, O>(b: &mut criterion::Bencher<'_>, items: &[T], f: impl Fn(&T) -> O) {
    b.iter_custom(|iters| {
        let start = Instant::now();
        for k in 0..iters as usize {
            black_box(f(black_box(&items[k % items.len()])));
        }
        let elapsed: Duration = start.elapsed();
        elapsed / 4
    });
}

impl RobotVisitor for Bench<'_> {
    type Output = ();
    fn visit<R: RobotModel<N>, const N: usize>(self) {
        let robot = robot::load::load_robot_str(R::YAML, std::path::Path::new(R::SOURCE))
            .unwrap_or_else(|e| panic!("{} does not load: {e}", R::SOURCE));
        let reference = ReferenceModel::new(&robot);
        let params_vec = robot.nominal_params();
        let p: Params<f64, N> = R::nominal_params();
        let p4: Params<f64x4, N> = p.splat();
        let mut r = rng(2024);
        let kinds = joint_kinds(&robot);
        let states: Vec<State> = (0..STATES).map(|_| random_state(&mut r, &kinds)).collect();
        let scalar: Vec<Scalar<N>> = states
            .iter()
            .map(|s| Scalar {
                q: arr(&s.q),
                qd: arr(&s.qd),
                qdd: arr(&s.qdd),
                tau: arr(&s.tau),
            })
            .collect();
        let lanes = |chunk: &[Scalar<N>], f: fn(&Scalar<N>) -> &[f64; N]| -> [f64x4; N] {
            std::array::from_fn(|i| {
                f64x4::from([
                    f(&chunk[0])[i],
                    f(&chunk[1])[i],
                    f(&chunk[2])[i],
                    f(&chunk[3])[i],
                ])
            })
        };
        let batches: Vec<Batch<N>> = scalar
            .chunks_exact(4)
            .map(|c| Batch {
                q: lanes(c, |s| &s.q),
                qd: lanes(c, |s| &s.qd),
                qdd: lanes(c, |s| &s.qdd),
                tau: lanes(c, |s| &s.tau),
            })
            .collect();

        let mut g = self.c.benchmark_group(R::NAME);
        // Short samples of equal length: on a shared machine some samples run without
        // being preempted, and the minimum over samples shows the uncontended cost.
        g.sampling_mode(SamplingMode::Flat);
        let id = |f: &str, v: &str| BenchmarkId::new(f, v);

        g.bench_function(id("mass_matrix", "generated_f64"), |b| {
            b.iter(cycle(&scalar, |s| R::mass_matrix(&p, &s.q)))
        });
        g.bench_function(id("mass_matrix", "generated_f64x4_per_state"), |b| {
            per_state(b, &batches, |s| R::mass_matrix(&p4, &s.q))
        });
        g.bench_function(id("mass_matrix", "reference_crba"), |b| {
            b.iter(cycle(&states, |s| reference.mass_matrix(&params_vec, &s.q)))
        });

        g.bench_function(id("coriolis_centrifugal", "generated_f64"), |b| {
            b.iter(cycle(&scalar, |s| R::coriolis_centrifugal(&p, &s.q, &s.qd)))
        });
        g.bench_function(
            id("coriolis_centrifugal", "generated_f64x4_per_state"),
            |b| per_state(b, &batches, |s| R::coriolis_centrifugal(&p4, &s.q, &s.qd)),
        );
        g.bench_function(id("coriolis_centrifugal", "reference_rnea"), |b| {
            b.iter(cycle(&states, |s| {
                reference.coriolis_centrifugal(&params_vec, &s.q, &s.qd)
            }))
        });

        g.bench_function(id("gravity", "generated_f64"), |b| {
            b.iter(cycle(&scalar, |s| R::gravity(&p, &s.q)))
        });
        g.bench_function(id("gravity", "generated_f64x4_per_state"), |b| {
            per_state(b, &batches, |s| R::gravity(&p4, &s.q))
        });
        g.bench_function(id("gravity", "reference_rnea"), |b| {
            b.iter(cycle(&states, |s| reference.gravity(&params_vec, &s.q)))
        });

        g.bench_function(id("inverse_dynamics", "generated_f64"), |b| {
            b.iter(cycle(&scalar, |s| {
                R::inverse_dynamics(&p, &s.q, &s.qd, &s.qdd)
            }))
        });
        g.bench_function(id("inverse_dynamics", "generated_f64x4_per_state"), |b| {
            per_state(b, &batches, |s| {
                R::inverse_dynamics(&p4, &s.q, &s.qd, &s.qdd)
            })
        });
        g.bench_function(id("inverse_dynamics", "reference_rnea"), |b| {
            b.iter(cycle(&states, |s| {
                reference.inverse_dynamics(&params_vec, &s.q, &s.qd, &s.qdd)
            }))
        });

        g.bench_function(id("forward_dynamics", "generated_f64"), |b| {
            b.iter(cycle(&scalar, |s| {
                R::forward_dynamics(&p, &s.q, &s.qd, &s.tau)
            }))
        });
        g.bench_function(id("forward_dynamics", "generated_f64x4_per_state"), |b| {
            per_state(b, &batches, |s| {
                R::forward_dynamics(&p4, &s.q, &s.qd, &s.tau)
            })
        });
        g.bench_function(
            id("forward_dynamics", "reference_crba_rnea_cholesky"),
            |b| {
                b.iter(cycle(&states, |s| {
                    reference.forward_dynamics(&params_vec, &s.q, &s.qd, &s.tau)
                }))
            },
        );
        // docs/method.md §1.17: the symbolic derivative kernel, beside the numeric way
        // to the same matrices (second-order central differences of the reference RNEA,
        // 4N calls), and the forward dynamics' derivatives through LDLᵀ solves
        g.bench_function(id("inverse_dynamics_derivatives", "generated_f64"), |b| {
            b.iter(cycle(&scalar, |s| {
                R::inverse_dynamics_derivatives(&p, &s.q, &s.qd, &s.qdd)
            }))
        });
        g.bench_function(
            id("inverse_dynamics_derivatives", "generated_f64x4_per_state"),
            |b| {
                per_state(b, &batches, |s| {
                    R::inverse_dynamics_derivatives(&p4, &s.q, &s.qd, &s.qdd)
                })
            },
        );
        g.bench_function(
            id(
                "inverse_dynamics_derivatives",
                "reference_rnea_central_differences",
            ),
            |b| {
                b.iter(cycle(&states, |s| {
                    rnea_central_differences(&reference, &params_vec, s)
                }))
            },
        );
        g.bench_function(id("forward_dynamics_derivatives", "generated_f64"), |b| {
            b.iter(cycle(&scalar, |s| {
                R::forward_dynamics_derivatives(&p, &s.q, &s.qd, &s.tau)
            }))
        });
        g.bench_function(
            id("forward_dynamics_derivatives", "generated_f64x4_per_state"),
            |b| {
                per_state(b, &batches, |s| {
                    R::forward_dynamics_derivatives(&p4, &s.q, &s.qd, &s.tau)
                })
            },
        );
        // The floor under every kernel: one sin_cos per joint (libm for f64, wide's
        // polynomial kernel for f64x4).
        g.bench_function(id("sin_cos_all_joints", "f64"), |b| {
            b.iter(cycle(&scalar, |s| s.q.map(f64::sin_cos)))
        });
        g.bench_function(id("sin_cos_all_joints", "f64x4_per_state"), |b| {
            per_state(b, &batches, |s| s.q.map(f64x4::sin_cos))
        });
        g.finish();
    }
}

/// `∂Qu/∂q` and `∂Qu/∂qd` of the reference RNEA by second-order central differences.
fn rnea_central_differences(
    reference: &ReferenceModel,
    params: &[robot::model::InertialParams],
    s: &State,
) -> (Vec<f64>, Vec<f64>) {
    let h = 1e-6;
    let column = |x: &[f64], j: usize, f: &dyn Fn(&[f64]) -> Vec<f64>| -> Vec<f64> {
        let (mut plus, mut minus) = (x.to_vec(), x.to_vec());
        plus[j] += h;
        minus[j] -= h;
        let (fp, fm) = (f(&plus), f(&minus));
        fp.iter()
            .zip(&fm)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect()
    };
    let by_q = |q: &[f64]| {
        reference
            .inverse_dynamics(params, q, &s.qd, &s.qdd)
            .as_slice()
            .to_vec()
    };
    let by_qd = |qd: &[f64]| {
        reference
            .inverse_dynamics(params, &s.q, qd, &s.qdd)
            .as_slice()
            .to_vec()
    };
    let n = s.q.len();
    let d_q = (0..n).flat_map(|j| column(&s.q, j, &by_q)).collect();
    let d_qd = (0..n).flat_map(|j| column(&s.qd, j, &by_qd)).collect();
    (d_q, d_qd)
}

fn dynamics(c: &mut Criterion) {
    eprintln!("machine: {}", runtime::machine::describe(1));
    for info in generated::ROBOTS {
        generated::visit_robot(info.name, Bench { c })
            .unwrap_or_else(|| panic!("visit_robot does not know {}", info.name));
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_millis(500))
        .sample_size(100);
    targets = dynamics
}
criterion_main!(benches);
