//! Whole-`locate` benchmarks on a 1280x800 frame (issue target: <= 3 ms median for the contour
//! method, single-threaded), plus the stages the course baseline spends its time in.

use criterion::{Criterion, criterion_group, criterion_main};
use cube_vision::render::{self, ViewSpec};
use cube_vision::{ColorTarget, LocateConfig, Method, locate};
use std::hint::black_box;

fn bench_locate(c: &mut Criterion) {
    let scene = render::random_scene(
        &ViewSpec {
            tilt_deg: 20.0,
            distance_m: (0.6, 0.6),
            ..ViewSpec::default()
        },
        3,
    );
    let img = render::render(&scene);
    let cam = &scene.camera;
    for (name, cfg) in [
        (
            "locate_contour_red_1280x800",
            LocateConfig {
                color: ColorTarget::Red,
                ..LocateConfig::default()
            },
        ),
        ("locate_contour_auto_1280x800", LocateConfig::default()),
        (
            "locate_course_1280x800",
            LocateConfig {
                method: Method::Course,
                ..LocateConfig::default()
            },
        ),
    ] {
        locate(&img, cam, &cfg).expect("the benchmark scene has one visible cube");
        c.bench_function(name, |b| b.iter(|| locate(black_box(&img), cam, &cfg)));
    }
    c.bench_function("hsv_full_frame_1280x800", |b| {
        b.iter(|| cube_vision::hsv::convert_image(black_box(&img)))
    });
}

criterion_group!(benches, bench_locate);
criterion_main!(benches);
