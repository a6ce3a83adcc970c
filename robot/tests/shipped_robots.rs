//! Every shipped robot (robots/*.yaml) and the 7-DOF bench fixture load, carry the
//! values their sources give (docs/method.md §2 for the paper arm), and survive
//! `robot_to_yaml` → `load_robot_str` to the bit.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use robot::load::{load_robot_dir, load_robot_file, load_robot_str};
use robot::model::{JointKind, Robot, Shape};
use robot::write::robot_to_yaml;

fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

fn fixture_arm7() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../model-gen/benches/fixtures/arm7.yaml")
}

fn shipped() -> Vec<Robot> {
    load_robot_dir(&robots_dir()).unwrap_or_else(|e| panic!("{e}"))
}

fn robot(name: &str) -> Robot {
    shipped()
        .into_iter()
        .find(|r| r.name == name)
        .unwrap_or_else(|| panic!("no robot {name}"))
}

/// Every number of a robot as bits, in a fixed order (PartialEq on f64 would let
/// 0.0 == -0.0 pass).
fn number_bits(r: &Robot) -> Vec<u64> {
    let mut v: Vec<f64> = r.gravity.to_vec();
    for l in &r.links {
        v.extend(l.joint.axis);
        v.extend(l.joint.origin);
        let lim = l.joint.limits;
        for x in [lim.lower, lim.upper, lim.velocity, lim.effort] {
            v.push(x.unwrap_or(f64::from_bits(0x7ff8_dead_beef_0001)));
        }
        v.push(l.armature);
        v.push(l.body.mass);
        v.extend(l.body.com);
        v.extend(l.body.inertia.iter().flatten());
        if let Some(Shape::Frustum {
            direction,
            length,
            base_radius,
            tip_radius,
        }) = &l.shape
        {
            v.extend(direction);
            v.extend([*length, *base_radius, *tip_radius]);
        }
    }
    v.into_iter().map(f64::to_bits).collect()
}

#[test]
fn the_robot_directory_holds_the_six_shipped_robots_in_file_name_order() {
    let names: Vec<String> = shipped().into_iter().map(|r| r.name).collect();
    assert_eq!(
        names,
        [
            "paper_arm",
            "paper_arm_no_armature",
            "planar_2link",
            "puma560",
            "scara_rrp",
            "scara_rrpr"
        ]
    );
    let dofs: Vec<usize> = shipped().iter().map(Robot::dof).collect();
    assert_eq!(dofs, [3, 3, 2, 6, 3, 4]);
}

#[test]
fn every_robot_round_trips_through_the_writer_to_the_bit() {
    let mut all = shipped();
    all.push(load_robot_file(&fixture_arm7()).unwrap_or_else(|e| panic!("{e}")));
    for r in &all {
        let text = robot_to_yaml(r);
        let again = load_robot_str(&text, &r.source)
            .unwrap_or_else(|e| panic!("{}: written file does not load:\n{e}\n{text}", r.name));
        assert_eq!(&again, r, "{}\n{text}", r.name);
        assert_eq!(number_bits(&again), number_bits(r), "{}", r.name);
        // Writing is deterministic and a fixed point.
        assert_eq!(robot_to_yaml(&again), text);
    }
}

#[test]
fn frustum_links_are_written_as_frustums() {
    let text = robot_to_yaml(&robot("paper_arm"));
    assert_eq!(text.matches("    frustum:\n").count(), 3, "{text}");
    assert!(!text.contains("    body:\n"), "{text}");
    let text = robot_to_yaml(&robot("puma560"));
    assert_eq!(text.matches("    body:\n").count(), 6, "{text}");
}

/// Independent reference for a frustum along a coordinate axis: slicing into disks
/// (Simpson), returning (com distance, axial moment, transverse moment about the COM).
fn sliced_frustum(mass: f64, length: f64, r0: f64, r1: f64) -> (f64, f64, f64) {
    let n = 2000;
    let h = length / n as f64;
    let rho = |s: f64| r0 + (r1 - r0) * s / length;
    let simpson = |f: &dyn Fn(f64) -> f64| {
        let mut sum = f(0.0) + f(length);
        for i in 1..n {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
        }
        sum * h / 3.0
    };
    let area = |s: f64| PI * rho(s).powi(2);
    let volume = simpson(&area);
    let density = mass / volume;
    let sc = simpson(&|s| s * area(s)) / volume;
    let axial = simpson(&|s| 0.5 * rho(s).powi(2) * density * area(s));
    let transverse = simpson(&|s| (0.25 * rho(s).powi(2) + (s - sc).powi(2)) * density * area(s));
    (sc, axial, transverse)
}

