//! The shipped comparison of the learning laws (docs/learning-laws.md):
//! `experiments/studies/laws.yaml` plans (every point's experiment is read and checked),
//! and each of its points, shortened with `--set` to two learning trials of a 0.5 s task
//! at 10 ms with a small swarm, runs every case of `experiments/laws.yaml` to the end,
//! without a diverged trial, and certifies it (nominal, robust, plant).

mod common;

use common::cli::{rodilc, scratch, text};
use serde_json::Value;

/// The cases of `experiments/laws.yaml`, in its order.
const CASES: [&str; 7] = [
    "sign_d_constant",
    "sign_d_pso",
    "pd_q_filter",
    "norm_optimal_fast",
    "norm_optimal_cautious",
    "gradient",
    "inverse",
];

/// Makes a point of the study a short run (certified, as the file says).
const SHORT: [&str; 10] = [
    "--set",
    "trials=2",
    "--set",
    "duration=0.5",
    "--set",
    "dt=0.01",
    "--set",
    "pso.particles=4",
    "--set",
    "pso.iterations=1",
];

fn certificate_value(certificates: &Value, row: &str, number: &str) -> f64 {
    certificates[row][number]["value"]
        .as_f64()
        .unwrap_or_else(|| panic!("no {row} {number} value: {certificates}"))
}

#[test]
fn every_point_of_the_laws_study_runs_every_law_shortened() {
    let dir = scratch("rodilc-laws-study", "points");
    let plan = dir.join("points.jsonl");
    let out = rodilc(&[
        "study",
        "plan",
        "experiments/studies/laws.yaml",
        "-o",
        plan.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let plan = std::fs::read_to_string(&plan).unwrap();
    let points: Vec<Value> = plan
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // three robots, two controllers
    assert_eq!(points.len(), 6, "{plan}");
    let mut robots = Vec::new();
    for (i, point) in points.iter().enumerate() {
        let folder = dir.join(format!("point-{i}"));
        let mut args = vec!["run", "experiments/laws.yaml"];
        for o in point["overrides"].as_array().unwrap() {
            args.extend(["--set", o.as_str().unwrap()]);
        }
        args.extend(SHORT);
        args.extend(["--output", folder.to_str().unwrap()]);
        args.extend(["--quiet", "--no-table", "--no-rrd"]);
        let out = rodilc(&args);
        assert!(
            out.status.success(),
            "point {i}: rodilc {args:?}\n{}\n{}",
            text(&out.stdout),
            text(&out.stderr)
        );
        let summary: Value =
            serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
                .unwrap();
        robots.push(summary["robot"].as_str().unwrap().to_string());
        let cases = summary["cases"].as_array().unwrap();
        let names: Vec<&str> = cases.iter().map(|c| c["name"].as_str().unwrap()).collect();
        assert_eq!(names, CASES, "point {i}");
        for case in cases {
            let name = case["name"].as_str().unwrap();
            let trials = case["trials"].as_array().unwrap();
            // trial 0 and the two learning trials, none diverged, each with a cost
            assert_eq!(trials.len(), 3, "point {i} case {name}");
            for trial in trials {
                assert_eq!(trial["diverged"], false, "point {i} case {name}: {trial}");
                assert!(trial["cost"].as_f64().unwrap().is_finite());
            }
            let certificates = &case["certificates"];
            for row in ["nominal", "plant"] {
                for number in ["spectral_radius", "norm"] {
                    let value = certificate_value(certificates, row, number);
                    assert!(value.is_finite() && value >= 0.0, "point {i} case {name}");
                }
            }
            // the grid of `uncertainty.set`: links 0, 15 and 30 % heavier, none failed
            let robust = &certificates["robust"];
            assert_eq!(robust["plants"], 3, "point {i} case {name}: {robust}");
            assert_eq!(robust["failures"], 0, "point {i} case {name}: {robust}");
            for worst in ["worst_spectral_radius", "worst_norm"] {
                assert!(robust[worst]["value"].as_f64().unwrap().is_finite());
            }
        }
    }
    let expected = [
        "paper_arm",
        "paper_arm_no_armature",
        "puma560",
        "paper_arm",
        "paper_arm_no_armature",
        "puma560",
    ];
    assert_eq!(robots, expected);
}

/// The recording of the comparison draws every law's `max |e_i|` per trial against the
/// bound: with seven three-joint cases each case gets its own convergence view, whose
/// contents are its `max_abs_error`, its first-converged marker and `/error_bound`.
#[test]
fn the_recording_has_every_laws_error_curve_and_the_bound() {
    use recording::blueprint::{views_per_case, CaseLayout};
    use recording::paths;
    let dir = scratch("rodilc-laws-study", "recording");
    let mut args = vec!["run", "experiments/laws.yaml"];
    args.extend(SHORT);
    args.extend(["--output", dir.to_str().unwrap(), "--quiet", "--no-table"]);
    let out = rodilc(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let rec = recording::readback::Recording::read(&dir.join("recording.rrd")).unwrap();
    let layouts: Vec<CaseLayout> = CASES
        .iter()
        .map(|name| CaseLayout {
            name: name.to_string(),
            has_swarm: *name == "sign_d_pso",
            dof: 3,
            log10_cost_range: None,
            error_chart_extent: recording::plot2d::chart_extent(0, 3, &["rad"; 3], &[0.008; 3]),
            swarm_boxes: Vec::new(),
        })
        .collect();
    assert!(views_per_case(&layouts));
    let bound = rec.scalars(paths::ERROR_BOUND, recording::TRIAL_TIMELINE);
    assert!(!bound.is_empty());
    for name in CASES {
        let errors = rec.scalars(
            &paths::metric(name, "max_abs_error"),
            recording::TRIAL_TIMELINE,
        );
        // trials 0, 1, 2
        assert_eq!(errors.len(), 3, "case {name}");
    }
}
