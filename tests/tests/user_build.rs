//! The build as a user runs it: a copy of the workspace's
//! generator crates and robots in a temporary directory, built with a real
//! `cargo build --offline`, then changed the way a user changes it: a new robot, a
//! bad robot, a touched file, two files defining the same robot, a robot imported from a
//! real URDF.
//!
//! The copy is a minimal workspace (members `robot`, `model-gen` and `generated`) whose
//! `Cargo.toml` is the real one with only the member list changed, with the real
//! `Cargo.lock` and `.cargo/config.toml`. Its target directory is a cache under this
//! workspace's `target/tmp`, so registry crates are compiled once and then reused;
//! every artifact of `robot`, `model-gen` and `generated` is deleted from the cache first and
//! the test checks that cargo really compiled them (`"fresh": false`).
//!
//! Warm (registry crates already in the cache) this takes about a minute on a 2-core
//! machine, most of it the 12-joint and KUKA iiwa builds; cold, the registry crates are
//! compiled first. Run it alone with
//! `cargo test -p rodilc-tests --test user_build -- --nocapture` (prints the steps).

mod urdf_reference;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant, SystemTime};

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

/// The package name in a crate's `Cargo.toml`.
fn package_name(manifest: &Path) -> String {
    std::fs::read_to_string(manifest)
        .unwrap()
        .lines()
        .find_map(|l| l.trim().strip_prefix("name = \""))
        .and_then(|rest| rest.split('"').next())
        .unwrap_or_else(|| panic!("no package name in {}", manifest.display()))
        .to_string()
}

/// The packages that `roots` (package names) depend on, themselves included,
/// transitively, as `Cargo.lock` lists them (every kind of dependency).
fn lock_closure(repo: &Path, roots: &[String]) -> std::collections::HashSet<String> {
    let lock = std::fs::read_to_string(repo.join("Cargo.lock")).unwrap();
    let mut dependencies: std::collections::HashMap<String, Vec<String>> = Default::default();
    for entry in lock.split("[[package]]").skip(1) {
        let name = entry
            .lines()
            .find_map(|l| l.strip_prefix("name = \""))
            .and_then(|rest| rest.split('"').next())
            .expect("a name in every Cargo.lock entry")
            .to_string();
        let list = entry
            .split_once("dependencies = [")
            .map_or("", |(_, rest)| rest.split(']').next().unwrap_or(""));
        let names = list
            .split(',')
            .filter_map(|d| d.trim().trim_matches('"').split(' ').next())
            .filter(|d| !d.is_empty())
            .map(str::to_string);
        dependencies.entry(name).or_default().extend(names);
    }
    let mut closure = std::collections::HashSet::new();
    let mut pending: Vec<String> = roots.to_vec();
    while let Some(name) = pending.pop() {
        if closure.insert(name.clone()) {
            pending.extend(dependencies.get(&name).into_iter().flatten().cloned());
        }
    }
    closure
}

