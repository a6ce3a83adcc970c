//! The certificates of a run (docs/method.md §3.15) on real runs of the shipped robots:
//! when they are computed, what they say against analytic values, the robust worst
//! case over an uncertainty set, summary.json, and whether what they predict happens.

use generated::{PaperArm, RobotModel};
use runtime::certification::{
    position_output, CaseCertificates, Quantity, CONSTANT_GAINS, TRIAL_ONE_GAINS,
};
use runtime::experiment::{registered_robots, Experiment};
use runtime::law::{law_system, lifted_error, Law, LearningSpec, SIGN_D_SURROGATE};
use runtime::linearise::linearise_along_desired;
use runtime::observer::{CaseInfo, Observer, SwarmSnapshot, TrialRecord, TrialSeries};
use runtime::output::{case_table, summary_json, RunFacts};
use runtime::run::{desired_trajectory, run_experiment, trial_settings};
use std::path::Path;

const PAPER: &str = include_str!("../../experiments/paper.yaml");

/// The paper's experiment, shortened to `duration` 1 s at `dt` 10 ms (`N·p = 300`: the
/// dense certificates) unless an override says otherwise.
fn paper(overrides: &[&str]) -> Experiment {
    let mut all = vec!["duration=1.0", "dt=0.01", "trials=2"];
    all.extend_from_slice(overrides);
    let all: Vec<String> = all.iter().map(|s| s.to_string()).collect();
    Experiment::parse(
        PAPER,
        Path::new("paper.yaml"),
        "paper",
        &all,
        &registered_robots(),
    )
    .unwrap()
}

fn value(q: &Quantity) -> f64 {
    q.value().unwrap_or_else(|| panic!("not computed: {q:?}"))
}

/// The certified upper bound of a computed quantity.
fn upper(q: &Quantity) -> f64 {
    match q {
        Quantity::Value { upper_bound, .. } => *upper_bound,
        Quantity::Failed { error } => panic!("not computed: {error}"),
    }
}

fn method(q: &Quantity) -> &'static str {
    match q {
        Quantity::Value { method, .. } => method,
        Quantity::Failed { error } => panic!("not computed: {error}"),
    }
}

/// What a run told its observer, in order.
#[derive(Default)]
struct Events(Vec<String>, Vec<(String, CaseCertificates)>);

impl Observer for Events {
    fn case_started(&mut self, case: &CaseInfo) {
        self.0.push(format!("{} started", case.name));
    }
    fn swarm_iteration(&mut self, case: &CaseInfo, swarm: &SwarmSnapshot<'_>) {
        self.0.push(format!("{} swarm {}", case.name, swarm.trial));
    }
    fn trial_finished(&mut self, case: &CaseInfo, record: &TrialRecord, _: &TrialSeries) {
        self.0.push(format!("{} trial {}", case.name, record.trial));
    }
    fn case_certified(&mut self, case: &CaseInfo, certificates: &CaseCertificates) {
        self.0.push(format!("{} certified", case.name));
        self.1.push((case.name.clone(), certificates.clone()));
    }
    fn case_finished(&mut self, case: &CaseInfo, _: Option<usize>) {
        self.0.push(format!("{} finished", case.name));
    }
}

