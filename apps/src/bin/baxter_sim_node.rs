//! `baxter-sim-node`: a simulated Baxter behind Baxter's ROS1 interface.
//!
//! Publishes `/robot/joint_states` at 100 Hz, `/robot/state`, the endpoint and gripper
//! states and the hand cameras, and obeys joint commands (with the command timeout),
//! gripper commands (acknowledged) and enable/stop/reset, so `baxter-grasp` and the
//! `RosBaxter` backend run over a real ROS master exactly as on the robot.
//!
//! ```text
//! ROS_MASTER_URI=http://127.0.0.1:11311 baxter-sim-node [--name /baxter_sim] [--rate 100]
//! ```

use baxter_driver::ros::{SimNodeOptions, run_sim};
use baxter_driver::{SimBaxter, SimConfig};
use clap::Parser;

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
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let master = cli.master_uri.unwrap_or_else(|| {
        std::env::var("ROS_MASTER_URI").unwrap_or_else(|_| "http://127.0.0.1:11311".into())
    });
    // The node applies Baxter's wall-clock command timeout itself.
    let config = SimConfig {
        command_timeout_s: None,
        ..SimConfig::default()
    };
    let sim = match SimBaxter::new(config) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("baxter-sim-node: {e}");
            return std::process::ExitCode::FAILURE;
        }
    };
    let mut options = SimNodeOptions::new(&master);
    options.node_name = cli.name;
    options.rate_hz = cli.rate;
    options.camera_rate_hz = cli.camera_rate;
    eprintln!("baxter-sim-node: serving a simulated Baxter on {master}");
    match run_sim(sim, options) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("baxter-sim-node: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
