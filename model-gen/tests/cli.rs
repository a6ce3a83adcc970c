//! The `model-gen` command line as a user meets it: `check`,
//! `emit` and `stats` on good, bad and missing files, run as a real process.
//!
//! Expected values come from the robot files themselves (scanned as text here) or
//! from files this test writes, never from the generator's own output.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The nine kernels every robot gets.
const FUNCTIONS: [&str; 13] = [
    "mass_matrix",
    "christoffel",
    "coriolis_centrifugal",
    "gravity",
    "inverse_dynamics",
    "forward_dynamics",
    "inverse_dynamics_with_trig",
    "forward_dynamics_with_trig",
    "kinetic_energy",
    "potential_energy",
    "link_poses",
    "inverse_dynamics_derivatives",
    "joint_trig",
];

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Runs `model-gen ARGS` from the workspace root, with backtraces enabled so that a
/// panic would show up in stderr.
fn model_gen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_model-gen"))
        .args(args)
        .current_dir(workspace_root())
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("model-gen runs")
}

fn stdout(out: &Output) -> String {
    String::from_utf8(out.stdout.clone()).expect("stdout is utf-8")
}

fn stderr(out: &Output) -> String {
    String::from_utf8(out.stderr.clone()).expect("stderr is utf-8")
}

fn assert_no_panic(out: &Output) {
    let text = format!("{}{}", stdout(out), stderr(out));
    for marker in ["panicked", "backtrace", "RUST_BACKTRACE"] {
        assert!(!text.contains(marker), "`{marker}` in output:\n{text}");
    }
    // 101 is the exit code of a panicking Rust program
    assert_ne!(out.status.code(), Some(101), "{text}");
}

/// A scratch directory for files written by one test.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-{test}"));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `(name, joint types in chain order)` of a shipped robot file, read as plain text.
fn scan_robot_file(text: &str) -> (String, Vec<String>) {
    let name = text
        .lines()
        .find_map(|l| l.strip_prefix("name: "))
        .expect("top-level name line")
        .trim()
        .to_string();
    let kinds = text
        .match_indices("type: ")
        .map(|(i, m)| {
            text[i + m.len()..]
                .split(|c: char| !c.is_ascii_alphabetic())
                .next()
                .unwrap()
                .to_string()
        })
        .collect();
    (name, kinds)
}

fn shipped_robot_files() -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(workspace_root().join("robots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|f| f.ends_with(".yaml"))
        .map(|f| format!("robots/{f}"))
        .collect();
    files.sort();
    assert!(files.len() >= 4, "{files:?}");
    files
}

#[test]
fn check_prints_the_summary_of_every_shipped_robot() {
    for file in shipped_robot_files() {
        let text = std::fs::read_to_string(workspace_root().join(&file)).unwrap();
        let (name, kinds) = scan_robot_file(&text);
        assert!(!kinds.is_empty(), "{file}");
        let out = model_gen(&["check", &file]);
        assert!(out.status.success(), "{file}: {}", stderr(&out));
        assert_eq!(
            stdout(&out),
            format!(
                "ok: {file}: robot `{name}`, {} DOF ({})\n",
                kinds.len(),
                kinds.join(", ")
            )
        );
        assert_eq!(stderr(&out), "", "{file}");
    }
}

/// 1-based `(line, column)` of the first occurrence of `needle` in `text`.
fn position_of(text: &str, needle: &str) -> (usize, usize) {
    let offset = text.find(needle).unwrap_or_else(|| panic!("{needle}"));
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before[before.rfind('\n').map_or(0, |i| i + 1)..]
        .chars()
        .count()
        + 1;
    (line, column)
}

const FOUR_PROBLEMS: &str = "\
name: four_problems
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 0, 0], origin: [0, 0, 0] }
    body: { mass: -2.0, com: [0.1, 0, 0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02, xy: 0, xz: 0, yz: 0 } }
  - name: link2
    joint: { type: twisty, axis: [0, 0, 1], origin: [0, 0, 0.5] }
    armature: -1.0
    body: { mass: 2.0, com: [0.1, 0, 0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02, xy: 0, xz: 0, yz: 0 } }
";