/// Each case is certified once, at the gains of trial 1 (a PSO case's: those its swarm
/// chose), computed beside the later trials and told when every case has run, in the
/// cases' order; sign-D is certified by its D-type
/// surrogate on `y = q`, whose spectral radius on the nominal model, exact from the
/// diagonal blocks, is the classical `max |1 − C B_k M/dt|` with `C B_k ≈ dt²/2` (the
/// nominal closed loop is the PD double integrator, §4.10): `1 − min_i M_i dt/2`.
#[test]
fn every_case_is_certified_once_at_the_gains_of_trial_1() {
    let e = paper(&["pso.particles=4", "pso.iterations=2"]);
    let mut events = Events::default();
    let result = run_experiment(&e, &mut events).unwrap();
    let mut told = events.0.clone();
    told.dedup();
    told.retain(|s| !s.contains("swarm 2"));
    told.dedup();
    assert_eq!(
        told,
        [
            "pso started",
            "pso trial 0",
            "pso swarm 1",
            "pso trial 1",
            "pso trial 2",
            "pso finished",
            "constant started",
            "constant trial 0",
            "constant trial 1",
            "constant trial 2",
            "constant finished",
            "pso certified",
            "constant certified",
        ]
    );
    let dt = 0.01;
    for (case, (name, told)) in result.cases.iter().zip(&events.1) {
        let c = case.certificates.as_ref().unwrap();
        assert_eq!(c, told);
        assert_eq!(&case.info.name, name);
        assert_eq!(c.gains, case.trials[1].gains);
        let source = if name == "pso" {
            TRIAL_ONE_GAINS
        } else {
            CONSTANT_GAINS
        };
        assert_eq!(c.gains_source, source);
        assert_eq!(c.surrogate, Some(SIGN_D_SURROGATE));
        assert_eq!(c.output, position_output(3));
        assert_eq!(method(&c.nominal.spectral_radius), "diagonal_blocks");
        assert_eq!(method(&c.nominal.norm), "dense_singular_values");
        let smallest = c.gains.iter().copied().fold(f64::INFINITY, f64::min);
        let analytic = 1.0 - smallest * dt / 2.0;
        let rho = value(&c.nominal.spectral_radius);
        eprintln!(
            "{name}: rho {rho} (analytic {analytic}), norm {}",
            value(&c.nominal.norm)
        );
        assert!(
            ((1.0 - rho) / (1.0 - analytic) - 1.0).abs() < 0.05,
            "{rho} vs {analytic}"
        );
        assert!(value(&c.nominal.norm) >= rho);
        assert!(c.robust.is_none());
        let table = case_table(case);
        assert!(
            table.contains(&format!(
                "certificates of its {SIGN_D_SURROGATE} on y = q, {source} ["
            )),
            "{table}"
        );
        assert!(
            table.contains("\n  nominal                    rho "),
            "{table}"
        );
        assert!(
            table.contains("\n  plant (simulation only)    rho "),
            "{table}"
        );
    }
}

/// summary.json holds each case's certificates as computed.
#[test]
fn summary_json_holds_the_certificates() {
    let e = paper(&[
        "cases=[{name: constant, schedule: constant, gains: [0.05, 0.095, 0.06]}]",
        "uncertainty.set={mass_scale: [1.0, 1.3], grid: 3}",
    ]);
    let result = run_experiment(&e, &mut ()).unwrap();
    let facts = RunFacts {
        rodilc_version: "0".into(),
        git_revision: "unknown".into(),
        overrides: Vec::new(),
        started: "2026-12-21T10:00:00Z".into(),
        wall_time_s: 1.0,
        threads: 1,
    };
    let summary: serde_json::Value = serde_json::from_str(&summary_json(&result, &facts)).unwrap();
    let json = &summary["cases"][0]["certificates"];
    let c = result.cases[0].certificates.as_ref().unwrap();
    assert_eq!(json["surrogate"], SIGN_D_SURROGATE);
    assert_eq!(json["gains"], serde_json::json!([0.05, 0.095, 0.06]));
    assert_eq!(json["gains_source"], CONSTANT_GAINS);
    assert_eq!(json["output"], serde_json::json!(position_output(3)));
    for (key, numbers) in [("nominal", &c.nominal), ("plant", &c.plant)] {
        assert_eq!(
            json[key]["spectral_radius"]["value"].as_f64().unwrap(),
            value(&numbers.spectral_radius)
        );
        assert_eq!(json[key]["spectral_radius"]["method"], "diagonal_blocks");
        assert_eq!(
            json[key]["norm"]["value"].as_f64().unwrap(),
            value(&numbers.norm)
        );
    }
    let robust = &json["robust"];
    assert_eq!(robust["sampling"], "grid");
    assert_eq!(robust["plants"], 3);
    assert_eq!(robust["failures"], 0);
    assert_eq!(
        robust["worst_spectral_radius"]["mass_scale"],
        serde_json::json!([1.3, 1.3, 1.3])
    );
    assert_eq!(robust["samples"].as_array().unwrap().len(), 3);
    assert_eq!(
        robust["samples"][1]["mass_scale"],
        serde_json::json!([1.15, 1.15, 1.15])
    );
    assert_eq!(
        robust["samples"][1]["norm"]["value"].as_f64().unwrap(),
        value(&c.robust.as_ref().unwrap().samples[1].numbers.norm)
    );
    // and `certificates: off` computes none, and writes none
    let off = run_experiment(&paper(&["certificates=off", "pso.iterations=1"]), &mut ()).unwrap();
    assert!(off.cases.iter().all(|c| c.certificates.is_none()));
    let summary: serde_json::Value = serde_json::from_str(&summary_json(&off, &facts)).unwrap();
    for case in summary["cases"].as_array().unwrap() {
        assert!(case.get("certificates").is_none(), "{case}");
    }
}

