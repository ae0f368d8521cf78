//! ROS1 message types generated at build time from the definitions in the crate's `msg/`
//! directory (Baxter's `baxter_core_msgs` and the std, geometry and sensor messages it uses).
//!
//! Each type implements roslibrust's `RosMessageType`, which carries the ROS type name and
//! the md5 sum the robot checks when a connection is made.

#![allow(
    missing_docs,
    clippy::all,
    clippy::pedantic,
    rust_2018_idioms,
    non_snake_case,
    non_camel_case_types
)]

include!(concat!(env!("OUT_DIR"), "/ros_messages.rs"));