#[test]
fn check_reports_every_problem_of_a_bad_file_with_position_and_field() {
    let file = scratch("check_bad").join("four_problems.yaml");
    std::fs::write(&file, FOUR_PROBLEMS).unwrap();
    let shown = file.display().to_string();
    let out = model_gen(&["check", &shown]);
    assert_no_panic(&out);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(stdout(&out), "", "nothing on stdout for a bad file");
    let err = stderr(&out);
    // (offending text, field path, message fragment)
    let expected = [
        ("[0, 0, 0], origin", "links[0].joint.axis", "zero vector"),
        ("-2.0", "links[0].body.mass", "mass must be positive"),
        (
            "twisty",
            "links[1].joint.type",
            "unknown joint type `twisty`",
        ),
        ("-1.0", "links[1].armature", "must not be negative"),
    ];
    for (needle, field, message) in expected {
        let (line, column) = position_of(FOUR_PROBLEMS, needle);
        let head = format!("error: {shown}:{line}:{column}: {field}: ");
        let line_text = err
            .lines()
            .find(|l| l.starts_with(&head))
            .unwrap_or_else(|| panic!("no `{head}` in:\n{err}"));
        assert!(line_text.contains(message), "{line_text}");
    }
    assert_eq!(err.matches("error: ").count(), expected.len(), "{err}");
    // every diagnostic says what to do
    assert_eq!(err.matches("\n  help: ").count(), expected.len(), "{err}");
}

#[test]
fn every_file_of_the_invalid_corpus_fails_check_cleanly() {
    let dir = workspace_root().join("robot/tests/invalid");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 25, "{}", files.len());
    for file in files {
        let shown = file.display().to_string();
        let out = model_gen(&["check", &shown]);
        assert_no_panic(&out);
        assert_eq!(out.status.code(), Some(1), "{shown}");
        assert_eq!(stdout(&out), "", "{shown}");
        let err = stderr(&out);
        assert!(err.starts_with(&format!("error: {shown}:")), "{err}");
    }
}

