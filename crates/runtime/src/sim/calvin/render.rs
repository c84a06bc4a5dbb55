//! Offscreen frames of calvin-ur5e from the scene's fixed camera `front`
//! (EGL; on a machine without a GPU Mesa's llvmpipe renders), written as PNG.
//!
//! Invariants: frames are written by `fsutil::write_atomic` (never a
//! partial file); a missing EGL/GL stack is an error from
//! [`Frames::new`], never a panic.

use std::path::Path;
use std::sync::Arc;

use mujoco_rs::prelude::*;
use mujoco_rs::renderer::MjRenderer;

use super::env::CalvinEnv;
use super::scene::{Scene, SimError, sim_err};
use crate::plot::Canvas;

/// Frame size in pixels (the scene's offscreen buffer is this size).
pub const WIDTH: u32 = 640;
pub const HEIGHT: u32 = 480;

/// A renderer bound to the scene's fixed camera.
pub struct Frames {
    renderer: MjRenderer,
}

impl Frames {
    pub fn new(scene: &Scene) -> Result<Frames, SimError> {
        Frames::for_model(&scene.model, scene.ids.camera)
    }

    /// A renderer of any scene's `model` from its fixed camera `camera`.
    pub fn for_model(model: &Arc<MjModel>, camera: usize) -> Result<Frames, SimError> {
        let renderer = MjRenderer::builder()
            .width(WIDTH)
            .height(HEIGHT)
            .camera(MjvCamera::new_fixed(camera))
            .build(model)
            .map_err(|e| sim_err(format!("cannot start the offscreen renderer (EGL): {e}")))?;
        Ok(Frames { renderer })
    }

    /// Renders the env's current state and writes it to `path` (PNG,
    /// through the project's one atomic writer).
    pub fn write(&mut self, env: &mut CalvinEnv, path: &Path) -> Result<(), SimError> {
        self.capture(env)?
            .write_png(path)
            .map_err(|e| sim_err(format!("cannot write frame `{}`: {e}", path.display())))
    }

    /// Renders the env's current state into a canvas.
    pub fn capture(&mut self, env: &mut CalvinEnv) -> Result<Canvas, SimError> {
        self.capture_data(env.data_mut())
    }

    /// Renders a simulation's current state into a canvas.
    pub fn capture_data(&mut self, data: &mut MjData<Arc<MjModel>>) -> Result<Canvas, SimError> {
        self.renderer
            .sync_data(data)
            .map_err(|e| sim_err(format!("rendering failed: {e}")))?;
        self.renderer
            .render()
            .map_err(|e| sim_err(format!("rendering failed: {e}")))?;
        let rgb = self
            .renderer
            .rgb_flat()
            .ok_or_else(|| sim_err("the renderer has no RGB buffer"))?;
        let (w, h) = (WIDTH as usize, HEIGHT as usize);
        if rgb.len() != w * h * 3 {
            return Err(sim_err(format!(
                "the renderer returned {} bytes for a {w}×{h} frame",
                rgb.len()
            )));
        }
        let mut c = Canvas::new(w, h, [0, 0, 0]);
        for (p, q) in c.px.iter_mut().zip(rgb.chunks_exact(3)) {
            *p = [q[0], q[1], q[2]];
        }
        Ok(c)
    }
}

/// Frames of a rollout, replayed: resets the env as episode `seed` starts
/// ([`crate::sim::reset_rng`], with the same `feasible` start conditions),
/// applies `actions`, and captures the state every `every` steps and at the
/// end. The replay must end in `last_state` (the simulation is
/// deterministic), or it is an error.
pub fn replay(
    frames: &mut Frames,
    scene: &Scene,
    seed: u64,
    feasible: &[super::plant::StartCondition],
    actions: &[Vec<f64>],
    last_state: &[f64],
    every: usize,
) -> Result<Vec<(usize, Canvas)>, SimError> {
    let mut plant = super::plant::CalvinPlant::reset_feasible(
        scene,
        &mut crate::sim::reset_rng(seed),
        feasible,
    )?;
    let every = every.max(1);
    let mut out = vec![(0, frames.capture(&mut plant.env)?)];
    for (t, a) in actions.iter().enumerate() {
        plant.env.step(a)?;
        let step = t + 1;
        if step % every == 0 || step == actions.len() {
            out.push((step, frames.capture(&mut plant.env)?));
        }
    }
    let now = plant.env.state();
    if now
        .iter()
        .zip(last_state)
        .any(|(a, b)| (a - b).abs() > 1e-6)
    {
        return Err(sim_err(
            "the replay for rendering diverged from the recorded rollout",
        ));
    }
    Ok(out)
}

/// Canvases one above the other, `gap` white pixels apart (as wide as the
/// widest); `None` for none.
pub fn stack(rows: &[Canvas], gap: usize) -> Option<Canvas> {
    let w = rows.iter().map(|c| c.w).max()?;
    let h = rows.iter().map(|c| c.h).sum::<usize>() + gap * (rows.len() - 1);
    let mut out = Canvas::new(w, h, [255, 255, 255]);
    let mut y0 = 0;
    for c in rows {
        for y in 0..c.h {
            out.px[(y0 + y) * w..(y0 + y) * w + c.w].copy_from_slice(&c.px[y * c.w..(y + 1) * c.w]);
        }
        y0 += c.h + gap;
    }
    Some(out)
}

/// A film strip: `count` frames evenly spaced over `frames` (first and
/// last included), each scaled down by `shrink`, side by side.
pub fn strip(frames: &[(usize, Canvas)], count: usize, shrink: usize) -> Option<Canvas> {
    let first = &frames.first()?.1;
    let shrink = shrink.max(1);
    let (w, h) = (first.w / shrink, first.h / shrink);
    let count = count.clamp(1, frames.len());
    let picks: Vec<usize> = if count == 1 {
        vec![frames.len() - 1]
    } else {
        (0..count)
            .map(|i| i * (frames.len() - 1) / (count - 1))
            .collect()
    };
    let gap = 4;
    let mut out = Canvas::new(count * w + (count - 1) * gap, h, [255, 255, 255]);
    for (slot, &k) in picks.iter().enumerate() {
        let src = &frames[k].1;
        for y in 0..h {
            for x in 0..w {
                // Box filter over the shrink × shrink block.
                let mut acc = [0u32; 3];
                for dy in 0..shrink {
                    for dx in 0..shrink {
                        let p = src.px[(y * shrink + dy) * src.w + x * shrink + dx];
                        for c in 0..3 {
                            acc[c] += u32::from(p[c]);
                        }
                    }
                }
                let n = (shrink * shrink) as u32;
                out.px[y * out.w + slot * (w + gap) + x] =
                    [(acc[0] / n) as u8, (acc[1] / n) as u8, (acc[2] / n) as u8];
            }
        }
    }
    Some(out)
}
