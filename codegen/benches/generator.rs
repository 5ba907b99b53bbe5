//! The generator's run for each shipped spec: derivation with Symbolica,
//! optimization and emission (not formatting or file writing).
//!
//! Symbolica's free mode allows one instance at a time: do not run this
//! beside a build that regenerates the equations.

use criterion::{Criterion, criterion_group, criterion_main};

fn generator(c: &mut Criterion) {
    let mut group = c.benchmark_group("generator");
    group.sample_size(10);
    for (name, path, text) in [
        (
            "boxfish",
            boxfish_model_spec::BOXFISH_SPEC_PATH,
            boxfish_model_spec::BOXFISH_SPEC,
        ),
        (
            "cart_arm",
            boxfish_model_spec::CART_ARM_SPEC_PATH,
            boxfish_model_spec::CART_ARM_SPEC,
        ),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let g = boxfish_codegen::generate(path, text, "bench")
                    .expect("the shipped specs generate");
                std::hint::black_box(g.rust.len())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, generator);
criterion_main!(benches);
