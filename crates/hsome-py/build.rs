//! The MuJoCo library's folder as the module's run path, so `import hsome` finds it without
//! `LD_LIBRARY_PATH` (as the `hsome` binary does).

fn main() {
    // `.cargo/config.toml` (or the user's own environment) names MuJoCo's folder, absolute.
    println!("cargo:rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
