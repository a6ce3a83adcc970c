//! The `rodilc` command line, run as a user would.

use std::path::PathBuf;
use std::process::{Command, Output};

fn rodilc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rodilc"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rodilc-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn help_explains_the_commands_and_options() {
    let out = rodilc(&["--help"]);
    assert!(out.status.success());
    let help = text(&out.stdout);
    for word in ["run", "robots", "dynamics", "experiments/paper.yaml"] {
        assert!(help.contains(word), "{help}");
    }
    let help = text(&rodilc(&["run", "--help"]).stdout);
    for word in [
        "--set",
        "KEY=VALUE",
        "--output",
        "--threads",
        "--quiet",
        "pso.w_u=0.01",
    ] {
        assert!(help.contains(word), "{help}");
    }
}

#[test]
fn a_missing_file_is_a_clear_error() {
    let out = rodilc(&["run", "no/such/experiment.yaml"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("no/such/experiment.yaml: cannot read the experiment file"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn an_invalid_file_reports_every_problem_with_its_line() {
    let dir = scratch("invalid");
    let file = dir.join("bad.yaml");
    std::fs::write(
        &file,
        "robot: no_such_robot\ntrials: -1\ntrajectory: { goal: 1 }\ncases: []\n",
    )
    .unwrap();
    let out = rodilc(&["run", file.to_str().unwrap(), "--set", "dt=fast"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    let f = file.display();
    assert!(
        err.contains(&format!(
            "{f}:1:8: robot: unknown robot `no_such_robot`; available robots:"
        )),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "{f}:2:9: trials: expected a whole number >= 0, found `-1`"
        )),
        "{err}"
    );
    assert!(
        err.contains("--set dt=fast: dt: expected a positive sample time in seconds, found `fast`"),
        "{err}"
    );
    for robot in generated::ROBOTS {
        assert!(err.contains(&format!("`{}`", robot.name)), "{err}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn dynamics_of_an_unknown_robot_lists_the_known_ones() {
    let out = rodilc(&["dynamics", "no_such_robot", "--q", "0"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("unknown robot `no_such_robot`; available robots:"),
        "{err}"
    );
    let out = rodilc(&["robots"]);
    assert!(out.status.success());
    let listing = text(&out.stdout);
    for robot in generated::ROBOTS {
        assert!(listing.contains(robot.name), "{listing}");
    }
}
