//! Runs TRAC-IK's protocol on both of Baxter's arms and prints success rate and timing.
//!
//! `cargo run --release -p baxter-driver --example ik_protocol [poses]` (default 10,000).

use baxter_driver::description::{Arm, BaxterModel};
use baxter_driver::ik::IkOptions;
use baxter_driver::protocol::run_ik_protocol;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let poses: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(10_000);
    let model = BaxterModel::new()?;
    for arm in Arm::BOTH {
        let r = run_ik_protocol(model.arm(arm), poses, 2024, &IkOptions::default());
        println!(
            "{} arm: {}/{} solved ({:.2} %), mean {:.4} ms, median {:.4} ms, max {:.3} ms, {:.1} iterations per success",
            arm.name(),
            r.successes,
            r.poses,
            100.0 * r.success_rate(),
            1e3 * r.mean_time_s,
            1e3 * r.median_time_s,
            1e3 * r.max_time_s,
            r.mean_iterations
        );
    }
    Ok(())
}
