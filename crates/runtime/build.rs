//! Build script of hint2-runtime: sets `cfg(hint2_avx512)` when the compiler
//! has stable AVX-512 intrinsics (rustc 1.89 or newer; the crate's MSRV is
//! older, and without the cfg `nn`'s matrix products use `matrixmultiply`
//! only). With the `mujoco` feature, this crate's tests get the rpath to the
//! MuJoCo library (`hint2_build::mujoco_rpath`).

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
    println!("cargo::rustc-check-cfg=cfg(hint2_avx512)");
    if rustc_minor().is_some_and(|m| m >= 89) {
        println!("cargo:rustc-cfg=hint2_avx512");
    }
    hint2_build::mujoco_rpath("../..");
}
