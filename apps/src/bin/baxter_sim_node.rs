//! `baxter-sim-node`: a simulated Baxter behind Baxter's ROS1 interface.
//!
//! Publishes `/robot/joint_states` at 100 Hz, `/robot/state`, the endpoint and gripper
//! states and the hand cameras, and obeys joint commands (with the command timeout),
//! gripper commands (acknowledged) and enable/stop/reset, so `baxter-grasp` and the
//! `RosBaxter` backend run over a real ROS master exactly as on the robot.
//!
//! With a scene (`--object-mesh FILE --object-pose FILE`, repeatable, the pose JSON in the
//! forms `baxter-grasp pick --object-pose` takes) the grippers really grip, carry and release
//! the objects, which rest on a table at their lowest point, and each object's pose is
//! published on `/tf` as `base -> <name>` (the mesh's file stem, or `--object-name`), as the
//! course's visual tags were:
//!
//! ```text
//! ROS_MASTER_URI=http://127.0.0.1:11311 baxter-sim-node [--name /baxter_sim] [--rate 100] \
//!     [--object-mesh box.obj --object-pose box_pose.json [--object-name box]] [--tf-rate 10] \
//!     [--fingers narrow|wide]
//! ```
//!
//! Its grippers carry Baxter's narrow fingers (`--fingers wide`: the wide ones), as `pick`'s
//! planner assumes by default, so that a reported position means the width `pick` expects.

#![allow(non_snake_case)]

use std::path::{Path, PathBuf};

use baxter_driver::ros::{SimNodeOptions, run_sim};
use baxter_driver::{SimBaxter, SimConfig};
use clap::Parser;
use mesh_sampling::{LoadOptions, MeshSurface, RepairOptions};

// The pick's own pose parsing (baxter-grasp's) and scene (baxter-pick's), so the stand-in's
// objects are exactly the ones `baxter-grasp pick` simulates.
use baxter_grasp::Fingers;
use baxter_grasp::inputs::{object_name, object_pose};
use baxter_pick::{lowest_z_B, sim_gripper, sim_object};

/// Command line of `baxter-sim-node`.
#[derive(Debug, Parser)]
#[command(
    name = "baxter-sim-node",
    about = "A simulated Baxter behind Baxter's ROS1 interface"
)]
struct Cli {
    /// ROS master URI (default: $ROS_MASTER_URI, else http://127.0.0.1:11311).
    #[arg(long)]
    master_uri: Option<String>,
    /// Node name.
    #[arg(long, default_value = "/baxter_sim")]
    name: String,
    /// State publishing and simulation rate (Hz).
    #[arg(long, default_value_t = 100.0)]
    rate: f64,
    /// Hand camera image rate while subscribed (Hz, 0 = never).
    #[arg(long, default_value_t = 1.0)]
    camera_rate: f64,
    /// An object's mesh (OBJ or STL; repeat for more objects, each with an --object-pose).
    #[arg(long)]
    object_mesh: Vec<PathBuf>,
    /// The pose in `base` of the object of the same position: `{"X_BO": [16, row-major]}` or
    /// `{"position": [x, y, z], "quaternion_xyzw": [x, y, z, w]}`.
    #[arg(long)]
    object_pose: Vec<PathBuf>,
    /// The objects' /tf frame names, in order (default: each mesh's file stem).
    #[arg(long)]
    object_name: Vec<String>,
    /// Scale applied to every object mesh (e.g. 0.001 for millimetres).
    #[arg(long, default_value_t = 1.0)]
    object_scale: f64,
    /// Table top height in base (m); default the objects' lowest point, or -0.2 without objects.
    #[arg(long, allow_negative_numbers = true)]
    table_z: Option<f64>,
    /// Rate of the objects' `base -> <name>` transforms on /tf (Hz, 0 = never).
    #[arg(long, default_value_t = 10.0)]
    tf_rate: f64,
    /// Simulate each object as its mesh's bounding box (red, and drawn in the hand-camera
    /// images, which show boxes only): for a cube found with `pick --cube-from-camera`. The
    /// bounding box must be centred on the mesh's frame O.
    #[arg(long)]
    object_box: bool,
    /// Seed of the objects' surface samples.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Baxter's finger set on both grippers, as `baxter-grasp pick --fingers`: `narrow`
    /// (contacts 0.01-0.04 m apart, open 5.17 cm) or `wide` (0.03-0.075 m).
    #[arg(long, value_enum, default_value_t = Fingers::Narrow)]
    fingers: Fingers,
}

