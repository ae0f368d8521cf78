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

/// The `pick --backend ros` timeout flags for a busy 2-core machine (the defaults are for the
/// robot's own computer; see [`busy_options`]).
pub const BUSY_TIMEOUT_ARGS: [&str; 6] = [
    "--ros-startup-timeout",
    "30",
    "--ros-max-state-age",
    "1.0",
    "--ros-connection-timeout",
    "2",
];

/// Backend options for node `name` (made [`unique`]) with the timeouts of a busy machine.
#[cfg(feature = "ros")]
pub fn busy_options(uri: &str, name: &str) -> baxter_driver::ros::RosOptions {
    let mut o = baxter_driver::ros::RosOptions::new(uri);
    o.node_name = unique(name);
    // Registering ~25 topics with Debian's (Python) master takes seconds on a busy 2-core
    // machine; the defaults are for a robot's dedicated computer.
    o.startup_timeout_s = 15.0;
    // States published at 100 Hz arrive with pauses of over 0.5 s on a loaded 2-core CI machine
    // (0.507 s and 0.537 s seen in stop 25's runs, with nothing else compiling); the robot's
    // defaults (0.1 s, 1 s) are for its dedicated computer and are unit-tested in
    // baxter-driver. The killed stand-in is still reported within 2 s.
    o.max_state_age_s = 1.0;
    o.connection_timeout_s = 2.0;
    o
}

/// Connects with `o`, retrying for 30 s: the stand-in needs a moment to register.
#[cfg(feature = "ros")]
pub fn connect(o: baxter_driver::ros::RosOptions) -> baxter_driver::ros::RosBaxter {
    let t0 = std::time::Instant::now();
    loop {
        match baxter_driver::ros::RosBaxter::connect(o.clone()) {
            Ok(r) => return r,
            Err(e) if t0.elapsed() < Duration::from_secs(30) => {
                eprintln!("waiting for the stand-in: {e}");
            }
            Err(e) => panic!("could not connect to the stand-in: {e}"),
        }
    }
}

/// A subscriber of our own (node `name`, made [`unique`]) to the left arm's joint commands,
/// calling `on` with each; it listens until [`CommandListener::stop`] or until dropped.
#[cfg(feature = "ros")]
pub fn listen_to_left_joint_commands(
    uri: &str,
    name: &str,
    mut on: impl FnMut(baxter_driver::ros::msgs::baxter_core_msgs::JointCommand) + Send + 'static,
) -> CommandListener {
    use baxter_driver::ros::msgs::baxter_core_msgs::JointCommand;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap();
    let (nh, mut sub) = runtime.block_on(async {
        let nh = roslibrust::ros1::NodeHandle::new(uri, &unique(name))
            .await
            .unwrap();
        let sub = nh
            .subscribe::<JointCommand>("/robot/limb/left/joint_command", 100)
            .await
            .unwrap();
        (nh, sub)
    });
    let task = runtime.spawn(async move {
        let _nh = nh;
        while let Some(Ok(m)) = sub.next().await {
            on(m);
        }
    });
    CommandListener {
        task,
        _runtime: runtime,
    }
}

/// See [`listen_to_left_joint_commands`].
#[cfg(feature = "ros")]
pub struct CommandListener {
    task: tokio::task::JoinHandle<()>,
    _runtime: tokio::runtime::Runtime,
}

#[cfg(feature = "ros")]
impl CommandListener {
    /// Stops listening (cancels the task; a callback already running finishes).
    pub fn stop(&self) {
        self.task.abort();
    }
}
