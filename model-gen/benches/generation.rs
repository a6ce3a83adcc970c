//! Generation time of model-gen (derive + emit + format) per robot, including a
//! 7-DOF arm (the aim: under 1 s for a 7-DOF arm).

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};

fn robots() -> Vec<(String, robot::model::Robot, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = [
        root.join("../robots/paper_arm.yaml"),
        root.join("../robots/puma560.yaml"),
        root.join("benches/fixtures/arm7.yaml"),
    ];
    files
        .iter()
        .filter(|f| f.exists())
        .map(|f| {
            let text = std::fs::read_to_string(f).unwrap();
            let robot = robot::load::load_robot_str(&text, f).unwrap();
            (robot.name.clone(), robot, text)
        })
        .collect()
}

fn generation(c: &mut Criterion) {
    let mut group = c.benchmark_group("generation");
    group.sample_size(10);
    for (name, robot, text) in robots() {
        group.bench_function(&name, |b| {
            b.iter(|| model_gen::emit::generate_single(&robot, "bench.yaml", &text).len())
        });
        group.bench_function(format!("{name}/derive_only"), |b| {
            b.iter(|| {
                model_gen::derive::derive(&robot, &model_gen::derive::DeriveOptions::default())
                    .graph
                    .len()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, generation);
criterion_main!(benches);