#[test]
fn paper_arm_matches_spec_section_2() {
    // (axis, origin, direction index, length, base radius, tip radius, mass)
    let table = [
        ([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], 2, 0.5, 0.05, 0.04, 4.0),
        ([0.0, 1.0, 0.0], [0.0, 0.0, 0.5], 0, 0.4, 0.04, 0.03, 3.0),
        ([0.0, 1.0, 0.0], [0.4, 0.0, 0.0], 0, 0.3, 0.03, 0.02, 2.0),
    ];
    for (name, armature) in [("paper_arm", 1.0), ("paper_arm_no_armature", 0.0)] {
        let r = robot(name);
        assert_eq!(r.gravity, [0.0, 0.0, -9.81]);
        assert_eq!(r.dof(), 3);
        for (link, (axis, origin, dir, length, r0, r1, mass)) in r.links.iter().zip(table) {
            assert_eq!(link.joint.kind, JointKind::Revolute);
            assert_eq!(link.joint.axis, axis);
            assert_eq!(link.joint.origin, origin);
            assert_eq!(link.armature, armature);
            assert_eq!(link.body.mass, mass);
            let mut direction = [0.0; 3];
            direction[dir] = 1.0;
            assert_eq!(
                link.shape,
                Some(Shape::Frustum {
                    direction,
                    length,
                    base_radius: r0,
                    tip_radius: r1
                })
            );
            let (sc, axial, transverse) = sliced_frustum(mass, length, r0, r1);
            for k in 0..3 {
                let want = if k == dir { sc } else { 0.0 };
                assert!(
                    (link.body.com[k] - want).abs() < 1e-12,
                    "{name} {}",
                    link.name
                );
                for c in 0..3 {
                    let want = match (k == c, k == dir) {
                        (false, _) => 0.0,
                        (true, true) => axial,
                        (true, false) => transverse,
                    };
                    let got = link.body.inertia[k][c];
                    assert!(
                        (got - want).abs() <= 1e-10 * want.abs().max(1e-12),
                        "{name} {} J[{k}][{c}] = {got}, sliced {want}",
                        link.name
                    );
                }
            }
        }
    }
    // Link 1 by hand: s_c = L (R² + 2Rr + 3r²) / (4 (R² + Rr + r²)) = 0.00565 / 0.0244.
    assert!((robot("paper_arm").links[0].body.com[2] - 0.00565 / 0.0244).abs() < 1e-15);
}

#[test]
fn planar_2link_carries_the_textbook_parameters() {
    let r = robot("planar_2link");
    assert_eq!(r.gravity, [0.0, -9.81, 0.0]);
    let l1 = &r.links[0];
    let l2 = &r.links[1];
    assert_eq!(
        (l1.joint.axis, l2.joint.axis),
        ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0])
    );
    assert_eq!(l2.joint.origin, [1.0, 0.0, 0.0]); // l1
    assert_eq!((l1.body.mass, l2.body.mass), (1.0, 0.8));
    assert_eq!(
        (l1.body.com, l2.body.com),
        ([0.5, 0.0, 0.0], [0.4, 0.0, 0.0])
    );
    assert_eq!(
        (l1.body.inertia[2][2], l2.body.inertia[2][2]),
        (0.0834, 0.0427)
    );
    assert!(l1.shape.is_none() && l2.shape.is_none());
}

#[test]
fn scara_has_a_prismatic_steel_quill() {
    let r = robot("scara_rrp");
    let kinds: Vec<JointKind> = r.links.iter().map(|l| l.joint.kind).collect();
    assert_eq!(
        kinds,
        [
            JointKind::Revolute,
            JointKind::Revolute,
            JointKind::Prismatic
        ]
    );
    let quill = &r.links[2];
    assert_eq!(quill.joint.axis, [0.0, 0.0, -1.0]);
    let volume = PI * 0.012 * 0.012 * 0.25;
    assert!((quill.body.mass - 7850.0 * volume).abs() < 1e-12);
    // A cylinder: COM halfway down, I_axial = m R²/2, I_trans = m (3R² + L²)/12.
    let m = quill.body.mass;
    assert!((quill.body.com[2] + 0.125).abs() < 1e-15);
    assert!((quill.body.inertia[2][2] - m * 0.012 * 0.012 / 2.0).abs() < 1e-15);
    let it = m * (3.0 * 0.012 * 0.012 + 0.25 * 0.25) / 12.0;
    assert!((quill.body.inertia[0][0] - it).abs() < 1e-15);
    assert_eq!(quill.joint.limits.upper, Some(0.2));
    // Products of inertia are exercised here.
    assert_eq!(r.links[0].body.inertia[0][2], -0.004);
    assert_eq!(r.links[1].body.inertia[1][2], -0.0002);
}

