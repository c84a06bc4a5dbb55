//! Offscreen frames of calvin-ur5e from the scene's fixed camera `front`
//! (EGL; on a machine without a GPU Mesa's llvmpipe renders), written as PNG.
//!
//! Invariants: frames are written atomically (a temporary file in the same
//! folder, then a rename); a missing EGL/GL stack is an error from
//! [`Frames::new`], never a panic.

use std::path::Path;

use mujoco_rs::prelude::*;
use mujoco_rs::renderer::MjRenderer;

use super::env::CalvinEnv;
use super::scene::{Scene, SimError, sim_err};

/// Frame size in pixels (the scene's offscreen buffer is this size).
pub const WIDTH: u32 = 640;
pub const HEIGHT: u32 = 480;

/// A renderer bound to the scene's fixed camera.
pub struct Frames {
    renderer: MjRenderer,
}

impl Frames {
    pub fn new(scene: &Scene) -> Result<Frames, SimError> {
        let renderer = MjRenderer::builder()
            .width(WIDTH)
            .height(HEIGHT)
            .camera(MjvCamera::new_fixed(scene.ids.camera))
            .png_compression(mujoco_rs::renderer::png::Compression::Fast)
            .build(&scene.model)
            .map_err(|e| sim_err(format!("cannot start the offscreen renderer (EGL): {e}")))?;
        Ok(Frames { renderer })
    }

    /// Renders the env's current state and writes it to `path` (PNG).
    pub fn write(&mut self, env: &mut CalvinEnv, path: &Path) -> Result<(), SimError> {
        self.renderer
            .sync_data(env.data_mut())
            .map_err(|e| sim_err(format!("rendering failed: {e}")))?;
        self.renderer
            .render()
            .map_err(|e| sim_err(format!("rendering failed: {e}")))?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "frame.png".into());
        let tmp = path.with_file_name(format!(".{name}.tmp"));
        self.renderer
            .save_rgb(&tmp)
            .map_err(|e| sim_err(format!("cannot write frame `{}`: {e}", tmp.display())))?;
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            sim_err(format!("cannot write frame `{}`: {e}", path.display()))
        })
    }
}
