//! `rodilc plot`: the figures of a short real run, read back (SVG parsed, PNG decoded),
//! and the messages for folders that are not runs or hold damaged files.

mod common;

use common::cli::{rodilc, scratch, text};
use quick_xml::events::Event;
use std::path::Path;

/// A short real run of the paper's experiment (both cases) into `dir`.
fn short_run(dir: &Path) {
    let out = rodilc(&[
        "run",
        "experiments/paper.yaml",
        "--set",
        "trials=3",
        "--set",
        "pso.iterations=3",
        "--set",
        "pso.particles=6",
        "--quiet",
        "--no-table",
        "--no-rrd",
        "--output",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

/// `rodilc plot RUN --output FIGURES`; the output on success, the stderr on failure.
fn plot(run: &Path, figures: &Path) -> Result<String, String> {
    let out = rodilc(&[
        "plot",
        run.to_str().unwrap(),
        "--output",
        figures.to_str().unwrap(),
    ]);
    if out.status.success() {
        Ok(text(&out.stdout))
    } else {
        Err(text(&out.stderr))
    }
}

/// What an SVG holds: its size, its texts and its polylines (stroke colour and points).
struct Svg {
    size: (u32, u32),
    texts: Vec<String>,
    polylines: Vec<(String, Vec<(f64, f64)>)>,
}

impl Svg {
    fn read(path: &Path) -> Svg {
        let source = std::fs::read_to_string(path).unwrap();
        let mut reader = quick_xml::Reader::from_str(&source);
        let mut svg = Svg {
            size: (0, 0),
            texts: Vec::new(),
            polylines: Vec::new(),
        };
        let mut in_text = false;
        loop {
            match reader.read_event().unwrap() {
                Event::Start(e) | Event::Empty(e) => {
                    let attribute = |name: &str| {
                        e.try_get_attribute(name)
                            .unwrap()
                            .map(|a| a.unescape_value().unwrap().into_owned())
                    };
                    match e.name().as_ref() {
                        b"svg" => {
                            let number = |n: &str| attribute(n).unwrap().parse().unwrap();
                            svg.size = (number("width"), number("height"));
                        }
                        b"text" => in_text = true,
                        b"polyline" => {
                            let points = attribute("points").unwrap();
                            let points = points
                                .split_whitespace()
                                .map(|p| {
                                    let (x, y) = p.split_once(',').unwrap();
                                    (x.parse().unwrap(), y.parse().unwrap())
                                })
                                .collect();
                            svg.polylines.push((attribute("stroke").unwrap(), points));
                        }
                        _ => {}
                    }
                }
                Event::Text(t) if in_text => {
                    let content = t.decode().unwrap();
                    let content = quick_xml::escape::unescape(&content).unwrap();
                    svg.texts.push(content.trim().to_string());
                }
                Event::End(e) if e.name().as_ref() == b"text" => in_text = false,
                Event::Eof => break,
                _ => {}
            }
        }
        svg
    }

    fn has_text(&self, wanted: &str) -> bool {
        self.texts.iter().any(|t| t == wanted)
    }

    /// The polylines of colour `stroke` with `points` points (legend samples have 2).
    fn series(&self, stroke: &str, points: usize) -> Vec<&Vec<(f64, f64)>> {
        self.polylines
            .iter()
            .filter(|(s, p)| s == stroke && p.len() == points)
            .map(|(_, p)| p)
            .collect()
    }
}

/// tab10 colours of joints 1..3, as the SVG backend writes them.
const JOINT_STROKES: [&str; 3] = ["#1F77B4", "#FF7F0E", "#2CA02C"];

fn numbers(json: &serde_json::Value) -> Vec<f64> {
    json.as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

/// The convergence figure shows each joint's `max |e_i|` of every trial on a log axis
/// (the points' heights are an affine function of log10 of summary.json's values, to
/// the pixel), the bound and the first converged trial labelled; the PNG decodes at the
/// SVG's size with text drawn in its title band.
#[test]
fn plot_draws_every_figure_of_a_short_run() {
    let dir = scratch("rodilc-plot", "figures");
    let run = dir.join("run");
    let figures = dir.join("figures");
    short_run(&run);
    let stdout = plot(&run, &figures).unwrap();
    let names = [
        "convergence",
        "gains",
        "pso_final_trial",
        "constant_final_trial",
        "pso_swarm_cost",
    ];
    for name in names {
        for ext in ["svg", "png"] {
            let path = figures.join(format!("{name}.{ext}"));
            assert!(path.is_file(), "{} missing", path.display());
            assert!(stdout.contains(&path.display().to_string()), "{stdout}");
        }
    }
    assert!(!figures.join("constant_swarm_cost.svg").exists());

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let svg = Svg::read(&figures.join("convergence.svg"));
    assert_eq!(svg.size, (1000, 50 + 380 * 2));
    for (c, case) in summary["cases"].as_array().unwrap().iter().enumerate() {
        let name = case["name"].as_str().unwrap();
        let schedule = case["schedule"].as_str().unwrap();
        assert!(svg.has_text(&format!("case `{name}` ({schedule} gains)")));
        let trials = case["trials"].as_array().unwrap();
        assert_eq!(trials.len(), 4);
        // (log10 max|e_i|, height in the figure) of every joint and trial of this panel
        let mut pairs = Vec::new();
        for (i, stroke) in JOINT_STROKES.iter().enumerate() {
            let band = (50.0 + 380.0 * c as f64)..(50.0 + 380.0 * (c + 1) as f64);
            let series = svg.series(stroke, trials.len());
            let in_panel: Vec<_> = series
                .iter()
                .filter(|p| p.iter().all(|(_, y)| band.contains(y)))
                .collect();
            assert_eq!(in_panel.len(), 1, "case {name} joint {}", i + 1);
            for (t, &(_, y)) in trials.iter().zip(in_panel[0].iter()) {
                pairs.push((numbers(&t["max_abs_error"])[i].log10(), y));
            }
        }
        // y = a + b log10(e) through the two most distant values, every point within 1.5 px
        pairs.sort_by(|p, q| p.0.total_cmp(&q.0));
        let ((l0, y0), (l1, y1)) = (pairs[0], pairs[pairs.len() - 1]);
        let b = (y1 - y0) / (l1 - l0);
        assert!(b < 0.0, "case {name}: larger errors are not drawn higher");
        for (l, y) in &pairs {
            let expected = y0 + b * (l - l0);
            assert!(
                (y - expected).abs() <= 1.5,
                "case {name}: y {y} for log10 e {l}, expected {expected}"
            );
        }
        let marker = match case["first_converged_trial"].as_u64() {
            Some(k) => format!("first converged trial: {k}"),
            None => "not converged within 3 trials".to_string(),
        };
        assert!(svg.has_text(&marker), "{marker} not in {:?}", svg.texts);
    }
    for i in 1..=3 {
        assert!(svg.has_text(&format!("max|e_{i}| [rad]")));
    }
    assert!(svg.has_text("bound 0.008 rad"), "{:?}", svg.texts);
    assert!(svg.has_text("max_t |e_i| [rad]"));

    let gains = Svg::read(&figures.join("gains.svg"));
    for i in 1..=3 {
        assert!(
            gains.has_text(&format!("M_{i} [rad/s²]")),
            "{:?}",
            gains.texts
        );
    }
    let final_trial = Svg::read(&figures.join("pso_final_trial.svg"));
    let samples = std::fs::read_to_string(run.join("pso_final_trial.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    for (i, stroke) in JOINT_STROKES.iter().enumerate() {
        assert!(final_trial.has_text(&format!("e_{} [rad]", i + 1)));
        assert!(final_trial.has_text(&format!("Qu_{} [N·m]", i + 1)));
        // the error and the torque of every sample
        assert_eq!(
            final_trial.series(stroke, samples).len(),
            2,
            "joint {}",
            i + 1
        );
    }
    let swarm = Svg::read(&figures.join("pso_swarm_cost.svg"));
    for trial in 1..=3 {
        assert!(
            swarm.has_text(&format!("trial {trial}")),
            "{:?}",
            swarm.texts
        );
    }
    assert!(swarm.has_text("best cost J so far"));

    for name in names {
        let svg = Svg::read(&figures.join(format!("{name}.svg")));
        let file = std::fs::File::open(figures.join(format!("{name}.png"))).unwrap();
        let mut png = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap();
        let mut pixels = vec![0; png.output_buffer_size().unwrap()];
        let frame = png.next_frame(&mut pixels).unwrap();
        assert_eq!((frame.width, frame.height), svg.size, "{name}");
        assert_eq!(frame.color_type, png::ColorType::Rgb);
        // the title's glyphs: dark pixels in the top band
        let row = frame.width as usize * 3;
        let dark = pixels[..30 * row]
            .chunks(3)
            .filter(|p| p.iter().all(|&c| c < 100))
            .count();
        assert!(dark > 200, "{name}: {dark} dark pixels in the title band");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A per-joint bound in summary.json is drawn per joint; a prismatic joint's errors are
/// in metres and its forces in newtons.
#[test]
fn plot_reads_a_per_joint_bound_and_units_per_joint() {
    let dir = scratch("rodilc-plot", "bound");
    let run = dir.join("run");
    short_run(&run);
    let path = run.join("summary.json");
    let mut summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    summary["error_bound"] = serde_json::json!([0.008, 0.01, 0.02]);
    // scara_rrp's third joint slides
    summary["robot"] = serde_json::json!("scara_rrp");
    std::fs::write(&path, summary.to_string()).unwrap();
    plot(&run, &dir.join("figures")).unwrap();
    let svg = Svg::read(&dir.join("figures/convergence.svg"));
    assert!(
        svg.has_text("bound of joint 1: 0.008 rad"),
        "{:?}",
        svg.texts
    );
    assert!(svg.has_text("bound of joint 2: 0.01 rad"));
    assert!(svg.has_text("bound of joint 3: 0.02 m"));
    assert!(svg.has_text("max|e_3| [m]"));
    assert!(svg.has_text("max_t |e_i| [rad or m]"));
    let final_trial = Svg::read(&dir.join("figures/pso_final_trial.svg"));
    assert!(final_trial.has_text("Qu_3 [N]"));
    assert!(final_trial.has_text("Qu_1 [N·m]"));

    summary["error_bound"] = serde_json::json!([0.008, 0.01]);
    std::fs::write(&path, summary.to_string()).unwrap();
    let message = plot(&run, &dir.join("figures")).unwrap_err();
    assert_eq!(
        message.trim(),
        format!(
            "error: {}: `error_bound` must be a positive number or a list of 3 (one per joint), found [0.008,0.01]",
            path.display()
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A folder without summary.json, a missing CSV, a garbled number and a cut-short row
/// are each refused with the file (and line and column) named.
#[test]
fn plot_refuses_what_is_not_a_whole_run() {
    let dir = scratch("rodilc-plot", "refusals");
    let figures = dir.join("figures");
    let message = plot(&dir, &figures).unwrap_err();
    assert_eq!(
        message.trim(),
        format!(
            "error: {} is not a run folder: it has no summary.json\nhelp: give the output folder of a `rodilc run`, e.g. results/paper",
            dir.display()
        )
    );
    let run = dir.join("run");
    short_run(&run);
    let message = plot(&dir, &figures).unwrap_err();
    assert!(
        message.contains(&format!("help: the runs inside it: {}", run.display())),
        "{message}"
    );

    let final_path = run.join("pso_final_trial.csv");
    let original = std::fs::read_to_string(&final_path).unwrap();
    let mut lines: Vec<String> = original.lines().map(str::to_string).collect();
    let header: Vec<String> = lines[0].split(',').map(str::to_string).collect();
    let column = header.iter().position(|h| *h == "e_2").unwrap();
    let mut fields: Vec<String> = lines[2].split(',').map(str::to_string).collect();
    fields[column] = "0.0x1".to_string();
    lines[2] = fields.join(",");
    std::fs::write(&final_path, lines.join("\n")).unwrap();
    let message = plot(&run, &figures).unwrap_err();
    assert_eq!(
        message.trim(),
        format!(
            "error: {}:3: column `e_2`: `0.0x1` is not a number",
            final_path.display()
        )
    );

    lines[2] = fields[..4].join(",");
    std::fs::write(&final_path, lines.join("\n")).unwrap();
    let message = plot(&run, &figures).unwrap_err();
    assert!(
        message.starts_with(&format!(
            "error: {}:3: 4 fields, the header has {}",
            final_path.display(),
            header.len()
        )),
        "{message}"
    );

    std::fs::write(&final_path, original).unwrap();
    std::fs::remove_file(run.join("metrics.csv")).unwrap();
    let message = plot(&run, &figures).unwrap_err();
    assert!(
        message.starts_with(&format!(
            "error: {} is missing from the run folder",
            run.join("metrics.csv").display()
        )),
        "{message}"
    );

    std::fs::write(run.join("summary.json"), "{\"cases\": [").unwrap();
    let message = plot(&run, &figures).unwrap_err();
    assert!(
        message.starts_with(&format!(
            "error: {}:1:11: not valid JSON: EOF while parsing a list\nhelp:",
            run.join("summary.json").display()
        )),
        "{message}"
    );
    assert!(!figures.exists(), "figures written for a refused run");
    std::fs::remove_dir_all(&dir).unwrap();
}
