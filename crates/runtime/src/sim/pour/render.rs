//! Frames of ur5e-pour rollouts, replayed from their seed and actions with
//! calvin-ur5e's renderer (the scene's fixed camera `front`).

use super::plant::PourPlant;
use super::scene::PourScene;
use crate::plot::Canvas;
use crate::sim::calvin::render::Frames;
use crate::sim::calvin::scene::{SimError, sim_err};

/// A renderer of the scene's camera.
pub fn frames(scene: &PourScene) -> Result<Frames, SimError> {
    Frames::for_model(&scene.model, scene.ids.camera)
}

/// Resets episode `seed` as rollouts do, applies `actions` and captures
/// every `every` steps and the last; the replay must end in `last_state`.
pub fn replay(
    frames: &mut Frames,
    scene: &PourScene,
    seed: u64,
    actions: &[Vec<f64>],
    last_state: &[f64],
    every: usize,
) -> Result<Vec<(usize, Canvas)>, SimError> {
    let mut plant = PourPlant::reset(scene, &mut crate::sim::reset_rng(seed))?;
    let every = every.max(1);
    let mut out = vec![(0, frames.capture_data(plant.env.data_mut())?)];
    for (t, a) in actions.iter().enumerate() {
        plant.env.step(a)?;
        let step = t + 1;
        if step % every == 0 || step == actions.len() {
            out.push((step, frames.capture_data(plant.env.data_mut())?));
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
