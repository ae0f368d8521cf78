//! Helpers of the tests over a real ROS master: finding the master, serialising scenarios,
//! and child nodes that die with the test.

use std::process::Child;
use std::sync::{Mutex, MutexGuard};
use std::time::Duration;

/// Baxter's topics are global: one scenario at a time per master.
static SERIAL: Mutex<()> = Mutex::new(());

/// Whether CI asked for the ROS tests (`BAXTER_ROS_REQUIRED=1`): then a missing master fails
/// them instead of skipping.
pub fn required() -> bool {
    std::env::var("BAXTER_ROS_REQUIRED").is_ok_and(|v| v == "1")
}

/// The master URI when one answers at `$ROS_MASTER_URI`, holding the serialising lock; `None`
/// (the test skips) otherwise, unless [`required`].
pub fn master() -> Option<(String, MutexGuard<'static, ()>)> {
    let skip = |why: String| {
        assert!(!required(), "BAXTER_ROS_REQUIRED=1 but {why}");
        eprintln!("note: skipping ROS test: {why}");
        None
    };
    let Ok(uri) = std::env::var("ROS_MASTER_URI") else {
        return skip("ROS_MASTER_URI is not set".into());
    };
    let hostport = uri
        .trim_start_matches("http://")
        .trim_end_matches('/')
        .to_string();
    let reachable = std::net::ToSocketAddrs::to_socket_addrs(&hostport)
        .ok()
        .and_then(|mut a| a.next())
        .is_some_and(|a| std::net::TcpStream::connect_timeout(&a, Duration::from_secs(1)).is_ok());
    if !reachable {
        return skip(format!("no ROS master answers at {uri}"));
    }
    Some((uri, SERIAL.lock().unwrap_or_else(|p| p.into_inner())))
}

/// A child process killed when dropped.
pub struct Node(pub Child);

impl Drop for Node {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A node name of this process: a killed node's registrations outlive it in the master,
/// and a later node of the same name would be told to shut down in its place.
pub fn unique(name: &str) -> String {
    format!("{name}_{}", std::process::id())
}
