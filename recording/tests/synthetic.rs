//! The Rerun recording read back with Rerun's decoder, on a synthetic run: a
//! fake runner drives [`RerunObserver`] like the experiment runner does, with a
//! planar two-link arm whose kinematics the test states in closed form.

use generated::{LinkShape, Pose};
use recording::arm::{ArmKinematics, RobotDrawing};
use recording::readback::Recording;
use recording::{
    decimated_indices, paths, ExperimentDocument, RecordingConfig, RecordingError, RerunObserver,
    SIGNALS, TRIAL_SIGNALS,
};
use runtime::certification::{
    position_output, CaseCertificates, Numbers, PlantNumbers, Quantity, RobustCertificate, Worst,
};
use runtime::experiment::ScheduleKind;
use runtime::observer::{CaseInfo, Observer, SwarmSnapshot, TrialRecord, TrialSeries};

const L1: f64 = 0.5;
const L2: f64 = 0.4;
const ROBOT_YAML: &str = "name: planar_test\n# a planar arm for the recording test\n";
const EXPERIMENT_YAML: &str = "name: synthetic\ntrials: 4\n";

/// Planar arm in the x-y plane, both joints about z.
struct Planar;

impl ArmKinematics for Planar {
    fn dof(&self) -> usize {
        2
    }
    fn link_names(&self) -> Vec<String> {
        vec!["upper".into(), "fore".into()]
    }
    fn shapes(&self) -> Vec<LinkShape> {
        [L1, L2]
            .map(|length| LinkShape::Frustum {
                direction: [1.0, 0.0, 0.0],
                length,
                base_radius: 0.04,
                tip_radius: 0.03,
            })
            .to_vec()
    }
    fn link_poses(&self, q: &[f64], out: &mut Vec<Pose<f64>>) {
        let rz = |a: f64| {
            let (s, c) = a.sin_cos();
            [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        };
        out.push(Pose {
            rotation: rz(q[0]),
            translation: [0.0; 3],
        });
        out.push(Pose {
            rotation: rz(q[0] + q[1]),
            translation: [L1 * q[0].cos(), L1 * q[0].sin(), 0.0],
        });
    }
}

fn planar_lookup() -> recording::RobotLookup {
    Box::new(|name| {
        (name == "planar_test").then(|| RobotDrawing {
            source: "robots/planar_test.yaml".into(),
            yaml: ROBOT_YAML.into(),
            kinematics: Box::new(Planar),
        })
    })
}

fn case(name: &str, schedule: &str, trials: usize, samples: usize) -> CaseInfo {
    let pso = schedule == "pso";
    CaseInfo {
        name: name.into(),
        schedule: if pso {
            ScheduleKind::Pso
        } else {
            ScheduleKind::Constant
        },
        robot: "planar_test".into(),
        dof: 2,
        trials,
        dt: 0.01,
        samples,
        error_bound: 0.008,
        error_bounds: vec![0.008; 2],
        joint_units: vec!["rad"; 2],
        gain_lower: if pso { vec![0.0, 0.0] } else { vec![] },
        gain_upper: if pso { vec![1.0, 0.5] } else { vec![] },
    }
}

/// Deterministic signals that differ per trial, sample, joint and signal.
fn series(trial: usize, samples: usize) -> TrialSeries {
    let dof = 2;
    let t: Vec<f64> = (0..samples).map(|j| j as f64 * 0.01).collect();
    let make = |offset: f64| -> Vec<f64> {
        (0..samples * dof)
            .map(|n| {
                let (j, i) = (n / dof, n % dof);
                offset + (t[j] * (1.0 + i as f64)).sin() / (1.0 + trial as f64) + 0.001 * i as f64
            })
            .collect()
    };
    let q_desired = make(0.0);
    let q: Vec<f64> = q_desired.iter().map(|x| x * 0.9 + 0.01).collect();
    let e: Vec<f64> = q_desired.iter().zip(&q).map(|(d, a)| d - a).collect();
    let (qd_desired, qd, ed, u, u_ff, torque) = (
        make(1.0),
        make(2.0),
        make(3.0),
        make(4.0),
        make(5.0),
        make(6.0),
    );
    TrialSeries {
        dof,
        t,
        q_desired,
        q,
        qd_desired,
        qd,
        e,
        ed,
        u,
        u_ff,
        torque,
    }
}

fn record(trial: usize, s: &TrialSeries) -> TrialRecord {
    let max = |i: usize| {
        s.e.iter()
            .skip(i)
            .step_by(2)
            .fold(0.0f64, |m, x| m.max(x.abs()))
    };
    TrialRecord {
        trial,
        max_abs_error: vec![max(0), max(1)],
        rms_error: vec![0.5 * max(0), 0.25 * max(1)],
        gains: if trial == 0 {
            vec![0.0, 0.0]
        } else {
            vec![0.1 * trial as f64, 0.05]
        },
        cost: 1.0 / (1.0 + trial as f64),
        diverged: trial == 2,
    }
}

struct FakeRun {
    /// Trials (0..trials) of each case actually run; `None` = all, and the case finishes.
    stop_after: Option<usize>,
    samples: usize,
    trials: usize,
    particles: usize,
    iterations: usize,
}

fn swarm_positions(trial: usize, iteration: usize, particles: usize) -> Vec<Vec<f64>> {
    (0..particles)
        .map(|p| {
            vec![
                (p as f64 + 0.5) / particles as f64,
                0.5 * ((trial + iteration + p) % 7) as f64 / 7.0,
            ]
        })
        .collect()
}

/// A case's certificates as the runner reports them: `rho` and `norm` on the nominal
/// model, `+ 0.01` on the plant, a robust worst case of `+ 0.02`.
fn certificates(rho: f64, norm: f64) -> CaseCertificates {
    let numbers = |rho: f64, norm: f64| Numbers {
        spectral_radius: Quantity::Value {
            value: rho,
            upper_bound: rho,
            method: "diagonal_blocks",
        },
        norm: Quantity::Value {
            value: norm,
            upper_bound: norm,
            method: "dense_singular_values",
        },
    };
    let worst = |value: f64| Worst {
        value,
        upper_bound: value,
        mass_scale: vec![1.3, 1.3],
    };
    CaseCertificates {
        output: position_output(2),
        surrogate: Some("D-type surrogate of sign-D"),
        gains: vec![0.1, 0.2],
        gains_source: "the case's gains",
        nominal: numbers(rho, norm),
        robust: Some(RobustCertificate {
            sampling: "grid",
            plants: 1,
            worst_spectral_radius: Some(worst(rho + 0.02)),
            worst_norm: Some(worst(norm + 0.02)),
            failures: 0,
            samples: vec![PlantNumbers {
                mass_scale: vec![1.3, 1.3],
                numbers: numbers(rho + 0.02, norm + 0.02),
            }],
        }),
        plant: numbers(rho + 0.01, norm + 0.01),
    }
}

fn run(observer: &mut dyn Observer, fake: &FakeRun) -> Vec<(CaseInfo, Vec<TrialRecord>)> {
    let mut out = Vec::new();
    for (name, schedule) in [("pso", "pso"), ("constant", "constant")] {
        let info = case(name, schedule, fake.trials, fake.samples);
        observer.case_started(&info);
        let mut records = Vec::new();
        let last = fake.stop_after.unwrap_or(fake.trials);
        for k in 0..last {
            if schedule == "pso" && k > 0 {
                for it in 0..fake.iterations {
                    let positions = swarm_positions(k, it, fake.particles);
                    let costs: Vec<f64> = (0..fake.particles)
                        .map(|p| {
                            if p == 3 {
                                f64::INFINITY
                            } else {
                                1.0 + p as f64 + it as f64
                            }
                        })
                        .collect();
                    observer.swarm_iteration(
                        &info,
                        &SwarmSnapshot {
                            trial: k,
                            iteration: it,
                            positions: &positions,
                            costs: &costs,
                            pruned: &vec![false; costs.len()],
                            global_best: &positions[0],
                            global_best_cost: 1.0,
                        },
                    );
                }
            }
            if k == 1 {
                observer.case_certified(&info, &certificates(0.9, 1.5));
            }
            let s = series(k, fake.samples);
            let r = record(k, &s);
            observer.trial_finished(&info, &r, &s);
            records.push(r);
        }
        if fake.stop_after.is_none() {
            observer.case_finished(&info, Some(fake.trials - 1));
        }
        out.push((info, records));
        if fake.stop_after.is_some() {
            break; // interrupted during the first case
        }
    }
    out
}

fn temp_rrd(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rodilc-recording-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn record_run(
    name: &str,
    fake: &FakeRun,
) -> (
    Recording,
    Vec<(CaseInfo, Vec<TrialRecord>)>,
    recording::RecordingSummary,
) {
    let path = temp_rrd(name);
    let mut config = RecordingConfig::file("synthetic", &path);
    config.series_stride = Some(7);
    let mut observer = RerunObserver::with_robot_lookup(
        config,
        ExperimentDocument {
            path: "experiments/synthetic.yaml".into(),
            text: EXPERIMENT_YAML.into(),
            overrides: vec!["trials=4".into()],
        },
        planar_lookup(),
    )
    .unwrap();
    let cases = run(&mut observer, fake);
    let summary = observer.finish().unwrap();
    let recording = Recording::read(&path).unwrap();
    // To look at a synthetic recording in the viewer: RODILC_KEEP_RRD=DIR.
    if let Some(dir) = std::env::var_os("RODILC_KEEP_RRD") {
        std::fs::copy(&path, std::path::Path::new(&dir).join(name)).unwrap();
    }
    std::fs::remove_file(&path).unwrap();
    (recording, cases, summary)
}

const NS: f64 = 1e9;

#[test]
fn metrics_signals_and_documents_read_back_equal_to_what_was_run() {
    let fake = FakeRun {
        stop_after: None,
        samples: 101,
        trials: 4,
        particles: 6,
        iterations: 3,
    };
    assert_eq!(
        fake.trials, 4,
        "the summary below expects convergence at trial 3"
    );
    let (rec, cases, summary) = record_run("full.rrd", &fake);
    assert!(!summary.interrupted);
    assert_eq!(
        summary.trials,
        vec![("pso".to_string(), 4), ("constant".to_string(), 4)]
    );
    assert_eq!(rec.application_id.as_deref(), Some("rodilc"));
    assert!(rec.timelines().contains("trial") && rec.timelines().contains("time"));
    assert!(!rec.blueprint.is_empty(), "no blueprint in the recording");
    assert!(rec.blueprint_activations >= 1);
    // The convergence plot's axis range, added to the blueprint by hand.
    let ranges = rec.blueprint_view_axis_ranges();
    let convergence = ranges
        .iter()
        .rev()
        .find(|(view, _)| view.starts_with("max |e_i| per trial"));
    assert_eq!(
        convergence.map(|(_, r)| *r),
        Some([0.0, 4.0 * 0.008]),
        "{ranges:?}"
    );
    assert_eq!(rec.blueprint_axis_ranges().len(), ranges.len());
    // Once both cases have finished, the cost view (shared) spans every trial's log10 J.
    let [lo, hi] = ranges
        .iter()
        .rev()
        .find(|(view, _)| view == "log10 of the cost J")
        .unwrap_or_else(|| panic!("no cost axis: {ranges:?}"))
        .1;
    for (_, records) in &cases {
        for r in records
            .iter()
            .filter(|r| r.cost.is_finite() && r.cost > 0.0)
        {
            assert!(
                (lo..=hi).contains(&r.cost.log10()),
                "{lo}..{hi}: {}",
                r.cost
            );
        }
    }

    for (info, records) in &cases {
        // Per-trial metrics: one row per trial, values bit-identical.
        for (metric, get) in [
            (
                "max_abs_error",
                (|r: &TrialRecord| r.max_abs_error.clone()) as fn(&TrialRecord) -> Vec<f64>,
            ),
            ("rms_error", |r| r.rms_error.clone()),
            ("gains", |r| r.gains.clone()),
            ("cost", |r| vec![r.cost]),
        ] {
            let rows = rec.scalars(&paths::metric(&info.name, metric), "trial");
            assert_eq!(rows.len(), records.len(), "{} {metric}", info.name);
            for (row, r) in rows.iter().zip(records) {
                assert_eq!(row.time, Some(r.trial as i64));
                assert_eq!(
                    row.values,
                    get(r),
                    "{} {metric} trial {}",
                    info.name,
                    r.trial
                );
            }
        }
        // Every trial's signals, decimated with the configured stride.
        for r in records {
            let s = series(r.trial, fake.samples);
            let idx = decimated_indices(fake.samples, 7);
            for (name, _) in TRIAL_SIGNALS {
                let rows = rec.scalars(&paths::trial_signal(&info.name, r.trial, name), "time");
                let values = recording::signal(&s, name).unwrap();
                assert_eq!(
                    rows.len(),
                    idx.len(),
                    "{} trial {} {name}",
                    info.name,
                    r.trial
                );
                for (row, &j) in rows.iter().zip(&idx) {
                    assert_eq!(row.time, Some((s.t[j] * NS).round() as i64));
                    assert_eq!(row.values, values[j * 2..j * 2 + 2].to_vec());
                }
            }
        }
        // Velocities are recorded for the last trial only.
        for r in records {
            assert!(rec
                .scalars(&paths::trial_signal(&info.name, r.trial, "qd"), "time")
                .is_empty());
        }
        // The last trial in full.
        let last = series(fake.trials - 1, fake.samples);
        for (name, _) in SIGNALS {
            let rows = rec.scalars(&paths::last_trial_signal(&info.name, name), "time");
            let values = recording::signal(&last, name).unwrap();
            assert_eq!(rows.len(), fake.samples, "{} last trial {name}", info.name);
            let flat: Vec<f64> = rows.iter().flat_map(|r| r.values.clone()).collect();
            assert_eq!(flat, values.to_vec());
        }
        let summary = rec.text_document(&paths::summary(&info.name)).unwrap();
        assert!(summary.contains("from trial 3 on"), "{summary}");
    }

    // The error bound line spans the trials.
    let bound = rec.scalars(paths::ERROR_BOUND, "trial");
    assert!(bound.iter().all(|r| r.values == vec![0.008]));
    assert_eq!(bound.first().unwrap().time, Some(0));
    assert_eq!(bound.last().unwrap().time, Some(4));

    // Files as documents.
    let experiment = rec.text_document(paths::EXPERIMENT).unwrap();
    assert!(
        experiment.contains(EXPERIMENT_YAML.trim_end()),
        "{experiment}"
    );
    assert!(experiment.contains("experiments/synthetic.yaml") && experiment.contains("trials=4"));
    let robot = rec.text_document(&paths::robot("planar_test")).unwrap();
    assert!(robot.contains(ROBOT_YAML.trim_end()) && robot.contains("robots/planar_test.yaml"));

    // The diverged trial is an event.
    let events = rec.strings(paths::EVENTS, "TextLog:text", "trial");
    assert!(
        events.contains(&"pso: trial 2 diverged".to_string()),
        "{events:?}"
    );

    // Each case's certificates at trial 0: every number, and their table as an event.
    for case in ["pso", "constant"] {
        for (name, value) in [
            ("nominal_rho", 0.9),
            ("nominal_norm", 1.5),
            ("plant_rho", 0.9 + 0.01),
            ("plant_norm", 1.5 + 0.01),
            ("robust_rho", 0.9 + 0.02),
            ("robust_norm", 1.5 + 0.02),
        ] {
            let rows = rec.scalars(&paths::certificate(case, name), "trial");
            assert_eq!(rows.len(), 1, "{case} {name}");
            assert_eq!(
                (rows[0].time, rows[0].values.clone()),
                (Some(0), vec![value])
            );
        }
        let table = certificates(0.9, 1.5).table(2);
        let text = format!("{case}: {}", table.trim_end());
        assert!(events.contains(&text), "{events:?}");
    }
}

#[test]
fn swarm_holds_every_particle_of_every_iteration_coloured_by_cost() {
    let fake = FakeRun {
        stop_after: None,
        samples: 31,
        trials: 3,
        particles: 5,
        iterations: 4,
    };
    let (rec, _, _) = record_run("swarm.rrd", &fake);
    let particles = rec.vec3_rows(
        &format!("{}/particles", paths::swarm("pso")),
        "Points3D:positions",
        "trial",
    );
    // Trials 1 and 2 have a swarm (trial 0 has none).
    assert_eq!(
        particles.iter().map(|r| r.time).collect::<Vec<_>>(),
        vec![Some(1), Some(2)]
    );
    for row in &particles {
        let k = row.time.unwrap() as usize;
        let expected: Vec<[f32; 3]> = (0..fake.iterations)
            .flat_map(|it| swarm_positions(k, it, fake.particles))
            .map(|p| [p[0] as f32, p[1] as f32, 0.0])
            .collect();
        assert_eq!(row.values, expected);
    }
    // Colours (packed RGBA): the cheapest particle of the trial is yellow, the
    // diverged one (infinite cost) grey.
    let colors = rec.u32_rows(
        &format!("{}/particles", paths::swarm("pso")),
        "Points3D:colors",
        "trial",
    );
    assert_eq!(colors.len(), 2);
    for row in &colors {
        assert_eq!(row.values.len(), fake.particles * fake.iterations);
        assert_eq!(
            row.values[0], 0xFDE725FF,
            "cost 1 (lowest) is viridis yellow"
        );
        assert_eq!(row.values[3], 0x6E6E6EFF, "infinite cost is grey");
        let last = fake.particles * fake.iterations - 1;
        assert_eq!(
            row.values[last], 0x440154FF,
            "highest cost is viridis purple"
        );
    }
    assert_eq!(
        rec.row_count(
            &format!("{}/global_best_path", paths::swarm("pso")),
            "LineStrips3D:strips"
        ),
        2
    );
    // No swarm for the constant-gain case.
    assert_eq!(
        rec.row_count(
            &format!("{}/particles", paths::swarm("constant")),
            "Points3D:positions"
        ),
        0
    );
}

#[test]
fn arm_poses_are_the_forward_kinematics_of_the_actual_joints() {
    let fake = FakeRun {
        stop_after: None,
        samples: 41,
        trials: 2,
        particles: 2,
        iterations: 1,
    };
    let (rec, _, _) = record_run("arm.rrd", &fake);
    let rows = rec.vec3_rows(
        &paths::link("pso", "fore"),
        "Transform3D:translation",
        "time",
    );
    // 41 samples <= 250 frames: every sample of both trials.
    assert_eq!(rows.len(), 2 * fake.samples);
    let last = series(1, fake.samples);
    // Rows sorted by time, then logging order: trial 1 is the second of each pair.
    for j in 0..fake.samples {
        let row = &rows[2 * j + 1];
        assert_eq!(row.time, Some((last.t[j] * NS).round() as i64));
        let q1 = last.q[2 * j];
        let expected = [(L1 * q1.cos()) as f32, (L1 * q1.sin()) as f32, 0.0];
        assert_eq!(row.values, vec![expected]);
    }
    // Both cases' arms are placed apart.
    let bases = [
        rec.vec3_rows(&paths::arm("pso"), "Transform3D:translation", "trial"),
        rec.vec3_rows(&paths::arm("constant"), "Transform3D:translation", "trial"),
    ];
    assert_eq!(bases[0][0].values, vec![[0.0, 0.0, 0.0]]);
    assert!(bases[1][0].values[0][0] > (L1 + L2) as f32);
    // Link meshes are static; one per link and case.
    assert_eq!(
        rec.row_count(&paths::link("pso", "upper"), "Mesh3D:vertex_positions"),
        1
    );
    assert_eq!(
        rec.row_count(&paths::link("constant", "fore"), "Mesh3D:vertex_positions"),
        1
    );
    assert_eq!(
        rec.row_count(
            &format!("{}/desired_path", paths::arm("pso")),
            "LineStrips3D:strips"
        ),
        1
    );
    assert_eq!(
        rec.row_count(
            &format!("{}/actual_path", paths::arm("pso")),
            "LineStrips3D:strips"
        ),
        2
    );
}

#[test]
fn an_interrupted_run_leaves_a_readable_recording_of_the_trials_so_far() {
    let fake = FakeRun {
        stop_after: Some(2),
        samples: 21,
        trials: 10,
        particles: 3,
        iterations: 2,
    };
    let (rec, cases, summary) = record_run("interrupted.rrd", &fake);
    assert!(summary.interrupted);
    assert_eq!(summary.trials, vec![("pso".to_string(), 2)]);
    let (info, records) = &cases[0];
    let rows = rec.scalars(&paths::metric(&info.name, "max_abs_error"), "trial");
    assert_eq!(rows.len(), 2);
    for (row, r) in rows.iter().zip(records) {
        assert_eq!(row.values, r.max_abs_error);
    }
    // The last finished trial (1) is there in full.
    let e = rec.scalars(&paths::last_trial_signal("pso", "e"), "time");
    let last = series(1, fake.samples);
    assert_eq!(
        e.iter().flat_map(|r| r.values.clone()).collect::<Vec<_>>(),
        last.e
    );
    let events = rec.strings(paths::EVENTS, "TextLog:text", "trial");
    assert!(
        events.contains(&"pso: run stopped after 2 trial(s)".to_string()),
        "{events:?}"
    );
    assert!(rec
        .text_document(&paths::summary("pso"))
        .unwrap()
        .contains("interrupted"));
}

/// A disk that refuses every write: the recording's temporary file is made a link to
/// `/dev/full` (Linux), where every write fails with ENOSPC.
#[cfg(target_os = "linux")]
#[test]
fn a_recording_that_cannot_be_written_is_an_error_and_an_earlier_one_stays() {
    let path = temp_rrd("full.rrd");
    std::fs::write(&path, "an earlier run's recording").unwrap();
    let temporary = runtime::output::temporary_sibling(&path);
    let _ = std::fs::remove_file(&temporary);
    std::os::unix::fs::symlink("/dev/full", &temporary).unwrap();
    let mut observer = RerunObserver::with_robot_lookup(
        RecordingConfig::file("synthetic", &path),
        ExperimentDocument::default(),
        planar_lookup(),
    )
    .unwrap();
    let fake = FakeRun {
        stop_after: None,
        samples: 501,
        trials: 3,
        particles: 4,
        iterations: 2,
    };
    run(&mut observer, &fake);
    // as the runner ends a run: the observer keeps the problem for `finish`
    observer.run_finished(false);
    let err = observer.finish().err().unwrap();
    assert_eq!(
        err.to_string(),
        format!(
            "cannot write the recording {}: no space left on device",
            path.display()
        )
    );
    assert!(
        matches!(&err, RecordingError::Write { io, .. } if io.kind() == std::io::ErrorKind::StorageFull),
        "{err:?}"
    );
    assert!(
        std::fs::symlink_metadata(&temporary).is_err(),
        "the temporary file is left"
    );
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "an earlier run's recording"
    );
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn missing_destinations_and_bad_urls_are_clear_errors() {
    let mut config = RecordingConfig::file("x", temp_rrd("unused.rrd"));
    config.rrd = None;
    let err = RerunObserver::new(config.clone(), ExperimentDocument::default())
        .err()
        .unwrap()
        .to_string();
    assert_eq!(
        err,
        "nothing to record to: give an .rrd file, --spawn or --connect"
    );
    config.connect = Some("http://localhost:9876".into());
    let err = RerunObserver::new(config.clone(), ExperimentDocument::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.starts_with("--connect expects a viewer url like rerun+http://127.0.0.1:9876/proxy"),
        "{err}"
    );
    // with a file as well: refused before the file is created
    let path = temp_rrd("bad-url.rrd");
    config.rrd = Some(path.clone());
    assert!(RerunObserver::new(config, ExperimentDocument::default()).is_err());
    assert!(!runtime::output::temporary_sibling(&path).exists());
    assert!(!path.exists());
}

/// The generated paper arm (docs/method.md §2): the end effector drawn from
/// `link_poses` + `SHAPES` is where the closed-form kinematics of the arm put it
/// (joint 1 about z at the base, joints 2 and 3 about y at heights 0.5 m, links
/// 0.4 m and 0.3 m along x).
#[test]
#[allow(clippy::approx_constant)] // the paper's rounded targets (docs/method.md §4)
fn paper_arm_tip_from_the_generated_kinematics_matches_closed_form() {
    let drawing = recording::arm::generated_robot("paper_arm").expect("paper_arm is generated");
    assert!(drawing.yaml.contains("name: paper_arm"));
    assert_eq!(drawing.source, "robots/paper_arm.yaml");
    let kin = drawing.kinematics;
    let shapes = kin.shapes();
    assert_eq!(kin.link_names(), vec!["link1", "link2", "link3"]);
    for q in [[0.0, 0.0, 0.0], [1.1, 0.4, -0.7], [-0.3, 1.2, -2.0]] {
        let mut poses = Vec::new();
        kin.link_poses(&q, &mut poses);
        let tip = recording::arm::link_tip(&poses[2], &shapes[2]);
        let reach = 0.4 * q[1].cos() + 0.3 * (q[1] + q[2]).cos();
        let expected = [
            reach * q[0].cos(),
            reach * q[0].sin(),
            0.5 - 0.4 * q[1].sin() - 0.3 * (q[1] + q[2]).sin(),
        ];
        for (got, want) in tip.iter().zip(expected) {
            assert!(
                (got - want).abs() < 1e-12,
                "q {q:?}: tip {tip:?}, expected {expected:?}"
            );
        }
    }
    assert!(recording::arm::generated_robot("no_such_robot").is_none());
}