/// The real root manifest with `members = ["robot", "model-gen", "generated"]`, without
/// `default-members`, and without the profile overrides of packages outside those
/// members' dependencies (the members left out, and what only they use: cargo would
/// warn about them); everything else verbatim.
fn minimal_manifest(repo: &Path, real: &str) -> String {
    let kept = ["robot", "model-gen", "generated"];
    let kept_packages: Vec<String> = kept
        .iter()
        .map(|m| package_name(&repo.join(m).join("Cargo.toml")))
        .collect();
    let needed = lock_closure(repo, &kept_packages);
    let mut out = String::new();
    let mut table = String::new();
    let mut skipping = false;
    for line in real.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with('[') {
            table = trimmed.to_string();
            let overridden = table
                .split_once(".package.")
                .map(|(_, rest)| rest.trim_end_matches(']').trim_matches('"'));
            skipping = overridden.is_some_and(|p| p != "*" && !needed.contains(p));
        }
        if skipping {
            continue;
        }
        if table == "[workspace]" && trimmed.starts_with("members") {
            out.push_str("members = [\"robot\", \"model-gen\", \"generated\"]\n");
            continue;
        }
        if table == "[workspace]" && trimmed.starts_with("default-members") {
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    assert!(
        out.contains("members = [\"robot\", \"model-gen\", \"generated\"]"),
        "no `members` line found in the root Cargo.toml"
    );
    out
}

/// Removes every artifact of the workspace's own crates from the shared cache, so
/// that they are compiled (and the build script run) from scratch; registry crates
/// stay.
fn forget_workspace_crates(target: &Path) {
    let ours = [
        "generated-",
        "generated.",
        "libgenerated",
        "model-gen-",
        "model_gen-",
        "libmodel_gen",
        "robot-",
        "librobot",
        "build_script_build-",
        "registry_probe",
    ];
    for sub in [
        "",
        "build",
        ".fingerprint",
        "deps",
        "incremental",
        "examples",
    ] {
        let dir = target.join("debug").join(sub);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries {
            let entry = entry.unwrap();
            let name = entry.file_name().to_string_lossy().into_owned();
            if ours.iter().any(|p| name.starts_with(p)) {
                let path = entry.path();
                if entry.file_type().unwrap().is_dir() {
                    std::fs::remove_dir_all(&path).unwrap();
                } else {
                    std::fs::remove_file(&path).unwrap();
                }
            }
        }
    }
}

struct Workspace {
    root: PathBuf,
    target: PathBuf,
    started: Instant,
}

impl Workspace {
    fn cargo(&self, args: &[&str]) -> Output {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| env!("CARGO").into());
        self.run_cargo(Command::new(cargo), args)
    }

    /// `cargo ARGS` under `/usr/bin/time`: its output and the largest resident set
    /// of any process of the build, in bytes.
    fn cargo_measured(&self, args: &[&str]) -> (Output, u64) {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| env!("CARGO").into());
        let report = self.target.join("time-report.txt");
        let mut time = Command::new("/usr/bin/time");
        time.arg("-o").arg(&report).args(["-f", "%M"]).arg(cargo);
        let out = self.run_cargo(time, args);
        let kib: u64 = std::fs::read_to_string(&report)
            .unwrap_or_else(|e| {
                panic!("/usr/bin/time (Debian package `time`) wrote no report: {e}")
            })
            .trim()
            .parse()
            .unwrap();
        eprintln!("    max resident set: {:.2} GB", kib as f64 * 1024.0 / 1e9);
        (out, kib * 1024)
    }

    fn run_cargo(&self, mut command: Command, args: &[&str]) -> Output {
        let start = Instant::now();
        let out = command
            .args(args)
            .arg("--offline")
            .current_dir(&self.root)
            .env("CARGO_TARGET_DIR", &self.target)
            .env("CARGO_TERM_COLOR", "never")
            // a panic anywhere would print a backtrace, which the test looks for
            .env("RUST_BACKTRACE", "1")
            // a user's build needs no bigger rustc stack than the default
            .env_remove("RUST_MIN_STACK")
            .output()
            .expect("cargo runs");
        eprintln!(
            "[{:5.1} s] cargo {} ({:.1} s, {})",
            self.started.elapsed().as_secs_f64(),
            args.join(" "),
            start.elapsed().as_secs_f64(),
            out.status
        );
        // a user's build of the shipped crates is warning-free (cargo and rustc)
        assert!(
            !text(&out.stderr).contains("warning"),
            "`cargo {}` warns:\n{}",
            args.join(" "),
            text(&out.stderr)
        );
        out
    }

    /// What the registry probe prints: every robot, then, for `robot`, its values at
    /// q = 0.3 (see `REGISTRY_PROBE`).
    fn probe(&self, robot: Option<&str>) -> String {
        let mut args = vec![
            "run",
            "-q",
            "-p",
            "generated",
            "--example",
            "registry_probe",
        ];
        args.extend(robot);
        let out = self.cargo(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stdout)
    }

    fn build(&self) -> Output {
        self.cargo(&["build", "-p", "generated"])
    }

    fn robot(&self, file: &str) -> PathBuf {
        self.root.join("robots").join(file)
    }
}

impl Drop for Workspace {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("workspace kept for inspection: {}", self.root.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.root);
        }
    }
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn assert_no_panic(out: &Output) {
    let all = format!("{}{}", text(&out.stdout), text(&out.stderr));
    for marker in [
        "panicked",
        "backtrace",
        "RUST_BACKTRACE",
        "failed to run custom build",
    ] {
        assert!(
            !all.contains(marker),
            "`{marker}` in the build output:\n{all}"
        );
    }
}