/// The robust certificate is the worst case over the set: at least every plant's value
/// and, when the nominal model is in the set (the grid's corner `1.0`), at least the
/// nominal certificate; the plant at `1.0` is the nominal model bit for bit. For the
/// D-type surrogate on the feedback-linearised arm the held command accelerates the
/// plant by `a_p⁻¹ a_N u`, so `C B_k ≈ dt²/2 a_p(q_k)⁻¹ a_N(q_k)` and
/// `ρ ≈ max_k ρ(I − dt/2 a_p⁻¹ a_N M)`, from the mass matrices alone (the armature is
/// not scaled); heavier links, larger `ρ`: the worst plant is the heaviest.
#[test]
fn the_robust_certificate_is_the_worst_case_over_the_set() {
    let e = paper(&[
        "cases=[{name: constant, schedule: constant, gains: [0.05, 0.095, 0.06]}]",
        "uncertainty.set={mass_scale: [1.0, 1.3], grid: 4}",
    ]);
    let result = run_experiment(&e, &mut ()).unwrap();
    let c = result.cases[0].certificates.as_ref().unwrap();
    let robust = c.robust.as_ref().unwrap();
    assert_eq!(
        (robust.plants, robust.sampling, robust.failures),
        (4, "grid", 0)
    );
    let scales: Vec<f64> = robust.samples.iter().map(|s| s.mass_scale[0]).collect();
    assert_eq!(scales, [1.0, 1.1, 1.2, 1.3]);
    assert_eq!(robust.samples[0].numbers, c.nominal);
    let worst_rho = robust.worst_spectral_radius.as_ref().unwrap();
    let worst_norm = robust.worst_norm.as_ref().unwrap();
    for s in &robust.samples {
        assert!(worst_rho.value >= value(&s.numbers.spectral_radius));
        assert!(worst_norm.value >= value(&s.numbers.norm));
    }
    assert!(worst_rho.value >= value(&c.nominal.spectral_radius));
    assert!(worst_norm.value >= value(&c.nominal.norm));
    assert_eq!(worst_rho.mass_scale, vec![1.3; 3]);
    for sample in &robust.samples {
        let reference = mass_matrix_radius(&e, &sample.mass_scale, &c.gains);
        let rho = value(&sample.numbers.spectral_radius);
        eprintln!(
            "{:?}: rho {rho}, from the mass matrices {reference}",
            sample.mass_scale
        );
        assert!(
            ((1.0 - rho) / (1.0 - reference) - 1.0).abs() < 1e-6,
            "{rho} vs {reference}"
        );
    }
    let rhos: Vec<f64> = robust
        .samples
        .iter()
        .map(|s| value(&s.numbers.spectral_radius))
        .collect();
    assert!(rhos.windows(2).all(|w| w[0] < w[1]), "{rhos:?}");
    // the simulated plant (15 % heavier) lies inside: between the ends of the set
    let plant = value(&c.plant.spectral_radius);
    assert!(rhos[0] < plant && plant < rhos[3], "{plant} {rhos:?}");
}

/// `max_k ρ(I − dt/2 a_p(q_k)⁻¹ a_N(q_k) M)` along the desired motion of `e`, for the
/// paper's arm with links scaled by `mass_scale`.
fn mass_matrix_radius(e: &Experiment, mass_scale: &[f64], gains: &[f64]) -> f64 {
    use nalgebra::Matrix3;
    let nominal = PaperArm::nominal_params();
    let plant = nominal.with_mass_scale(&[mass_scale[0], mass_scale[1], mass_scale[2]]);
    let trajectory = desired_trajectory::<3>(e);
    let matrix = |m: [[f64; 3]; 3]| Matrix3::from_fn(|r, c| m[r][c]);
    let gains = Matrix3::from_diagonal(&nalgebra::Vector3::from_column_slice(gains));
    let mut radius = 0.0f64;
    for k in 0..e.intervals {
        let q = trajectory.at_sample(k, e.intervals).q;
        let a_n = matrix(PaperArm::mass_matrix(&nominal, &q));
        let a_p = matrix(PaperArm::mass_matrix(&plant, &q));
        let t = Matrix3::identity() - a_p.try_inverse().unwrap() * a_n * gains * (e.dt / 2.0);
        radius = t
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(radius, f64::max);
    }
    radius
}

