//! What the recording draws of robots other than the paper's arm: links without a
//! shape (`body:` with mass and inertia only) as their equivalent inertia box.

mod common;

use common::cli::{rodilc_command, scratch, text, ROOT};
use recording::paths;
use recording::readback::Recording;
use std::path::Path;

/// A short run of the SCARA (two body-only links, a frustum quill) into `dir`.
fn scara_run(dir: &Path) -> Recording {
    let out = rodilc_command(&[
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
    ])
    .output()
    .unwrap();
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
        let quill = paths::link(case, "quill");
        assert_eq!(rec.row_count(&quill, "Mesh3D:vertex_positions"), 1);
        assert_eq!(rec.row_count(&quill, "Boxes3D:half_sizes"), 0);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