#[test]
fn puma560_carries_armstrong_corke_values() {
    let r = robot("puma560");
    assert_eq!(r.dof(), 6);
    let masses: Vec<f64> = r.links.iter().map(|l| l.body.mass).collect();
    assert_eq!(masses, [20.0, 17.4, 4.8, 0.82, 0.34, 0.09]);
    // Armature = Jm G² from Corke's mdl_puma560.
    let jm_g = [
        (200e-6, 62.6111),
        (200e-6, 107.815),
        (200e-6, 53.7063),
        (33e-6, 76.0364),
        (33e-6, 71.923),
        (33e-6, 76.686),
    ];
    for (l, (jm, g)) in r.links.iter().zip(jm_g) {
        assert!((l.armature - jm * g * g).abs() < 1e-6, "{}", l.name);
    }
    let axes: Vec<[f64; 3]> = r.links.iter().map(|l| l.joint.axis).collect();
    let z = [0.0, 0.0, 1.0];
    let my = [0.0, -1.0, 0.0];
    assert_eq!(axes, [z, my, my, z, my, z]);
    // Wrist centre at q = 0: sum of origins = DH o4 = (0.4521, -0.15005, 0.4318).
    let mut p = [0.0; 3];
    for l in &r.links {
        for k in 0..3 {
            p[k] += l.joint.origin[k];
        }
    }
    for (got, want) in p.iter().zip([0.4521, -0.15005, 0.4318]) {
        assert!((got - want).abs() < 1e-12, "{p:?}");
    }
    // Shoulder COM: o2 + Rx(pi/2) r2 with r2 = (-0.3638, 0.006, 0.2275).
    let c2 = r.links[1].body.com;
    for (got, want) in c2.iter().zip([0.4318 - 0.3638, -0.2275, 0.006]) {
        assert!((got - want).abs() < 1e-12, "{c2:?}");
    }
}

#[test]
fn arm7_fixture_is_a_seven_dof_chain_with_products_of_inertia() {
    let r = load_robot_file(&fixture_arm7()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.dof(), 7);
    let with_products = r
        .links
        .iter()
        .filter(|l| {
            let j = l.body.inertia;
            j[0][1] != 0.0 || j[0][2] != 0.0 || j[1][2] != 0.0
        })
        .count();
    assert!(with_products >= 5, "{with_products}");
}

/// The fenced block after `marker` in robots/README.md.
fn readme_block(marker: &str) -> String {
    let readme = std::fs::read_to_string(robots_dir().join("README.md")).unwrap();
    let start = readme.find(marker).unwrap_or_else(|| panic!("no {marker}")) + marker.len();
    let end = readme[start..].find("```").unwrap() + start;
    readme[start..end].to_owned()
}

#[test]
fn readme_example_loads_and_its_documented_errors_are_the_real_ones() {
    let example = readme_block("## A fully commented example\n\n```yaml\n");
    let path = Path::new("robots/example_arm.yaml");
    let r = load_robot_str(&example, path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.name, "example_arm");
    assert_eq!(r.links[0].body.inertia[0][2], -0.002);
    assert_eq!(r.links[1].joint.kind, JointKind::Prismatic);

    let broken = example
        .replace("mass: 4.0 ", "mass: -4.0")
        .replace("type: prismatic", "type: slider")
        .replace("length: 0.4 ", "lenght: 0.4");
    let err = load_robot_str(&broken, path).unwrap_err();
    let documented = readme_block("every robot file, then fail. Each problem names the file, the line and column of the\noffending value, the field path, what is wrong, and what to do:\n\n```text\n");
    assert_eq!(err.to_string() + "\n", documented);
    assert_eq!(err.len(), 4, "{err}");
}