/// Drawn plants come from the experiment's seed: the same for any thread count, inside
/// the box (per-link ranges here), and others for another seed.
#[test]
fn drawn_plants_are_seeded_and_independent_of_the_thread_count() {
    let set = "uncertainty.set={mass_scale: [[1.0, 1.2], [0.9, 1.0], [1.1, 1.1]], samples: 5}";
    let e = paper(&[
        "cases=[{name: constant, schedule: constant, gains: [0.05, 0.095, 0.06]}]",
        set,
        "trials=1",
    ]);
    let robust = |e: &Experiment, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let result = pool.install(|| run_experiment(e, &mut ()).unwrap());
        result.cases[0]
            .certificates
            .clone()
            .unwrap()
            .robust
            .unwrap()
    };
    let one = robust(&e, 1);
    assert_eq!(one, robust(&e, 2));
    assert_eq!((one.plants, one.sampling), (5, "random"));
    for s in &one.samples {
        let m = &s.mass_scale;
        assert!(
            (1.0..=1.2).contains(&m[0]) && (0.9..=1.0).contains(&m[1]),
            "{m:?}"
        );
        assert_eq!(m[2], 1.1);
    }
    let mut other = e.clone();
    other.seed = 2;
    assert_ne!(
        robust(&other, 2).samples[0].mass_scale,
        one.samples[0].mass_scale
    );
}

/// A planted gain with `ρ > 1`: the D-type law with `M = 500` at `dt = 10 ms` has the
/// surrogate's `ρ ≈ |1 − M dt/2| = 1.5`; the run's error grows from trial to trial.
#[test]
fn a_planted_gain_with_a_spectral_radius_above_one_makes_the_error_grow() {
    let e = paper(&[
        "learning={law: d}",
        "cases=[{name: planted, schedule: constant, gains: 500}]",
        "trials=4",
    ]);
    let result = run_experiment(&e, &mut ()).unwrap();
    let case = &result.cases[0];
    let c = case.certificates.as_ref().unwrap();
    let rho = value(&c.nominal.spectral_radius);
    eprintln!("{}", case_table(case));
    assert!((rho - 1.5).abs() < 0.05, "{rho}");
    assert!(value(&c.plant.spectral_radius) > 1.0);
    let peak = |t: &TrialRecord| t.max_abs_error.iter().copied().fold(0.0, f64::max);
    let grew = case
        .trials
        .windows(2)
        .skip(1)
        .all(|w| w[1].diverged || peak(&w[1]) > 2.0 * peak(&w[0]));
    assert!(grew, "{}", case_table(case));
    assert!(case.trials[4].diverged || peak(&case.trials[4]) > 100.0 * peak(&case.trials[0]));
}

fn l2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The lifted error of the law's output, `e_y` over samples `1..N`, of every trial.
struct OutputErrors<'a>(&'a LearningSpec, Vec<Vec<f64>>);

impl Observer for OutputErrors<'_> {
    fn trial_finished(&mut self, _: &CaseInfo, _: &TrialRecord, series: &TrialSeries) {
        self.1.push(lifted_error(self.0, series));
    }
}

