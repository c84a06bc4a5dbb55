//! Build script of hint2-runtime: sets `cfg(hint2_avx512)` when the compiler
//! has stable AVX-512 intrinsics (rustc 1.89 or newer; the crate's MSRV is
//! older, and without the cfg `nn`'s matrix products use `matrixmultiply`
//! only). With the `mujoco` feature, adds an rpath to the MuJoCo library
//! fetched by `scripts/setup-mujoco.sh` (in the workspace root's
//! `third_party/`), so that this crate's tests run without LD_LIBRARY_PATH. It never fails: a missing library gives a
//! `cargo:warning` (mujoco-rs's own build script then reports the link
//! problem).

use std::path::PathBuf;

/// The minor version of `$RUSTC` (1.x), if it can be read.
fn rustc_minor() -> Option<u32> {
    let rustc = std::env::var_os("RUSTC")?;
    let out = std::process::Command::new(rustc)
        .arg("--version")
        .output()
        .ok()?;
    let text = String::from_utf8(out.stdout).ok()?;
    let version = text.split_whitespace().nth(1)?;
    let mut parts = version.split('.');
    (parts.next()? == "1").then_some(())?;
    parts.next()?.parse().ok()
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    println!("cargo::rustc-check-cfg=cfg(hint2_avx512)");
    if rustc_minor().is_some_and(|m| m >= 89) {
        println!("cargo:rustc-cfg=hint2_avx512");
    }
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_none() {
        return;
    }
    let dir = match std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR") {
        Some(d) => PathBuf::from(d),
        None => match std::env::var_os("CARGO_MANIFEST_DIR") {
            Some(m) => PathBuf::from(m).join("../../third_party/mujoco/lib"),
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
