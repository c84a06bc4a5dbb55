//! Build script of the hint2 package (the binaries and the integration
//! tests): the rpath to the MuJoCo library with the `mujoco` feature
//! (`hint2_build::mujoco_rpath`).

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    hint2_build::mujoco_rpath(".");
}