/// One object of the scene: its name, mesh and pose.
struct SceneObject {
    name: String,
    mesh: MeshSurface,
    X_BO: nalgebra::Isometry3<f64>,
}

fn read_objects(cli: &Cli) -> Result<Vec<SceneObject>, String> {
    if cli.object_mesh.len() != cli.object_pose.len() {
        return Err(format!(
            "got {} --object-mesh and {} --object-pose; expected one pose per mesh",
            cli.object_mesh.len(),
            cli.object_pose.len()
        ));
    }
    if !cli.object_name.is_empty() && cli.object_name.len() != cli.object_mesh.len() {
        return Err(format!(
            "got {} --object-name for {} objects; expected none or one per object",
            cli.object_name.len(),
            cli.object_mesh.len()
        ));
    }
    let load = |p: &Path| {
        MeshSurface::load(
            p,
            &LoadOptions::new().with_scale(cli.object_scale),
            &RepairOptions::default(),
        )
        .map_err(|e| format!("--object-mesh {}: {e}", p.display()))
    };
    let mut out: Vec<SceneObject> = Vec::new();
    for (k, (mesh_path, pose_path)) in cli.object_mesh.iter().zip(&cli.object_pose).enumerate() {
        let text = std::fs::read_to_string(pose_path)
            .map_err(|e| format!("cannot read --object-pose {}: {e}", pose_path.display()))?;
        let X_BO =
            object_pose(&text).map_err(|e| format!("object pose {}: {e}", pose_path.display()))?;
        let name = cli
            .object_name
            .get(k)
            .cloned()
            .unwrap_or_else(|| object_name(mesh_path));
        if out.iter().any(|o| o.name == name) {
            return Err(format!(
                "two objects are named `{name}`; expected distinct /tf frames (give --object-name)"
            ));
        }
        out.push(SceneObject {
            name,
            mesh: load(mesh_path)?,
            X_BO,
        });
    }
    Ok(out)
}

