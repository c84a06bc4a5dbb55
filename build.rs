//! Build script of the hint2 package (the binaries and the integration
//! tests): with the `mujoco` feature, adds an rpath to the MuJoCo library fetched by
//! `scripts/setup-mujoco.sh`, so that the binaries and tests run without
//! LD_LIBRARY_PATH. It never fails: a missing library gives a
//! `cargo:warning` (mujoco-rs's own build script then reports the link
//! problem).

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_none() {
        return;
    }
    let dir = match std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR") {
        Some(d) => PathBuf::from(d),
        None => match std::env::var_os("CARGO_MANIFEST_DIR") {
            Some(m) => PathBuf::from(m).join("third_party/mujoco/lib"),
            None => return,
        },
    };
    if !dir.join("libmujoco.so").exists() {
        println!(
            "cargo:warning=libmujoco.so not found in {}; run `bash scripts/setup-mujoco.sh` first",
            dir.display()
        );
    }
    println!(
        "cargo:rerun-if-changed={}",
        dir.join("libmujoco.so").display()
    );
    println!("cargo:rustc-link-arg=-Wl,-rpath,{}", dir.display());
}
