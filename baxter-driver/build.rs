//! With the `ros` feature, generates the ROS1 message types from the definitions in `msg/`
//! (roslibrust's codegen) into `$OUT_DIR/ros_messages.rs`.

fn main() {
    #[cfg(feature = "ros")]
    ros::generate();
}

#[cfg(feature = "ros")]
mod ros {
    use std::path::PathBuf;

    pub fn generate() {
        let root = PathBuf::from(
            std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"),
        );
        let msg = root.join("msg");
        // Only our own packages: ROS_PACKAGE_PATH on a developer's machine must not change
        // what is generated.
        let (tokens, deps) =
            roslibrust_codegen::find_and_generate_ros_messages_without_ros_package_path(vec![
                msg.clone(),
            ])
            .unwrap_or_else(|e| panic!("generating ROS messages from {}: {e}", msg.display()));
        println!("cargo:rerun-if-changed={}", msg.display());
        for d in deps {
            println!("cargo:rerun-if-changed={}", d.display());
        }
        let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"))
            .join("ros_messages.rs");
        std::fs::write(&out, tokens.to_string())
            .unwrap_or_else(|e| panic!("writing {}: {e}", out.display()));
    }
}