/// The simulation with the scene's objects on the table.
fn build_sim(cli: &Cli, objects: &[SceneObject]) -> Result<SimBaxter, String> {
    let lowest = objects
        .iter()
        .map(|o| lowest_z_B(&o.mesh, &o.X_BO))
        .fold(f64::INFINITY, f64::min);
    let table_z = cli
        .table_z
        .unwrap_or(if lowest.is_finite() { lowest } else { -0.2 });
    // The node applies Baxter's wall-clock command timeout itself.
    let fingers = cli
        .fingers
        .gripper()
        .map_err(|e| format!("--fingers: {e}"))?;
    let config = SimConfig {
        command_timeout_s: None,
        table_top_z: table_z,
        gripper: sim_gripper(&fingers),
        ..SimConfig::default()
    };
    let mut sim = SimBaxter::new(config).map_err(|e| e.to_string())?;
    for o in objects {
        let object = if cli.object_box {
            let bb = &o.mesh.report().bounding_box;
            let centre_O = (bb.min.coords + bb.max.coords) / 2.0;
            if centre_O.norm() > 1e-9 {
                return Err(format!(
                    "--object-box: the bounding box of `{}` is centred at {:?} m in its frame; expected the origin",
                    o.name,
                    centre_O.as_slice()
                ));
            }
            baxter_driver::SimObject::cuboid(&o.name, bb.max.coords - bb.min.coords, o.X_BO)
        } else {
            sim_object(&o.name, &o.mesh, o.X_BO, 4000, cli.seed)
        };
        sim.add_object(object).map_err(|e| e.to_string())?;
    }
    Ok(sim)
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let master = cli.master_uri.clone().unwrap_or_else(|| {
        std::env::var("ROS_MASTER_URI").unwrap_or_else(|_| "http://127.0.0.1:11311".into())
    });
    let sim = match read_objects(&cli).and_then(|objects| {
        let sim = build_sim(&cli, &objects)?;
        for o in &objects {
            let p = o.X_BO.translation.vector;
            eprintln!(
                "baxter-sim-node: object `{}` at [{:.3}, {:.3}, {:.3}] m on the table at z = {:.3} m",
                o.name,
                p.x,
                p.y,
                p.z,
                sim.config().table_top_z
            );
        }
        Ok(sim)
    }) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("baxter-sim-node: {e}");
            return std::process::ExitCode::from(2);
        }
    };
    let mut options = SimNodeOptions::new(&master);
    options.node_name = cli.name;
    options.rate_hz = cli.rate;
    options.camera_rate_hz = cli.camera_rate;
    options.tf_rate_hz = cli.tf_rate;
    eprintln!("baxter-sim-node: serving a simulated Baxter on {master}");
    match run_sim(sim, options) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("baxter-sim-node: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cli(args: &[&str]) -> Cli {
        Cli::try_parse_from(std::iter::once("baxter-sim-node").chain(args.iter().copied())).unwrap()
    }

    #[test]
    fn a_box_scene_rests_on_its_table_and_mismatched_flags_are_refused() {
        let dir = std::env::temp_dir().join(format!("sim_node_scene_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let obj = dir.join("crate.obj");
        let raw = mesh_sampling::shapes::cuboid(nalgebra::Vector3::new(0.04, 0.04, 0.06)).unwrap();
        let mut text = String::new();
        for v in &raw.positions {
            text += &format!("v {} {} {}\n", v.x, v.y, v.z);
        }
        for f in &raw.triangles {
            text += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
        }
        std::fs::write(&obj, text).unwrap();
        let pose = dir.join("pose.json");
        std::fs::write(
            &pose,
            r#"{"position": [0.7, 0.3, -0.17], "quaternion_xyzw": [0, 0, 0, 1]}"#,
        )
        .unwrap();
        let (o, p) = (obj.to_str().unwrap(), pose.to_str().unwrap());
        let c = cli(&["--object-mesh", o, "--object-pose", p]);
        let objects = read_objects(&c).unwrap();
        assert_eq!(objects[0].name, "crate");
        let sim = build_sim(&c, &objects).unwrap();
        // The box's bottom is 3 cm below its centre: the table is at -0.2 m.
        assert!((sim.config().table_top_z + 0.2).abs() < 1e-9);
        assert_eq!(sim.objects().len(), 1);
        assert_eq!(sim.objects()[0].X_BO.translation.y, 0.3);

        let named = cli(&[
            "--object-mesh",
            o,
            "--object-pose",
            p,
            "--object-name",
            "box_tag",
        ]);
        assert_eq!(read_objects(&named).unwrap()[0].name, "box_tag");
        let e = read_objects(&cli(&["--object-mesh", o])).err().unwrap();
        assert!(e.contains("one pose per mesh"), "{e}");
        let twice = cli(&[
            "--object-mesh",
            o,
            "--object-pose",
            p,
            "--object-mesh",
            o,
            "--object-pose",
            p,
        ]);
        let e = read_objects(&twice).err().unwrap();
        assert!(e.contains("two objects are named `crate`"), "{e}");
        let bad = dir.join("bad.json");
        std::fs::write(&bad, r#"{"position": [0.7, 0.3]}"#).unwrap();
        let e = read_objects(&cli(&[
            "--object-mesh",
            o,
            "--object-pose",
            bad.to_str().unwrap(),
        ]))
        .err()
        .unwrap();
        assert!(e.contains("bad.json") && e.contains("together"), "{e}");
        assert!(build_sim(&cli(&[]), &[]).unwrap().config().table_top_z == -0.2);
        // As a box: the box's own extents, centred on O.
        let boxed = cli(&["--object-mesh", o, "--object-pose", p, "--object-box"]);
        let sim = build_sim(&boxed, &read_objects(&boxed).unwrap()).unwrap();
        assert!(matches!(
            &sim.objects()[0].shape,
            baxter_driver::ObjectShape::Box { half_extents }
                if (half_extents - nalgebra::Vector3::new(0.02, 0.02, 0.03)).norm() < 1e-12
        ));
        let mut off = read_objects(&boxed).unwrap();
        let mut shifted = raw.clone();
        for p in &mut shifted.positions {
            p.x += 0.01;
        }
        off[0].mesh = MeshSurface::from_raw(shifted, &RepairOptions::default()).unwrap();
        let e = build_sim(&boxed, &off).err().unwrap();
        assert!(e.contains("expected the origin"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
