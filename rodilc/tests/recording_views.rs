//! What the recording draws of robots other than the paper's arm: links without a
//! shape (`body:` with mass and inertia only) as their equivalent inertia box, every
//! gain dimension of a six-joint robot, the units of a prismatic joint.

mod common;

use common::cli::{rodilc_command, scratch, text, ROOT};
use recording::paths;
use recording::readback::Recording;
use std::path::Path;

/// A short run of the SCARA (two body-only links, a frustum quill) into `dir`.
fn scara_run(dir: &Path) -> Recording {
    scara_run_with(dir, &[])
}

/// [`scara_run`] with further `--set` overrides.
fn scara_run_with(dir: &Path, sets: &[&str]) -> Recording {
    let mut args = vec![
        "run",
        "experiments/paper.yaml",
        "--set",
        "robot=scara_rrp",
        "--set",
        "trajectory.goal=[0.5,0.3,0.1]",
        "--set",
        "trials=1",
        "--set",
        "pso.particles=4",
        "--set",
        "pso.iterations=1",
        "--set",
        "duration=0.5",
        "--quiet",
        "--no-table",
        "--output",
        dir.to_str().unwrap(),
    ];
    for set in sets {
        args.extend(["--set", set]);
    }
    let out = rodilc_command(&args).output().unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    Recording::read(&dir.join("recording.rrd")).unwrap()
}

