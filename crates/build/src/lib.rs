//! hint2-build: what the workspace's build scripts share (a build-dependency
//! only). With the `mujoco` feature of the package being built, its
//! binaries and tests get an rpath to the MuJoCo library fetched by
//! `scripts/setup-mujoco.sh`, so that they run without LD_LIBRARY_PATH. It
//! never fails: a missing library gives a `cargo:warning` (mujoco-rs's own
//! build script then reports the link problem).

use std::path::PathBuf;

/// Emits the rpath to `$MUJOCO_DYNAMIC_LINK_DIR`, or to
/// `third_party/mujoco/lib` under the workspace root, which is `to_root`
/// relative to the package being built (`.` for the root package,
/// `../..` for a member under `crates/`). Nothing without the `mujoco`
/// feature.
pub fn mujoco_rpath(to_root: &str) {
    println!("cargo:rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_none() {
        return;
    }
    let dir = match std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR") {
        Some(d) => PathBuf::from(d),
        None => match std::env::var_os("CARGO_MANIFEST_DIR") {
            Some(m) => PathBuf::from(m)
                .join(to_root)
                .join("third_party/mujoco/lib"),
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