fn camel_case(snake: &str) -> String {
    snake
        .split('_')
        .map(|part| {
            let mut chars = part.chars();
            chars
                .next()
                .map(|c| c.to_ascii_uppercase().to_string() + chars.as_str())
                .unwrap_or_default()
        })
        .collect()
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

fn modified(path: &Path) -> SystemTime {
    std::fs::metadata(path).unwrap().modified().unwrap()
}

/// `(name, file)` of every robot file of a `robots/` directory.
fn robot_names(dir: &Path) -> Vec<(String, String)> {
    let mut robots: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .map(|p| {
            let yaml = std::fs::read_to_string(&p).unwrap();
            let name = yaml
                .lines()
                .find_map(|l| l.strip_prefix("name: "))
                .expect("a top-level name line")
                .trim()
                .to_string();
            (name, p.file_name().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    robots.sort();
    robots
}

/// A program a user might write against the crate: lists the registry and
/// evaluates one robot through its `f64` interface.
const REGISTRY_PROBE: &str = r#"
fn line(key: &str, values: &[f64]) {
    println!("{key} {}", values.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(" "));
}

fn main() {
    for robot in generated::ROBOTS {
        println!("robot {} {} {}", robot.name, robot.dof, robot.source);
    }
    if let Some(name) = std::env::args().nth(1) {
        let robot = generated::ROBOTS.iter().find(|r| r.name == name).expect("registered");
        let d = robot.dynamics;
        let (q, qd, tau) = (vec![0.3; robot.dof], vec![0.2; robot.dof], vec![0.1; robot.dof]);
        line("mass_matrix", &d.mass_matrix(&q).unwrap().concat());
        line("gravity", &d.gravity(&q).unwrap());
        line("christoffel", &d.christoffel(&q).unwrap().concat().concat());
        line("forward_dynamics", &d.forward_dynamics(&q, &qd, &tau).unwrap());
    }
}
"#;

/// One prismatic joint lifting a body: `a = m + armature`, `Qg = m g . axis`.
const NEW_ROBOT: &str = "\
# one prismatic joint lifting a 2 kg body along z, with a 0.5 kg armature
name: e2e_lift
gravity: [0.0, 0.0, -9.81]
links:
  - name: carriage
    joint: { type: prismatic, axis: [0, 0, 1], origin: [0, 0, 0] }
    armature: 0.5
    body: { mass: 2.0, com: [0.1, 0, 0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02, xy: 0, xz: 0, yz: 0 } }
";

const BAD_ROBOT: &str = "\
name: e2e_broken
gravity: [0.0, 0.0, -9.81]
links:
  - name: base
    joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }
    body: { mass: 0.0, com: [0, 0, 0], inertia: { xx: 0.01, yy: 0.01, zz: 0.01, xy: 0, xz: 0, yz: 0 } }
  - name: base
    joint: { type: prismatic, axis: [0, 0, 1], origin: [0, 0, 0.5] }
    frustum: { direction: [0, 0, 1], length: -0.5, base_radius: 0.05, tip_radius: 0.04, mass: 1.0 }
";

fn values_after(stdout: &str, key: &str) -> Vec<f64> {
    stdout
        .lines()
        .find_map(|l| l.strip_prefix(key))
        .unwrap_or_else(|| panic!("no `{key}` line in:\n{stdout}"))
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect()
}

/// Copies the crates, robots and configuration into a fresh directory.
fn user_workspace(repo: &Path, started: Instant) -> Workspace {
    let root = std::env::temp_dir().join(format!("rodilc-user-build-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    for dir in ["robot", "model-gen", "generated", "robots", ".cargo"] {
        if repo.join(dir).exists() {
            copy_dir(&repo.join(dir), &root.join(dir));
        }
    }
    std::fs::copy(repo.join("Cargo.lock"), root.join("Cargo.lock")).unwrap();
    let manifest = std::fs::read_to_string(repo.join("Cargo.toml")).unwrap();
    std::fs::write(root.join("Cargo.toml"), minimal_manifest(repo, &manifest)).unwrap();
    std::fs::create_dir_all(root.join("generated/examples")).unwrap();
    std::fs::write(
        root.join("generated/examples/registry_probe.rs"),
        REGISTRY_PROBE,
    )
    .unwrap();
    let target = Path::new(env!("CARGO_TARGET_TMPDIR")).join("user-build-cache");
    forget_workspace_crates(&target);
    Workspace {
        root,
        target,
        started,
    }
}

/// (a) A fresh build succeeds, compiling our crates for real, and generates every
/// shipped robot. Returns the path of `robots.rs`.
fn fresh_build(ws: &Workspace, repo: &Path) -> PathBuf {
    let out = ws.cargo(&["build", "-p", "generated", "--message-format=json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_no_panic(&out);
    let mut out_dir = None;
    let mut compiled = Vec::new();
    for line in text(&out.stdout).lines() {
        let message: serde_json::Value = serde_json::from_str(line).unwrap();
        // `path+file:///…/generated#0.1.0` (the name is left out when it is the
        // directory's)
        let package = message["package_id"].as_str().unwrap_or_default();
        let crate_dir = package.split('#').next().unwrap_or_default();
        let is_crate =
            |name: &str| crate_dir == format!("path+file://{}/{name}", ws.root.display());
        match message["reason"].as_str() {
            Some("build-script-executed") if is_crate("generated") => {
                out_dir = Some(PathBuf::from(message["out_dir"].as_str().unwrap()));
            }
            Some("compiler-artifact")
                if is_crate("generated") || is_crate("model-gen") || is_crate("robot") =>
            {
                let target = message["target"]["name"].as_str().unwrap().to_string();
                assert_eq!(message["fresh"], false, "{target} was taken from the cache");
                compiled.push(target);
            }
            _ => {}
        }
    }
    compiled.sort();
    assert_eq!(
        compiled,
        ["build-script-build", "generated", "model_gen", "robot"]
    );
    let robots_rs = out_dir
        .expect("the build script of generated ran")
        .join("robots.rs");
    let code = std::fs::read_to_string(&robots_rs).unwrap();
    let shipped = robot_names(&ws.root.join("robots"));
    assert!(shipped.len() >= 4, "{shipped:?}");
    let header = code.lines().next().unwrap();
    assert!(
        header.starts_with("// @generated by model-gen from "),
        "{header}"
    );
    for (name, file) in &shipped {
        assert!(header.contains(&format!("robots/{file}")), "{header}");
        let item = format!("pub struct {};", camel_case(name));
        assert!(code.contains(&item), "no `{item}`");
    }
    // deterministic and independent of the checkout's location: a build script in
    // another process and directory made exactly what the driver makes here
    let here = model_gen::driver::generate_dir(&repo.join("robots"), repo).unwrap();
    assert!(
        code == here.code,
        "robots.rs differs from this checkout's generation"
    );

    // the registry as a user's program sees it
    let listed: Vec<String> = ws.probe(None).lines().map(String::from).collect();
    let expected: Vec<String> = shipped
        .iter()
        .map(|(name, file)| {
            let yaml = std::fs::read_to_string(ws.robot(file)).unwrap();
            let dof =
                yaml.matches("type: revolute").count() + yaml.matches("type: prismatic").count();
            format!("robot {name} {dof} robots/{file}")
        })
        .collect();
    assert_eq!(listed, expected);
    robots_rs
}

/// (b) A new robot file appears after a rebuild, in the code and in the registry,
/// with the dynamics of its closed form.
fn new_robot_appears(ws: &Workspace, robots_rs: &Path) {
    std::fs::write(ws.robot("e2e_lift.yaml"), NEW_ROBOT).unwrap();
    let out = ws.build();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let code = std::fs::read_to_string(robots_rs).unwrap();
    assert!(code.contains("pub struct E2eLift;"));
    assert!(code
        .lines()
        .next()
        .unwrap()
        .contains("robots/e2e_lift.yaml"));
    let stdout = ws.probe(Some("e2e_lift"));
    assert!(
        stdout.contains("robot e2e_lift 1 robots/e2e_lift.yaml\n"),
        "{stdout}"
    );
    let a = values_after(&stdout, "mass_matrix ");
    let qg = values_after(&stdout, "gravity ");
    assert_eq!(a.len(), 1);
    assert!(
        (a[0] - 2.5).abs() < 1e-12,
        "a = {a:?}, expected m + armature = 2.5"
    );
    assert!(
        (qg[0] + 19.62).abs() < 1e-12,
        "Qg = {qg:?}, expected m g.z = -19.62"
    );
}

/// (c) A bad robot fails the build, now and on the next try, with every diagnostic,
/// and leaves `robots.rs` as it was; removing it builds again without rewriting.
fn bad_robot_fails_cleanly(ws: &Workspace, robots_rs: &Path) {
    let before = (std::fs::read(robots_rs).unwrap(), modified(robots_rs));
    std::fs::write(ws.robot("e2e_broken.yaml"), BAD_ROBOT).unwrap();
    let file = ws.robot("e2e_broken.yaml").display().to_string();
    let expected: Vec<String> = [
        (
            "0.0, com",
            "links[0].body.mass",
            "mass must be positive, found 0.0",
        ),
        (
            "base\n    joint: { type: prismatic",
            "links[1].name",
            "duplicate link name `base`",
        ),
        (
            "-0.5",
            "links[1].frustum.length",
            "length must be positive, found -0.5",
        ),
    ]
    .iter()
    .map(|(needle, field, message)| {
        let (line, column) = position_of(BAD_ROBOT, needle);
        format!("{file}:{line}:{column}: {field}: {message}")
    })
    .collect();
    for attempt in ["first", "repeated"] {
        let out = ws.build();
        assert!(
            !out.status.success(),
            "{attempt} build with a bad robot succeeded"
        );
        assert_no_panic(&out);
        let stderr = text(&out.stderr);
        for diagnostic in &expected {
            assert!(
                stderr.contains(diagnostic),
                "{attempt}: no `{diagnostic}` in:\n{stderr}"
            );
        }
        assert!(stderr.contains("help: "), "{stderr}");
        assert!(
            std::fs::read(robots_rs).unwrap() == before.0,
            "robots.rs was changed"
        );
        assert_eq!(modified(robots_rs), before.1, "robots.rs was rewritten");
        let beside: Vec<_> = std::fs::read_dir(robots_rs.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(beside, ["robots.rs"], "stray files next to robots.rs");
    }
    std::fs::remove_file(ws.robot("e2e_broken.yaml")).unwrap();
    let out = ws.build();
    assert!(out.status.success(), "{}", text(&out.stderr));
    // the robots are those of before: same code, so the file is not rewritten
    assert_eq!(modified(robots_rs), before.1, "robots.rs was rewritten");
}

/// (d) Without changes nothing is rebuilt; after touching a robot file the build
/// script reruns and leaves `robots.rs` untouched.
fn unchanged_input_keeps_the_file(ws: &Workspace, robots_rs: &Path) {
    let before = (std::fs::read(robots_rs).unwrap(), modified(robots_rs));
    let out = ws.cargo(&["build", "-v", "-p", "generated"]);
    assert!(out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        !stderr.contains("build-script-build`"),
        "build script reran:\n{stderr}"
    );
    assert!(stderr.contains("Fresh generated"), "{stderr}");
    assert_eq!(modified(robots_rs), before.1);

    // a second ahead, so that a file system with coarse timestamps sees a change too
    std::fs::File::options()
        .append(true)
        .open(ws.robot("paper_arm.yaml"))
        .unwrap()
        .set_modified(SystemTime::now() + Duration::from_secs(1))
        .unwrap();
    let out = ws.cargo(&["build", "-v", "-p", "generated"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("build-script-build`"),
        "build script did not rerun:\n{stderr}"
    );
    assert!(
        std::fs::read(robots_rs).unwrap() == before.0,
        "robots.rs changed"
    );
    assert_eq!(
        modified(robots_rs),
        before.1,
        "unchanged code was rewritten"
    );
}

/// (e) Two files defining the same robot fail the build, naming both.
fn duplicate_robot_names_both_files(ws: &Workspace, robots_rs: &Path) {
    let before = std::fs::read(robots_rs).unwrap();
    let paper = std::fs::read_to_string(ws.robot("paper_arm.yaml")).unwrap();
    std::fs::write(ws.robot("paper_arm_again.yaml"), &paper).unwrap();
    let out = ws.build();
    assert!(!out.status.success(), "duplicate robot accepted");
    assert_no_panic(&out);
    let stderr = text(&out.stderr);
    let (line, column) = position_of(&paper, "name: paper_arm");
    let at = |file: &str| format!("{}:{line}:{}", ws.robot(file).display(), column + 6);
    let message = stderr
        .lines()
        .find(|l| l.contains("robot `paper_arm` is already defined"))
        .unwrap_or_else(|| panic!("no duplicate-robot error in:\n{stderr}"));
    assert!(
        message.contains(&at("paper_arm.yaml")) && message.contains(&at("paper_arm_again.yaml")),
        "{message}"
    );
    assert!(
        std::fs::read(robots_rs).unwrap() == before,
        "robots.rs was changed"
    );
    std::fs::remove_file(ws.robot("paper_arm_again.yaml")).unwrap();
}

/// A valid chain of `n` revolute joints with general bodies (no structural zeros
/// beyond the one-axis joints), the kind of robot that used to overflow rustc's stack
/// in the generated crate's debug info from 10 joints on.
fn chain_robot(n: usize) -> String {
    let mut yaml = format!("name: e2e_chain{n}\ngravity: [0.0, 0.0, -9.81]\nlinks:\n");
    let axes = ["[0, 0, 1]", "[0, 1, 0]", "[1, 0, 0]"];
    for i in 0..n {
        let origin = if i == 0 {
            "[0, 0, 0]"
        } else {
            "[0.1, 0, 0.02]"
        };
        yaml.push_str(&format!(
            "  - name: link{}\n    joint: {{ type: revolute, axis: {}, origin: {origin} }}\n    armature: 0.1\n    body: {{ mass: {:.1}, com: [0.05, 0.01, 0.0], inertia: {{ xx: 0.01, yy: 0.02, zz: 0.02, xy: 0.001 }} }}\n",
            i + 1,
            axes[i % 3],
            1.0 + 0.1 * i as f64
        ));
    }
    yaml
}

/// (f) A 12-joint robot builds, with no environment variables (the generated crate
/// carries no debug info).
fn twelve_joints_build(ws: &Workspace) {
    std::fs::write(ws.robot("e2e_chain12.yaml"), chain_robot(12)).unwrap();
    let out = ws.build();
    assert!(out.status.success(), "{}", text(&out.stderr));
    std::fs::remove_file(ws.robot("e2e_chain12.yaml")).unwrap();
}

/// The most memory any process of the 20-joint build may take (it measured 0.83 GB in
/// release on the 2-core machine, 1.10 GB with the derivative kernels of docs/method.md
/// §1.17; the limit leaves room for other machines' rustc).
const TWENTY_JOINT_MEMORY_BUDGET: u64 = 2_000_000_000;

/// The longest the 20-joint build may take: a guard against a build that has gone
/// quadratic again (it measured 44 s in release, 2 cores, the machine loaded; 134 s with
/// the derivative kernels, load about 11), not a benchmark.
const TWENTY_JOINT_TIME_BUDGET: Duration = Duration::from_secs(600);

/// (f') The largest robot the generator accepts, a 20-joint chain, builds with no
/// environment variables within [`TWENTY_JOINT_MEMORY_BUDGET`] and
/// [`TWENTY_JOINT_TIME_BUDGET`]: its giant kernels (a Christoffel kernel of ~36,000
/// `let`s, an `inverse_dynamics_derivatives` kernel of ~48,000) are emitted in parts
/// (`model_gen::emit::split`). The split kernels give the
/// values of the independent reference (CRBA, RNEA polarised, Cholesky).
fn twenty_joints_build_within_budget(ws: &Workspace, robots_rs: &Path) {
    let yaml = chain_robot(20);
    std::fs::write(ws.robot("e2e_chain20.yaml"), &yaml).unwrap();
    let start = Instant::now();
    let (out, max_rss) = ws.cargo_measured(&["build", "-p", "generated"]);
    let elapsed = start.elapsed();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        max_rss <= TWENTY_JOINT_MEMORY_BUDGET,
        "the 20-joint build took {:.2} GB, more than its budget of {:.2} GB",
        max_rss as f64 / 1e9,
        TWENTY_JOINT_MEMORY_BUDGET as f64 / 1e9
    );
    assert!(
        elapsed <= TWENTY_JOINT_TIME_BUDGET,
        "the 20-joint build took {elapsed:?}, more than {TWENTY_JOINT_TIME_BUDGET:?}"
    );
    let code = std::fs::read_to_string(robots_rs).unwrap();
    assert!(code.contains("pub struct E2eChain20;"));
    assert!(
        code.contains("fn part8<S: Scalar>"),
        "the christoffel kernel is split"
    );
    let stdout = ws.probe(Some("e2e_chain20"));
    let robot = robot::load::load_robot_str(&yaml, Path::new("robots/e2e_chain20.yaml")).unwrap();
    let reference = rodilc_tests::ReferenceModel::new(&robot);
    let params = robot.nominal_params();
    let (q, qd, tau) = ([0.3; 20], [0.2; 20], [0.1; 20]);
    let expected = [
        (
            "mass_matrix ",
            reference.mass_matrix(&params, &q).as_slice().to_vec(),
        ),
        (
            "gravity ",
            reference.gravity(&params, &q).as_slice().to_vec(),
        ),
        (
            "christoffel ",
            reference
                .christoffel_polarized(&params, &q)
                .concat()
                .concat(),
        ),
        (
            "forward_dynamics ",
            reference
                .forward_dynamics(&params, &q, &qd, &tau)
                .unwrap()
                .as_slice()
                .to_vec(),
        ),
    ];
    for (key, values) in expected {
        urdf_reference::assert_close(
            &format!("chain20 {key}"),
            &values_after(&stdout, key),
            &values,
            1e-9,
        );
    }
    std::fs::remove_file(ws.robot("e2e_chain20.yaml")).unwrap();
}

/// (g) A real third-party robot: the KUKA iiwa URDF of bullet3, imported into the
/// copy's `robots/` as `rodilc import-urdf FILE --tip lbr_iiwa_link_7 -o
/// robots/lbr_iiwa.yaml` does, builds with no environment variables (with debug info,
/// its kernels overflow rustc's stack); the built registry gives the mass matrix and
/// gravity of Newton-Euler on the URDF's own frames.
fn kuka_iiwa_from_urdf_builds(ws: &Workspace, robots_rs: &Path) {
    let urdf = urdf_reference::fixture("third_party/kuka_iiwa.urdf");
    let options = robot::urdf::ImportOptions {
        tip: Some("lbr_iiwa_link_7".to_string()),
        ..Default::default()
    };
    let imported = robot::urdf::import_urdf_file(&urdf, &options).unwrap();
    std::fs::write(ws.robot("lbr_iiwa.yaml"), imported.to_yaml()).unwrap();
    let out = ws.build();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_no_panic(&out);
    let code = std::fs::read_to_string(robots_rs).unwrap();
    assert!(
        code.contains("pub struct LbrIiwa;"),
        "no `pub struct LbrIiwa;`"
    );
    let stdout = ws.probe(Some("lbr_iiwa"));
    assert!(
        stdout.contains("robot lbr_iiwa 7 robots/lbr_iiwa.yaml\n"),
        "{stdout}"
    );
    // the probe evaluates at q = 0.3 for every joint
    let chain: Vec<String> = (1..=7).map(|i| format!("lbr_iiwa_joint_{i}")).collect();
    let chain: Vec<&str> = chain.iter().map(String::as_str).collect();
    let reference = urdf_reference::Tree::from_urdf(
        &urdf_rs::read_file(&urdf).unwrap(),
        "lbr_iiwa_link_0",
        &chain,
        &[],
    );
    let q = [0.3; 7];
    urdf_reference::assert_close(
        "lbr_iiwa mass matrix at q = 0.3",
        &values_after(&stdout, "mass_matrix "),
        reference.mass_matrix(&q).transpose().as_slice(),
        1e-9,
    );
    urdf_reference::assert_close(
        "lbr_iiwa gravity at q = 0.3",
        &values_after(&stdout, "gravity "),
        reference.gravity_force(&q).as_slice(),
        1e-9,
    );
    std::fs::remove_file(ws.robot("lbr_iiwa.yaml")).unwrap();
}

/// (h) A built checkout copied elsewhere, its `target/` with it, notices a robot
/// added to the copy: the build script declares its inputs relative to the package,
/// so the copy watches its own robot files, not the original's (cargo keeps
/// everything else fresh across the move).
fn moved_checkout_rebuilds(ws: &Workspace) {
    let with_suffix = |suffix: &str| {
        let name = ws.root.file_name().unwrap().to_string_lossy();
        let root = ws.root.with_file_name(format!("{name}-{suffix}"));
        let _ = std::fs::remove_dir_all(&root);
        Workspace {
            target: root.join("target"),
            root,
            started: ws.started,
        }
    };
    // `cp -a`, as a user copies a checkout: modification times are kept, which is
    // what lets cargo consider the copy's build fresh
    let copy = |from: &Path, to: &Path| {
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        let status = Command::new("cp")
            .arg("-a")
            .arg(from)
            .arg(to)
            .status()
            .unwrap();
        assert!(
            status.success(),
            "cp -a {} {}",
            from.display(),
            to.display()
        );
    };
    // a checkout with its build inside it (the shared cache's compiled dependencies
    // copied in, so that only our crates are built)
    let original = with_suffix("original");
    copy(&ws.root, &original.root);
    for sub in ["deps", "build", ".fingerprint"] {
        copy(
            &ws.target.join("debug").join(sub),
            &original.target.join("debug").join(sub),
        );
    }
    let out = original.build();
    assert!(out.status.success(), "{}", text(&out.stderr));
    // ... copied elsewhere, then a robot is added to the copy
    let moved = with_suffix("moved");
    copy(&original.root, &moved.root);
    std::fs::write(
        moved.robot("e2e_moved.yaml"),
        NEW_ROBOT.replace("name: e2e_lift", "name: e2e_moved"),
    )
    .unwrap();
    let out = moved.cargo(&["build", "-p", "generated", "--message-format=json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out_dir = text(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .find(|m| {
            m["reason"] == "build-script-executed"
                && m["package_id"]
                    .as_str()
                    .is_some_and(|p| p.contains(&format!("{}/generated", moved.root.display())))
        })
        .and_then(|m| m["out_dir"].as_str().map(PathBuf::from))
        .expect("the copy's build script ran again for the new robot file");
    assert!(
        out_dir.starts_with(&moved.target),
        "{} is not the copy's",
        out_dir.display()
    );
    let code = std::fs::read_to_string(out_dir.join("robots.rs")).unwrap();
    assert!(
        code.contains("pub struct E2eMoved;"),
        "the copy's new robot was not generated"
    );
}

#[test]
fn cargo_build_of_generated_as_a_user_runs_it() {
    let started = Instant::now();
    let repo = repo_root();
    let ws = user_workspace(&repo, started);
    let robots_rs = fresh_build(&ws, &repo);
    new_robot_appears(&ws, &robots_rs);
    bad_robot_fails_cleanly(&ws, &robots_rs);
    unchanged_input_keeps_the_file(&ws, &robots_rs);
    duplicate_robot_names_both_files(&ws, &robots_rs);
    twelve_joints_build(&ws);
    twenty_joints_build_within_budget(&ws, &robots_rs);
    kuka_iiwa_from_urdf_builds(&ws, &robots_rs);
    moved_checkout_rebuilds(&ws);
    eprintln!("[{:5.1} s] done", started.elapsed().as_secs_f64());
}

/// Generation through the driver is a pure function of the robot files: twice in one
/// process, and in another directory with the files written in the opposite order,
/// the bytes are the same.
#[test]
fn generation_is_deterministic() {
    let repo = repo_root();
    let once = model_gen::driver::generate_dir(&repo.join("robots"), &repo).unwrap();
    let twice = model_gen::driver::generate_dir(&repo.join("robots"), &repo).unwrap();
    assert!(once.code == twice.code, "two generations differ");

    let elsewhere = Path::new(env!("CARGO_TARGET_TMPDIR")).join("determinism-copy");
    let _ = std::fs::remove_dir_all(&elsewhere);
    std::fs::create_dir_all(elsewhere.join("robots")).unwrap();
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo.join("robots"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for file in files.iter().rev() {
        std::fs::copy(
            file,
            elsewhere.join("robots").join(file.file_name().unwrap()),
        )
        .unwrap();
    }
    let copied = model_gen::driver::generate_dir(&elsewhere.join("robots"), &elsewhere).unwrap();
    assert!(
        once.code == copied.code,
        "generation depends on the checkout"
    );
    std::fs::remove_dir_all(&elsewhere).unwrap();
}