/// Each body-only link of scara_rrp is one solid box centred on its centre of mass
/// whose inertia about its own axes has the robot file's trace, `m (a² + b² + c²) / 6`
/// for sides `a, b, c`; the inner arm's long side lies along the arm (x); the quill
/// keeps its frustum mesh.
#[test]
fn links_without_a_shape_are_drawn_as_their_inertia_box() {
    let dir = scratch("rodilc-views", "scara");
    let rec = scara_run(&dir);
    // mass, centre of mass and xx + yy + zz of robots/scara_rrp.yaml
    let file = std::fs::read_to_string(Path::new(ROOT).join("robots/scara_rrp.yaml")).unwrap();
    assert!(file.contains("mass: 6.0") && file.contains("mass: 3.5"));
    let links = [
        ("inner_arm", 6.0, [0.16, 0.0, 0.03], 0.012 + 0.075 + 0.078),
        (
            "outer_arm",
            3.5,
            [0.14, 0.005, -0.01],
            0.006 + 0.032 + 0.034,
        ),
    ];
    for case in ["pso", "constant"] {
        for (link, mass, com, trace) in links {
            let entity = paths::link(case, link);
            let halves = rec.vec3_rows(&entity, "Boxes3D:half_sizes", "trial");
            assert_eq!(halves.len(), 1, "{entity}: {halves:?}");
            let h = halves[0].values[0].map(f64::from);
            let drawn = 2.0 / 3.0 * mass * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
            assert!(
                (drawn - trace).abs() < 1e-6 * trace,
                "{entity}: {drawn} vs {trace}"
            );
            let centre = rec.vec3_rows(&entity, "Boxes3D:centers", "trial")[0].values[0];
            for (c, want) in centre.iter().zip(com) {
                assert!((f64::from(*c) - want).abs() < 1e-6, "{entity}: {centre:?}");
            }
            if link == "inner_arm" {
                let [x, y, z, w] = rec.vec4_rows(&entity, "Boxes3D:quaternions", "trial")[0].values
                    [0]
                .map(f64::from);
                let longest = (0..3).max_by(|&a, &b| h[a].total_cmp(&h[b])).unwrap();
                // the box axis `longest` in link axes: column `longest` of R(q)
                let column = [
                    [
                        1.0 - 2.0 * (y * y + z * z),
                        2.0 * (x * y + w * z),
                        2.0 * (x * z - w * y),
                    ],
                    [
                        2.0 * (x * y - w * z),
                        1.0 - 2.0 * (x * x + z * z),
                        2.0 * (y * z + w * x),
                    ],
                    [
                        2.0 * (x * z + w * y),
                        2.0 * (y * z - w * x),
                        1.0 - 2.0 * (x * x + y * y),
                    ],
                ][longest];
                assert!(column[0].abs() > 0.99, "{entity}: long axis {column:?}");
                // 0.375 m long: a² = 6 (yy + zz − xx) / m, the product of inertia being small
                assert!((2.0 * h[longest] - 0.375).abs() < 0.01, "{entity}: {h:?}");
            }
            assert_eq!(rec.row_count(&entity, "Mesh3D:vertex_positions"), 0);
        }
        // the quill's error is in metres: each joint's unit in the error chart's legend
        let legend = rec.strings(
            &format!("{}/legend", paths::error_chart(case)),
            "Points2D:labels",
            "trial",
        );
        // trials 0 and 1, each: the joints, then the (one) bound
        let want = ["e1 [rad]", "e2 [rad]", "e3 [m]", "bound 0.008"].map(String::from);
        assert_eq!(legend, [want.clone(), want].concat(), "{legend:?}");
        let labels = rec.strings(
            &format!("{}/labels", paths::error_chart(case)),
            "Points2D:labels",
            "trial",
        );
        // the axis unit is the title's: both, the ticks are numbers
        assert!(
            labels.iter().any(|l| l.ends_with(": e_i(t) [rad | m]")),
            "{labels:?}"
        );
        let quill = paths::link(case, "quill");
        // the rod under the quill's path is a mesh of its own: the quill's is one row
        assert_eq!(rec.row_count(&quill, "Mesh3D:vertex_positions"), 1);
        assert_eq!(rec.row_count(&quill, "Boxes3D:half_sizes"), 0);
    }
    // the bound line names both units of the joints it bounds
    let bound = rec.strings(paths::ERROR_BOUND, "SeriesLines:names", "trial");
    assert!(
        !bound.is_empty() && bound.iter().all(|b| b == "bound 0.008 rad | m"),
        "{bound:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A short run of the PUMA 560 (six joints, six body links) into `dir`.
fn puma_run(dir: &Path) -> (Recording, serde_json::Value) {
    let six = |v: &str| format!("[{v},{v},{v},{v},{v},{v}]");
    let sets = [
        "robot=puma560".to_string(),
        format!("trajectory.start={}", six("0")),
        "trajectory.goal=[0.5,0.4,-0.3,0.3,0.3,0.3]".to_string(),
        format!("feedback.kp={}", six("10")),
        format!("feedback.kv={}", six("6.3")),
        format!("pso.lower={}", six("0")),
        "pso.upper=[1,0.5,0.3,0.2,0.1,0.05]".to_string(),
        format!("cases.1.gains={}", six("0.05")),
        "trials=2".to_string(),
        "pso.particles=5".to_string(),
        "pso.iterations=2".to_string(),
        "duration=0.5".to_string(),
    ];
    let mut args = vec!["run".to_string(), "experiments/paper.yaml".to_string()];
    for set in sets {
        args.extend(["--set".to_string(), set]);
    }
    args.extend(["--quiet", "--no-table", "--output"].map(String::from));
    args.push(dir.display().to_string());
    let out = rodilc_command(&args).output().unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    (
        Recording::read(&dir.join("recording.rrd")).unwrap(),
        serde_json::from_str(&summary).unwrap(),
    )
}

/// Every gain dimension of a 6-joint robot is in the swarm views: M1–M3 at the swarm's
/// path, M4–M6 at `swarm_M4-M6`, each inside its part of the PSO box, the chosen
/// gains (the global best) equal to summary.json's gains of the trial, the axes
/// labelled with their box, and a view for each in the layout. Each body link is a box.
#[test]
fn a_six_joint_robot_shows_every_gain_dimension_and_its_body_links() {
    let dir = scratch("rodilc-views", "puma");
    let (rec, summary) = puma_run(&dir);
    let upper = [1.0, 0.5, 0.3, 0.2, 0.1, 0.05];
    let trials = summary["cases"][0]["trials"].as_array().unwrap();
    for group in 0..2 {
        let path = paths::swarm_group("pso", group);
        let particles = rec.vec3_rows(&format!("{path}/particles"), "Points3D:positions", "trial");
        assert_eq!(
            particles.iter().map(|r| r.time).collect::<Vec<_>>(),
            vec![Some(1), Some(2)],
            "{path}"
        );
        for row in &particles {
            assert_eq!(row.values.len(), 5 * (2 + 1), "{path}");
            for p in &row.values {
                for d in 0..3 {
                    let bound = upper[3 * group + d] as f32;
                    assert!(
                        p[d] >= 0.0 && p[d] <= bound,
                        "{path}: {p:?} outside the box"
                    );
                }
            }
        }
        let best = rec.vec3_rows(
            &format!("{path}/global_best"),
            "Points3D:positions",
            "trial",
        );
        assert_eq!(best.len(), 2, "{path}");
        for row in &best {
            let gains: Vec<f32> = trials[row.time.unwrap() as usize]["gains"]
                .as_array()
                .unwrap()
                .iter()
                .map(|g| g.as_f64().unwrap() as f32)
                .collect();
            assert_eq!(
                row.values[0].to_vec(),
                gains[3 * group..3 * group + 3],
                "{path}"
            );
        }
        let labels = rec.strings(&format!("{path}/axis_labels"), "Points3D:labels", "trial");
        let want: Vec<String> = (3 * group..3 * group + 3)
            .map(|d| format!("M{} [0, {}]", d + 1, upper[d]))
            .collect();
        assert_eq!(labels, want, "{path}");
        // each beyond its axis' tip (the middles of M2 and M3 met on screen)
        let anchors = rec.vec3_rows(
            &format!("{path}/axis_labels"),
            "Points3D:positions",
            "trial",
        );
        assert_eq!(anchors.len(), 1, "{path}");
        for (d, anchor) in anchors[0].values.iter().enumerate() {
            let mut tip = [0f32; 3];
            tip[d] = 1.12 * upper[3 * group + d] as f32;
            assert_eq!(
                anchor.to_vec(),
                tip.to_vec(),
                "{path}: M{}",
                3 * group + d + 1
            );
        }
        assert_eq!(rec.row_count(&format!("{path}/axes"), "Arrows3D:labels"), 0);
    }
    chosen_gains_are_labelled_inside_the_view(&rec, trials, &upper);
    the_cost_legend_spans_the_swarms_costs(&rec, &dir);
    the_error_legend_of_six_joints_stays_beside_its_chart(&rec);
    the_cost_axis_shows_ticks(&rec, &summary);
    assert_eq!(paths::swarm_group("pso", 1), "/pso/swarm_M4-M6");
    assert!(rec
        .entity_paths()
        .iter()
        .all(|p| !p.starts_with("/constant/swarm")));
    for link in ["waist", "shoulder", "elbow"] {
        let entity = paths::link("pso", link);
        assert_eq!(rec.row_count(&entity, "Boxes3D:half_sizes"), 1, "{entity}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The convergence view of a short paper run whose bound the errors cross: each case's
/// marker stands at summary.json's `first_converged_trial`, at that trial's largest
/// `max |e_i|`; the cost view's series is `log10` of summary.json's costs; the bound line
/// is named with its value; the views hold the marker and the log series.
#[test]
fn the_convergence_view_marks_the_first_converged_trial_and_plots_log10_cost() {
    let dir = scratch("rodilc-views", "convergence");
    let out = rodilc_command(&[
        "run",
        "experiments/paper.yaml",
        "--set",
        "trials=4",
        "--set",
        "pso.particles=6",
        "--set",
        "pso.iterations=2",
        "--set",
        "duration=1.0",
        "--set",
        "error_bound=0.2",
        "--quiet",
        "--no-table",
        "--output",
        dir.to_str().unwrap(),
    ])
    .output()
    .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let rec = Recording::read(&dir.join("recording.rrd")).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let mut converged = 0;
    for case in summary["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let trials = case["trials"].as_array().unwrap();
        let marker = rec.scalars(&paths::metric(name, "first_converged"), "trial");
        match case["first_converged_trial"].as_u64() {
            Some(k) => {
                converged += 1;
                let peak = trials[k as usize]["max_abs_error"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(marker.len(), 1, "{name}: {marker:?}");
                assert_eq!(marker[0].time, Some(k as i64), "{name}");
                assert_eq!(marker[0].values, [peak], "{name}");
                let names = rec.strings(
                    &paths::metric(name, "first_converged"),
                    "SeriesPoints:names",
                    "trial",
                );
                assert_eq!(names, [format!("{name} converged: trial {k}")]);
            }
            None => assert!(marker.is_empty(), "{name}: {marker:?}"),
        }
        let log_cost = rec.scalars(&paths::metric(name, "log10_cost"), "trial");
        assert_eq!(log_cost.len(), trials.len(), "{name}");
        for (row, t) in log_cost.iter().zip(trials) {
            assert_eq!(row.time, t["trial"].as_i64());
            let cost = t["cost"].as_f64().unwrap();
            assert!(cost > 0.0, "{name}: cost {cost}");
            assert!(
                (row.values[0] - cost.log10()).abs() <= 1e-12 * cost.log10().abs().max(1.0),
                "{name} trial {}: {} vs log10 {cost}",
                t["trial"],
                row.values[0]
            );
        }
        let max_names = rec.strings(
            &paths::metric(name, "max_abs_error"),
            "SeriesLines:names",
            "trial",
        );
        assert_eq!(
            max_names,
            (1..=3)
                .map(|i| format!("{name} |e{i}|"))
                .collect::<Vec<_>>()
        );
    }
    assert!(converged > 0, "no case converged: {summary}");
    let bound = rec.strings(paths::ERROR_BOUND, "SeriesLines:names", "trial");
    // logged with each case's styles: the same name every time
    assert!(
        !bound.is_empty() && bound.iter().all(|b| b == "bound 0.2 rad"),
        "{bound:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The frames of `entity`'s pose (`Transform3D:translation`) of trial `trial`, in order.
fn frames_of(rec: &Recording, entity: &str, trial: i64) -> Vec<[f64; 3]> {
    rec.vec3_rows(entity, "Transform3D:translation", "trial")
        .into_iter()
        .filter(|r| r.time == Some(trial))
        .flat_map(|r| r.values)
        .map(|v| v.map(f64::from))
        .collect()
}

/// scara_rrp's prismatic quill (axis `[0, 0, -1]`, limits 0..0.2 m, joint origin
/// `[0.30, 0, 0]` of the outer arm in its robot file) hangs in a sleeve fixed to the
/// outer arm: at every frame the sleeve sits 0.30 m from the outer arm's origin in its
/// horizontal plane, the quill's origin is the sleeve's moved down by `q3` (0 at the
/// first frame, the last trial's final `q3` at the last), so it stays inside the
/// sleeve's span (0..0.2 m down); the rod reaches 0.2 m up from the quill's origin.
#[test]
fn a_prismatic_link_slides_in_a_sleeve_joined_to_its_parent() {
    let dir = scratch("rodilc-views", "sleeve");
    let rec = scara_run(&dir);
    let extent = |entity: &str| {
        let rows = rec.vec3_rows(entity, "Mesh3D:vertex_positions", "trial");
        assert_eq!(rows.len(), 1, "{entity}");
        let z: Vec<f64> = rows[0].values.iter().map(|p| f64::from(p[2])).collect();
        let xy = rows[0]
            .values
            .iter()
            .map(|p| f64::from(p[0]).hypot(f64::from(p[1])))
            .fold(0.0, f64::max);
        (
            z.iter().copied().fold(f64::INFINITY, f64::min),
            z.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            xy,
        )
    };
    for case in ["pso", "constant"] {
        let (bottom, top, sleeve_radius) = extent(&paths::sleeve(case, "quill"));
        assert!(
            (bottom + 0.2).abs() < 1e-6 && top.abs() < 1e-6,
            "{bottom} {top}"
        );
        let (rod_bottom, rod_top, rod_radius) =
            extent(&format!("{}/rod", paths::link(case, "quill")));
        assert!(
            rod_bottom.abs() < 1e-6 && (rod_top - 0.2).abs() < 1e-6,
            "{rod_bottom} {rod_top}"
        );
        // the quill's frustum radius, the sleeve 1.6 times as wide
        assert!((rod_radius - 0.012).abs() < 1e-6, "{rod_radius}");
        assert!(
            (sleeve_radius - 1.6 * 0.012).abs() < 1e-6,
            "{sleeve_radius}"
        );

        let outer = frames_of(&rec, &paths::link(case, "outer_arm"), 1);
        let sleeve = frames_of(&rec, &paths::sleeve(case, "quill"), 1);
        let quill = frames_of(&rec, &paths::link(case, "quill"), 1);
        assert!(sleeve.len() > 2 && sleeve.len() == quill.len() && sleeve.len() == outer.len());
        for ((o, s), q) in outer.iter().zip(&sleeve).zip(&quill) {
            let d = [s[0] - o[0], s[1] - o[1], s[2] - o[2]];
            assert!(
                (d[0].hypot(d[1]) - 0.30).abs() < 1e-5 && d[2].abs() < 1e-6,
                "{d:?}"
            );
            assert!(
                (q[0] - s[0]).abs() < 1e-6 && (q[1] - s[1]).abs() < 1e-6,
                "{q:?} {s:?}"
            );
            let down = s[2] - q[2];
            assert!(
                (-1e-6..=0.2 + 1e-6).contains(&down),
                "quill out of its sleeve: {down}"
            );
        }
        let q3_end = rec
            .scalars(&paths::last_trial_signal(case, "q"), "time")
            .last()
            .unwrap()
            .values[2];
        let first = sleeve[0][2] - quill[0][2];
        let last = sleeve.last().unwrap()[2] - quill.last().unwrap()[2];
        assert!(first.abs() < 1e-6, "q3 = 0 at the start: {first}");
        assert!(
            (last - q3_end).abs() < 1e-5 && q3_end > 0.05,
            "{last} vs q3 {q3_end}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The chosen gains' label of each swarm view stands above the middle of the search
/// box's top front edge (its first dimension halfway, its third 10 % above the box),
/// away from the view's edges where the ball at a corner of the box is, joined to the
/// ball by a line; it names the trial's cost and all six gains, as summary.json has them.
fn chosen_gains_are_labelled_inside_the_view(
    rec: &Recording,
    trials: &[serde_json::Value],
    upper: &[f64; 6],
) {
    for group in 0..2 {
        let path = paths::swarm_group("pso", group);
        let anchors = rec.vec3_rows(
            &format!("{path}/chosen_label"),
            "Points3D:positions",
            "trial",
        );
        let want = [
            (upper[3 * group] / 2.0) as f32,
            0.0,
            (1.1 * upper[3 * group + 2]) as f32,
        ];
        assert_eq!(anchors.len(), 2, "{path}");
        for row in &anchors {
            assert_eq!(row.values.len(), 1);
            for (a, w) in row.values[0].iter().zip(want) {
                assert!(
                    (a - w).abs() < 1e-6,
                    "{path}: {:?} vs {want:?}",
                    row.values[0]
                );
            }
        }
        let labels = rec.strings(&format!("{path}/chosen_label"), "Points3D:labels", "trial");
        let expected: Vec<String> = [1, 2]
            .map(|k: usize| {
                let t = &trials[k];
                let gains: Vec<String> = t["gains"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|g| format!("{:.4}", g.as_f64().unwrap()))
                    .collect();
                format!(
                    "chosen for trial {k} (red ball): J = {:.4e}\nM = ({})",
                    t["cost"].as_f64().unwrap(),
                    gains.join(", ")
                )
            })
            .to_vec();
        assert_eq!(labels, expected, "{path}");
        assert_eq!(
            rec.row_count(&format!("{path}/global_best"), "Points3D:labels"),
            0,
            "{path}: the ball itself carries no label"
        );
        let leader = rec.row_count(&format!("{path}/chosen_leader"), "LineStrips3D:strips");
        assert_eq!(leader, 2, "{path}");
    }
}

/// Each swarm view's colour legend, per trial: nine particles from yellow (viridis' end, the lowest
/// cost) to purple (the highest), the ends labelled with their costs; the lowest is the
/// lowest exact cost of the trial's iterations in the swarm history CSV.
fn the_cost_legend_spans_the_swarms_costs(rec: &Recording, dir: &Path) {
    let history = std::fs::read_to_string(dir.join("pso_swarm_history.csv")).unwrap();
    let header: Vec<&str> = history.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (trial, min_cost) = (column("trial"), column("min_cost"));
    let lowest = |k: usize| {
        history
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|row| row[trial] == k.to_string())
            .map(|row| row[min_cost].parse::<f64>().unwrap())
            .fold(f64::INFINITY, f64::min)
    };
    let rgba = |c: [u8; 3]| u32::from_be_bytes([c[0], c[1], c[2], 255]);
    for group in 0..2 {
        let legend = format!("{}/cost_legend", paths::swarm_group("pso", group));
        let labels = rec.strings(&legend, "Points3D:labels", "trial");
        assert_eq!(labels.len(), 2 * 9, "{legend}: nine a trial");
        for (k, labels) in labels.chunks(9).enumerate() {
            assert_eq!(
                labels[0],
                format!("lowest J {:.2e}", lowest(k + 1)),
                "{legend}"
            );
            let highest: f64 = labels[8]
                .strip_prefix("highest J ")
                .unwrap()
                .parse()
                .unwrap();
            assert!(highest >= lowest(k + 1), "{legend}: {labels:?}");
            assert!(labels[1..8].iter().all(String::is_empty), "{legend}");
        }
        for row in rec.u32_rows(&legend, "Points3D:colors", "trial") {
            assert_eq!(row.values[0], rgba([253, 231, 37]), "{legend}");
            assert_eq!(row.values[8], rgba([68, 1, 84]), "{legend}");
        }
    }
}

/// Six joints and the bound: seven legend entries in one row below the chart's time
/// labels (the last two used to run below the chart's frame, over the `5 s` label), within
/// the chart's width.
fn the_error_legend_of_six_joints_stays_beside_its_chart(rec: &Recording) {
    use recording::plot2d::{slot_width, LEGEND_TOP, WIDTH};
    for (index, case) in ["pso", "constant"].iter().enumerate() {
        let legend = format!("{}/legend", paths::error_chart(case));
        let texts = rec.strings(&legend, "Points2D:labels", "trial");
        let want: Vec<String> = (1..=6)
            .map(|i| format!("e{i}"))
            .chain(["bound 0.008".to_string()])
            .collect();
        assert_eq!(texts, [want.clone(), want.clone(), want].concat(), "{case}");
        let x0 = index as f32 * slot_width();
        for row in rec.vec2_rows(&legend, "Points2D:positions", "trial") {
            assert_eq!(row.values.len(), 7);
            for [x, y] in &row.values {
                assert_eq!(*y, LEGEND_TOP, "{case}: one row");
                assert!(*x > x0 && *x < x0 + WIDTH, "{case}: x {x}");
            }
            assert!(row.values.windows(2).all(|p| p[0][0] < p[1][0]), "{case}");
        }
    }
}

/// Each case's `log10 J` view (a view each: twelve joints do not share a legend) opens
/// on an axis holding every trial's `log10 J` of summary.json, widened to at least two
/// multiples of the power of ten that fits its span (labelled ticks of the plot's grid).
fn the_cost_axis_shows_ticks(rec: &Recording, summary: &serde_json::Value) {
    let ranges = rec.blueprint_view_axis_ranges();
    for case in summary["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let logs: Vec<f64> = case["trials"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t["cost"].as_f64().unwrap().log10())
            .collect();
        let view = format!("{name}: log10 of the cost J");
        let [lo, hi] = ranges
            .iter()
            .rev()
            .find(|(v, _)| *v == view)
            .unwrap_or_else(|| panic!("no axis range for {view}: {ranges:?}"))
            .1;
        assert!(
            logs.iter().all(|l| (lo..=hi).contains(l)),
            "{view}: {lo}..{hi} vs {logs:?}"
        );
        // two to seven grid lines of some power of ten: at least two labelled values
        let labelled = (-6..=6).any(|j| {
            let step = 10f64.powi(j);
            let ticks = ((lo / step).ceil() as i64..=(hi / step).floor() as i64).count();
            (2..=7).contains(&ticks)
        });
        assert!(labelled, "{view}: {lo}..{hi}");
    }
}

/// A SCARA whose quill has a bound of its own (0.002 m, the arms 0.008 rad): the
/// convergence view draws each bound, named with its unit and joints, at its value over
/// the trials; the error chart draws both (two lines each) and lists them in its legend;
/// the case summary gives both.
#[test]
fn joints_with_different_bounds_get_a_bound_line_each() {
    let dir = scratch("rodilc-views", "bounds");
    let rec = scara_run_with(&dir, &["error_bound=[0.008,0.008,0.002]"]);
    let names = rec.strings(paths::ERROR_BOUND, "SeriesLines:names", "trial");
    let want = ["bound 0.008 rad (e1, e2)", "bound 0.002 m (e3)"].map(String::from);
    // logged with each case's styles
    assert_eq!(names, [want.clone(), want].concat());
    let values = rec.scalars(paths::ERROR_BOUND, "trial");
    assert_eq!(
        values.iter().map(|r| r.time).collect::<Vec<_>>(),
        [Some(0), Some(0), Some(1), Some(1)],
        "{values:?}"
    );
    assert!(
        values.iter().all(|r| r.values == [0.008, 0.002]),
        "{values:?}"
    );
    for case in ["pso", "constant"] {
        let chart = paths::error_chart(case);
        let legend = rec.strings(&format!("{chart}/legend"), "Points2D:labels", "trial");
        let want = [
            "e1 [rad]",
            "e2 [rad]",
            "e3 [m]",
            "bound 0.008 (e1, e2)",
            "bound 0.002 (e3)",
        ]
        .map(String::from);
        assert_eq!(legend, [want.clone(), want].concat(), "{case}");
        // per trial, two lines (+-bound) of each bound, in its colour: both bounds fall on
        // the chart, whose range is at least 1.25 × 0.008
        let colors = rec.u32_rows(&format!("{chart}/bound"), "LineStrips2D:colors", "trial");
        assert_eq!(colors.len(), 2, "{case}: {colors:?}");
        for row in colors {
            let c = row.values;
            assert!(
                c.len() == 4 && c[0] == c[1] && c[2] == c[3] && c[0] != c[2],
                "{c:?}"
            );
        }
        let summary = rec.text_document(&paths::summary(case)).unwrap();
        assert!(
            summary.contains("- error bound: 0.008 rad (e1, e2), 0.002 m (e3)\n"),
            "{summary}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