#[test]
fn emit_prints_parseable_code_with_the_generated_header() {
    let out = model_gen(&["emit", "robots/paper_arm.yaml"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let code = stdout(&out);
    assert_eq!(
        code.lines().next().unwrap(),
        "// @generated by model-gen from robots/paper_arm.yaml. Do not edit."
    );
    let file = syn::parse_file(&code).expect("emitted code parses");
    // the `impl RobotModel<3> for PaperArm` block holds every kernel
    let kernels: BTreeSet<String> = file
        .items
        .iter()
        .filter_map(|item| match item {
            syn::Item::Impl(imp) => Some(imp),
            _ => None,
        })
        .filter(|imp| {
            let self_ty = &imp.self_ty;
            let trait_path = imp.trait_.as_ref().map(|(_, path, _)| path);
            quote::quote!(#self_ty).to_string() == "PaperArm"
                && trait_path.is_some_and(|p| quote::quote!(#p).to_string() == "RobotModel < 3 >")
        })
        .flat_map(|imp| imp.items.iter())
        .filter_map(|item| match item {
            syn::ImplItem::Fn(f) => Some(f.sig.ident.to_string()),
            _ => None,
        })
        .collect();
    let mut expected: BTreeSet<String> = FUNCTIONS.iter().map(|f| f.to_string()).collect();
    expected.insert("nominal_params".into());
    assert_eq!(kernels, expected);
    // the registry of a one-robot listing
    assert!(code.contains("pub static ROBOTS"));
    assert!(code.contains("pub fn visit_robot"));
}

#[test]
fn emit_of_a_bad_file_prints_no_code() {
    let file = scratch("emit_bad").join("four_problems.yaml");
    std::fs::write(&file, FOUR_PROBLEMS).unwrap();
    let out = model_gen(&["emit", &file.display().to_string()]);
    assert_no_panic(&out);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(stdout(&out), "");
    assert_eq!(stderr(&out).matches("error: ").count(), 4);
}

/// Op counts of one function in the `stats` table: name, then integer columns, then
/// the emission time.
fn table_row(table: &str, function: &str) -> Vec<u64> {
    let row = table
        .lines()
        .find(|l| l.split_whitespace().next() == Some(function))
        .unwrap_or_else(|| panic!("no row for {function} in:\n{table}"));
    let cells: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(cells.len(), 9, "{row}");
    cells[8].parse::<f64>().expect("emit time");
    cells[1..8]
        .iter()
        .map(|c| {
            c.parse()
                .unwrap_or_else(|_| panic!("`{c}` is not an integer in `{row}`"))
        })
        .collect()
}

#[test]
fn stats_lists_every_function_in_the_table_and_the_json() {
    let table_out = model_gen(&["stats", "robots/paper_arm.yaml"]);
    assert!(table_out.status.success(), "{}", stderr(&table_out));
    let table = stdout(&table_out);
    assert!(table.starts_with("robot `paper_arm`: 3 DOF"), "{table}");
    let header: Vec<&str> = table.lines().nth(1).unwrap().split_whitespace().collect();
    assert_eq!(
        header,
        ["function", "adds", "muls", "fused", "divs", "negs", "trig", "temps", "emit", "ms"]
    );

    let json_out = model_gen(&["stats", "--json", "robots/paper_arm.yaml"]);
    assert!(json_out.status.success(), "{}", stderr(&json_out));
    let json: serde_json::Value =
        serde_json::from_str(&stdout(&json_out)).expect("stats --json is valid json");
    assert_eq!(json["robot"], "paper_arm");
    assert_eq!(json["dof"], 3);
    for key in ["graph_nodes", "lines"] {
        assert!(json[key].as_u64().is_some_and(|n| n > 0), "{key}: {json}");
    }
    for key in ["derive_ms", "format_ms"] {
        assert!(
            json[key].as_f64().is_some_and(|t| t >= 0.0),
            "{key}: {json}"
        );
    }
    let functions = json["functions"].as_array().expect("functions array");
    let names: Vec<&str> = functions
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, FUNCTIONS);

    let columns = [
        "adds",
        "muls",
        "fused",
        "divs",
        "negs",
        "trig",
        "temporaries",
    ];
    for f in functions {
        let name = f["name"].as_str().unwrap();
        let counts: Vec<u64> = columns
            .iter()
            .map(|c| {
                f[c].as_u64()
                    .unwrap_or_else(|| panic!("{name}.{c} is not an integer: {f}"))
            })
            .collect();
        assert!(f["emit_ms"].as_f64().is_some(), "{f}");
        // the table and the JSON describe the same code
        assert_eq!(table_row(&table, name), counts, "{name}");
        // for this all-revolute arm every kernel computes sin/cos, except those
        // handed them by `joint_trig`, which only computes sin/cos
        let given_trig = name.ends_with("_with_trig");
        assert_eq!(counts[5] > 0, !given_trig, "{name}: {f}");
        assert_eq!(
            counts[0] + counts[1] + counts[2] > 0,
            name != "joint_trig",
            "{name}: {f}"
        );
    }
    // sharing the trig changes nothing else
    let by_name = |n: &str| functions.iter().find(|f| f["name"] == n).unwrap();
    for kernel in ["inverse_dynamics", "forward_dynamics"] {
        let (plain, shared) = (by_name(kernel), by_name(&format!("{kernel}_with_trig")));
        for c in ["adds", "muls", "fused", "divs", "negs", "temporaries"] {
            assert_eq!(plain[c], shared[c], "{kernel}.{c}");
        }
    }
    // a(q) is a polynomial in sin/cos and the parameters: no division; solving for
    // qdd divides (by the pivots of the factorisation)
    assert_eq!(functions[0]["divs"], 0);
    assert!(functions[5]["divs"].as_u64().unwrap() > 0);
}

#[test]
fn a_missing_file_gives_a_clear_error_for_every_command() {
    let missing = "robots/does_not_exist.yaml";
    for args in [
        vec!["check", missing],
        vec!["emit", missing],
        vec!["stats", missing],
        vec!["stats", "--json", missing],
    ] {
        let out = model_gen(&args);
        assert_no_panic(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert_eq!(stdout(&out), "", "{args:?}");
        let err = stderr(&out);
        assert!(
            err.starts_with(&format!("error: {missing}: cannot read robot file: ")),
            "{args:?}: {err}"
        );
        assert!(err.contains("no such file"), "{err}");
        assert!(err.contains("help: "), "{err}");
    }
}

#[test]
fn a_file_that_is_not_utf8_is_located() {
    let file = scratch("not_utf8").join("latin1.yaml");
    std::fs::write(&file, b"name: arm\n# caf\xe9\n").unwrap();
    let shown = file.display().to_string();
    let out = model_gen(&["check", &shown]);
    assert_no_panic(&out);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.starts_with(&format!("error: {shown}:2:")), "{err}");
    assert!(err.contains("utf-8"), "{err}");
}

/// `model-gen emit FILE | head -1`: the reader closes the pipe early; the tool
/// stops quietly (exit 0) instead of panicking on the failed write.
#[test]
fn emit_into_a_closed_pipe_stops_quietly() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_model-gen"))
        .args(["emit", "robots/puma560.yaml"])
        .current_dir(workspace_root())
        .env("RUST_BACKTRACE", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("model-gen runs");
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    // the reader is dropped here: the rest of the ~3000 lines hit a closed pipe
    let out = child.wait_with_output().unwrap();
    assert!(first.starts_with("// @generated"), "{first}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.status.success(), "{:?}: {stderr}", out.status);
}

#[test]
fn check_warns_at_each_value_it_snaps_to_zero_and_still_succeeds() {
    let dir = scratch("snap");
    let file = dir.join("noisy.yaml");
    let text = "\
name: noisy
gravity: [0.0, 0.0, -9.81]
links:
  - name: link1
    joint: { type: revolute, axis: [0, 4.9e-12, 1], origin: [0, 0, 0.3] }
    body: { mass: 1.0, com: [0.1, 0.0, 0.0], inertia: { xx: 0.1, yy: 0.1, zz: 0.1 } }
";
    std::fs::write(&file, text).unwrap();
    let out = model_gen(&["check", file.to_str().unwrap()]);
    assert_no_panic(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    let (line, column) = position_of(text, "[0, 4.9e-12, 1]");
    assert_eq!(
        stderr(&out).lines().next().unwrap(),
        format!(
            "warning: {}:{line}:{column}: links[0].joint.axis: set 1 component of the joint axis to 0 (y = 4.9e-12; each within 1.0e-9 of zero)",
            file.display()
        )
    );
    assert!(stdout(&out).starts_with("ok: "), "{}", stdout(&out));
    // with snapping off the value is kept and nothing is said
    std::fs::write(&file, text.replace("links:", "snap_tolerance: 0\nlinks:")).unwrap();
    let out = model_gen(&["check", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(stderr(&out), "");
}

#[test]
fn eval_prints_the_interpreted_dynamics_as_json_and_refuses_bad_states() {
    let file = "robots/scara_rrp.yaml";
    let out = model_gen(&[
        "eval",
        file,
        "--q",
        "0.1,-0.2,0.05",
        "--qd",
        "0.3,0.1,-0.2",
        "--tau",
        "1,2,-3",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let robot = robot::load::load_robot_file(&workspace_root().join(file)).unwrap();
    let state = model_gen::evaluate::State {
        q: vec![0.1, -0.2, 0.05],
        qd: vec![0.3, 0.1, -0.2],
        qdd: None,
        tau: Some(vec![1.0, 2.0, -3.0]),
        derivatives: false,
    };
    let expected = model_gen::evaluate::dynamics_json(&robot, &state).unwrap();
    assert_eq!(
        stdout(&out),
        format!("{}\n", serde_json::to_string_pretty(&expected).unwrap())
    );
    assert!(stdout(&out).contains("\"forward_dynamics\""));
    assert!(!stdout(&out).contains("\"inverse_dynamics\""));
    for (args, message) in [
        (
            vec!["--q", "0.1,0.2"],
            "error: --q: expected 3 values (one per joint of robot `scara_rrp`), found 2",
        ),
        (
            vec!["--q", "0,0,0", "--qdd", "0,inf,0"],
            "error: --qdd: inf is not a finite number",
        ),
        (
            vec!["--q", "0,0,0", "--derivatives"],
            "error: --derivatives: nothing to differentiate\nhelp: give `--qdd` for the derivatives of the inverse dynamics, `--tau` for those of the forward dynamics",
        ),
    ] {
        let mut all = vec!["eval", file];
        all.extend(args);
        let out = model_gen(&all);
        assert_no_panic(&out);
        assert_eq!(out.status.code(), Some(1));
        assert!(stderr(&out).starts_with(message), "{}", stderr(&out));
    }
}
