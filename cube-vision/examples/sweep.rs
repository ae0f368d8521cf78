//! The accuracy protocol: random poses per camera tilt (0, 20, 40 degrees), 50 mm cube,
//! camera 0.4-0.8 m away, both methods on the same renders. Prints median / 95th-percentile xy
//! error and median yaw error per tilt.
//!
//! `cargo run --release -p cube-vision --example sweep -- 100` (poses per tilt; default 20).

use cube_vision::render::{self, ViewSpec};
use cube_vision::{ColorTarget, LocateConfig, Method, locate, wrap_quarter_turn};

fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    let hard = std::env::args().any(|a| a == "--hard");
    println!(
        "{n} poses per tilt{}",
        if hard {
            ", hard scenes (tinted table, colour noise, distractor)"
        } else {
            ""
        }
    );
    for tilt in [0.0, 20.0, 40.0] {
        let mut spec = ViewSpec {
            tilt_deg: tilt,
            ..ViewSpec::default()
        };
        if hard {
            spec.table_rgb = [170.0, 140.0, 110.0];
            spec.distractor = true;
            spec.noise = render::Noise {
                sigma: 3.0,
                per_channel: true,
            };
            spec.blur_sigma_px = 1.0;
        }
        for method in [Method::Contour, Method::Course] {
            let cfg = LocateConfig {
                color: ColorTarget::Red,
                method,
                ..LocateConfig::default()
            };
            let (mut exy, mut eyaw, mut fails) = (Vec::new(), Vec::new(), 0);
            for seed in 0..n {
                let scene = render::random_scene(&spec, seed + 1000 * tilt as u64);
                let img = render::render(&scene);
                let truth = scene.solids[0];
                match locate(&img, &scene.camera, &cfg) {
                    Ok(e) => {
                        exy.push((e.p_WCube.xy() - truth.p_WCentre.xy()).norm() * 1000.0);
                        eyaw.push(wrap_quarter_turn(e.yaw - truth.yaw).abs().to_degrees());
                    }
                    Err(err) => {
                        fails += 1;
                        if std::env::var_os("VERBOSE").is_some() {
                            println!("  seed {seed}: {err}");
                        }
                    }
                }
            }
            let med = percentile(&mut exy, 0.5);
            let p95 = percentile(&mut exy, 0.95);
            let max = percentile(&mut exy, 1.0);
            let ymed = percentile(&mut eyaw, 0.5);
            println!(
                "tilt {tilt:>4} deg  {:<8} xy median {med:6.2} mm  p95 {p95:6.2} mm  max {max:6.2} mm  yaw median {ymed:5.2} deg  failures {fails}/{n}",
                method.name()
            );
        }
    }
}
