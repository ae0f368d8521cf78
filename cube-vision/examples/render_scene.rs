//! Renders a random scene to PNG, writes its camera as the JSON the `baxter-grasp locate-cube`
//! command reads, locates the cube and prints the estimate beside the ground truth.
//!
//! `cargo run --release -p cube-vision --example render_scene -- OUT_DIR [SEED] [TILT_DEG]`

use cube_vision::render::{self, ViewSpec};
use cube_vision::{ColorTarget, LocateConfig, locate};

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| ".".into()));
    let seed: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let tilt: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(30.0);
    let scene = render::random_scene(
        &ViewSpec {
            tilt_deg: tilt,
            ..ViewSpec::default()
        },
        seed,
    );
    let img = render::render(&scene);
    std::fs::create_dir_all(&dir).expect("output directory");
    img.save(dir.join("frame.png")).expect("write frame.png");
    let cam = &scene.camera;
    let (k, d) = (cam.intrinsics(), cam.distortion());
    let m = cam.X_WC().to_homogeneous();
    let x: Vec<String> = (0..4)
        .flat_map(|r| (0..4).map(move |c| format!("{}", m[(r, c)])))
        .collect();
    let json = format!(
        "{{\"width\": {}, \"height\": {}, \"K\": [{}, {}, {}, 0, {}, {}, 0, 0, 1], \"D\": [{}, {}, {}, {}, {}], \"X_WC\": [{}]}}\n",
        cam.width(),
        cam.height(),
        k.fx,
        k.skew,
        k.cx,
        k.fy,
        k.cy,
        d.k1,
        d.k2,
        d.p1,
        d.p2,
        d.k3,
        x.join(", ")
    );
    std::fs::write(dir.join("camera.json"), json).expect("write camera.json");
    let truth = scene.solids[0];
    println!(
        "truth:    p_W = {:.4?}, yaw = {:.2} deg",
        truth.p_WCentre.coords.as_slice(),
        cube_vision::wrap_quarter_turn(truth.yaw).to_degrees()
    );
    let cfg = LocateConfig {
        color: ColorTarget::Red,
        ..LocateConfig::default()
    };
    match locate(&img, cam, &cfg) {
        Ok(e) => println!(
            "estimate: p_W = {:.4?}, yaw = {:.2} deg, residual {:.2} px, edge {:.2} mm",
            e.p_WCube.coords.as_slice(),
            e.yaw.to_degrees(),
            e.residual_px,
            e.edge_length_m * 1e3
        ),
        Err(e) => println!("no estimate: {e}"),
    }
}