/// A gain whose nominal certificate says monotone (`‖T‖₂ < 1`) decreases the error of
/// the law's output in every trial of a run on a plant with a small model error (links
/// 3 % heavier): the gradient law `Δu = β Gᵀ e_y` on `y = q + τ qd` with
/// `β = 1/σ_max(G)²`, for which `T = I − β G Gᵀ` is symmetric with eigenvalues in
/// `[0, 1)`. The certified quantity is `‖e_y^k‖₂`, the lifted error of the law's output
/// over samples `1..N`: on the linear model `‖e^{k+1}‖₂ ≤ ‖T‖₂ ‖e^k‖₂`; on the plant
/// the bound is `‖T_plant‖₂`, which the plant certificate gives.
#[test]
fn a_gain_certified_monotone_decreases_the_error_of_the_laws_output_in_every_trial() {
    let e = paper(&[
        "learning={law: gradient, weights: {output: 1}}",
        "uncertainty={mass_scale: 1.03}",
        "cases=[{name: gradient, schedule: constant, gains: 1}]",
    ]);
    let spec: &LearningSpec = &e.cases[0].learning;
    assert!(matches!(spec.law, Law::Gradient { .. }));
    let lin = linearise_along_desired::<PaperArm, 3>(
        &PaperArm::nominal_params(),
        &trial_settings::<3>(&e),
        &desired_trajectory::<3>(&e),
    )
    .unwrap();
    let system = law_system(spec, &lin).unwrap();
    // σ_max(G)² by power iteration on GᵀG
    let mut v: Vec<f64> = (0..system.input_len())
        .map(|i| 1.0 + (i % 7) as f64)
        .collect();
    let mut sigma2 = 0.0;
    for _ in 0..200 {
        let mut gv = vec![0.0; system.output_len()];
        system.apply(&v, &mut gv);
        let mut w = vec![0.0; system.input_len()];
        system.apply_transpose(&gv, &mut w);
        sigma2 = l2(&w) / l2(&v);
        let n = l2(&w);
        v = w.iter().map(|x| x / n).collect();
    }
    let beta = 1.0 / sigma2;
    let gains = format!("cases=[{{name: gradient, schedule: constant, gains: {beta}}}]");
    let e = paper(&[
        "learning={law: gradient, weights: {output: 1}}",
        "uncertainty={mass_scale: 1.03}",
        &gains,
        "trials=12",
    ]);
    let spec: &LearningSpec = &e.cases[0].learning;
    let mut errors = OutputErrors(spec, Vec::new());
    let result = run_experiment(&e, &mut errors).unwrap();
    let c = result.cases[0].certificates.as_ref().unwrap();
    let (nominal_norm, plant_norm) = (value(&c.nominal.norm), value(&c.plant.norm));
    eprintln!(
        "beta {beta}: nominal rho {} norm {nominal_norm}, plant rho {} norm {plant_norm}",
        value(&c.nominal.spectral_radius),
        value(&c.plant.spectral_radius)
    );
    assert!(c.surrogate.is_none());
    assert_eq!(c.gains, vec![beta; 3]);
    assert!(upper(&c.nominal.norm) < 1.0, "{:?}", c.nominal.norm);
    assert!(result.cases[0].trials.iter().all(|t| !t.diverged));
    let norms: Vec<f64> = errors.1.iter().map(|e| l2(e)).collect();
    assert_eq!(norms.len(), 13);
    let ratios: Vec<f64> = norms.windows(2).map(|w| w[1] / w[0]).collect();
    eprintln!("||e_y||: {norms:?}\nratios: {ratios:?}");
    assert!(ratios.iter().all(|&r| r < 1.0), "{ratios:?}");
    assert!(
        ratios.iter().all(|&r| r <= plant_norm.max(nominal_norm)),
        "{ratios:?} vs {plant_norm}"
    );
}

/// On the arm without armature (docs/method.md §5.5), the hard case, the paper's
/// constant gains: the plant certificate (simulation only) of sign-D's D-type
/// surrogate has `ρ < 1` but within `10⁻³` of 1, and the Lanczos bounds on `‖T‖₂`
/// straddle 1 (`N p = 15000`): it converges on the linear model, slowly and with no
/// monotone guarantee. The run shows just that: it
/// gets below the bound and stays there, but only after far more than the paper's 50
/// trials, and its largest error does not fall in every trial.
#[test]
fn on_the_arm_without_armature_the_plant_certificate_agrees_with_the_run() {
    let all: Vec<String> = [
        "robot=paper_arm_no_armature",
        "trials=250",
        "cases=[{name: constant, schedule: constant, gains: [0.05, 0.095, 0.06]}]",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let e = Experiment::parse(
        PAPER,
        Path::new("paper.yaml"),
        "paper",
        &all,
        &registered_robots(),
    )
    .unwrap();
    let result = run_experiment(&e, &mut ()).unwrap();
    let case = &result.cases[0];
    let c = case.certificates.as_ref().unwrap();
    let (rho, norm) = (value(&c.plant.spectral_radius), value(&c.plant.norm));
    eprintln!(
        "plant rho {rho} ({}), norm {norm} ({}); nominal rho {} norm {}; first converged {:?}",
        method(&c.plant.spectral_radius),
        method(&c.plant.norm),
        value(&c.nominal.spectral_radius),
        value(&c.nominal.norm),
        case.first_converged_trial
    );
    assert!(rho < 1.0 && 1.0 - rho < 1e-3, "{rho}");
    assert!(c.plant.norm.undecided(), "{norm}");
    let first = case.first_converged_trial.expect("the run converges");
    assert!(first > 50, "{first}");
    let peak = |t: &TrialRecord| t.max_abs_error.iter().copied().fold(0.0, f64::max);
    let rises = case
        .trials
        .windows(2)
        .filter(|w| peak(&w[1]) > peak(&w[0]))
        .count();
    assert!(rises > 0);
}
