//! Demonstration datasets of ur5e-pour: the episode records, their JSON
//! format, the per-behaviour tally and (with `mujoco`) `collect` and
//! `bench`.
//!
//! Format: calvin-ur5e's play format (docs/calvin.md, "Dataset format")
//! with `"format": "hint2-pour-episode"` and `"env": "ur5e-pour"`; a
//! segment's `label` is the label the behaviour ends with, `null` for
//! `pour_both` and `place_back`. The summary is `"hint2-pour-dataset"`.
//! Files are written atomically (calvin's writer), numbers at float32
//! precision, `states.len() == actions.len() + 1 == label_sets.len()`.

use std::path::PathBuf;

use serde::Serialize;

use super::labels::{DT, LABELS, STATE_DIM};
use super::tasks::Behaviour;
use crate::sim::calvin::dataset::tally_table;
#[cfg(feature = "mujoco")]
use crate::sim::calvin::dataset::{ensure_dir, episode_path, write_atomic};

pub const EPISODE_FORMAT: &str = "hint2-pour-episode";
pub const SUMMARY_FORMAT: &str = "hint2-pour-dataset";
pub const FORMAT_VERSION: u32 = 1;

/// A behaviour as it ran in an episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    pub behaviour: Behaviour,
    pub start: usize,
    pub end: usize,
    pub success: bool,
}

/// A recorded episode.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Episode {
    pub states: Vec<[f64; STATE_DIM]>,
    pub actions: Vec<[f64; 7]>,
    pub labels: Vec<u64>,
    pub segments: Vec<Segment>,
}

/// Attempts and successes per behaviour (indexed by `Behaviour as usize`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tally {
    pub attempts: [usize; 5],
    pub successes: [usize; 5],
}

impl Tally {
    pub fn add(&mut self, seg: &Segment) {
        let i = seg.behaviour as usize;
        self.attempts[i] += 1;
        self.successes[i] += usize::from(seg.success);
    }

    /// The table `hint2 collect` prints.
    pub fn table(&self) -> String {
        let rows: Vec<(&str, usize, usize)> = Behaviour::ALL
            .into_iter()
            .map(|b| {
                (
                    b.name(),
                    self.attempts[b as usize],
                    self.successes[b as usize],
                )
            })
            .collect();
        tally_table(&rows)
    }
}

#[derive(Serialize)]
struct SegmentJson<'a> {
    behaviour: &'a str,
    label: Option<&'a str>,
    start: usize,
    end: usize,
    success: bool,
}

#[derive(Serialize)]
struct EpisodeJson<'a> {
    format: &'a str,
    version: u32,
    env: &'a str,
    episode: usize,
    seed: u64,
    dt: f64,
    state_dim: usize,
    action_dim: usize,
    labels: &'a [&'a str],
    states: Vec<Vec<f32>>,
    actions: Vec<Vec<f32>>,
    label_sets: &'a [u64],
    segments: Vec<SegmentJson<'a>>,
}

fn rows_f32<const N: usize>(rows: &[[f64; N]]) -> Vec<Vec<f32>> {
    rows.iter()
        .map(|r| r.iter().map(|&x| x as f32).collect())
        .collect()
}

/// The JSON text of an episode file.
pub fn episode_json(ep: &Episode, episode: usize, seed: u64) -> String {
    let j = EpisodeJson {
        format: EPISODE_FORMAT,
        version: FORMAT_VERSION,
        env: super::ID,
        episode,
        seed,
        dt: DT,
        state_dim: STATE_DIM,
        action_dim: 7,
        labels: &LABELS,
        states: rows_f32(&ep.states),
        actions: rows_f32(&ep.actions),
        label_sets: &ep.labels,
        segments: ep
            .segments
            .iter()
            .map(|s| SegmentJson {
                behaviour: s.behaviour.name(),
                label: s.behaviour.label().map(|l| l.name()),
                start: s.start,
                end: s.end,
                success: s.success,
            })
            .collect(),
    };
    // Plain vectors, strings and numbers serialize without failing.
    serde_json::to_string(&j).unwrap_or_default()
}

/// The JSON text of `summary.json`.
pub fn summary_json(tally: &Tally, cfg: &CollectConfig, steps: usize) -> String {
    let mut per = serde_json::Map::new();
    for b in Behaviour::ALL {
        let i = b as usize;
        let (a, s) = (tally.attempts[i], tally.successes[i]);
        per.insert(
            b.name().into(),
            serde_json::json!({"attempts": a, "successes": s,
                "success_rate": (a > 0).then(|| s as f64 / a as f64)}),
        );
    }
    let (a, s): (usize, usize) = (tally.attempts.iter().sum(), tally.successes.iter().sum());
    let v = serde_json::json!({
        "format": SUMMARY_FORMAT,
        "version": FORMAT_VERSION,
        "env": super::ID,
        "episodes": cfg.episodes,
        "seed": cfg.seed,
        "behaviours_per_episode": cfg.behaviours_per_episode,
        "control_steps": steps,
        "dt": DT,
        "state_dim": STATE_DIM,
        "action_dim": 7,
        "labels": LABELS,
        "behaviours": per,
        "all": {"attempts": a, "successes": s,
                "success_rate": (a > 0).then(|| s as f64 / a as f64)},
    });
    let mut text = serde_json::to_string_pretty(&v).unwrap_or_default();
    text.push('\n');
    text
}

/// What `hint2 collect --env ur5e-pour` does.
#[derive(Clone, Debug)]
pub struct CollectConfig {
    pub episodes: usize,
    pub out: PathBuf,
    pub seed: u64,
    /// Behaviours per episode: 3 is one demonstration (grab, pour, place
    /// back; a second pour sometimes makes it 4).
    pub behaviours_per_episode: usize,
    pub noise: f64,
    /// DART noise on the executed actions ([`super::expert::Style::dart`]).
    pub dart: f64,
}

/// What `collect` measured.
#[derive(Clone, Debug)]
pub struct CollectReport {
    pub tally: Tally,
    pub steps: usize,
    pub seconds: f64,
}

/// Runs the expert for `cfg.episodes` episodes (episode k from seed
/// `cfg.seed + k`) and writes the dataset and `summary.json`.
#[cfg(feature = "mujoco")]
pub fn collect(
    scene: &super::scene::PourScene,
    cfg: &CollectConfig,
    mut progress: impl FnMut(usize, &Tally),
) -> Result<CollectReport, String> {
    use super::env::{PourEnv, Rng};
    use super::expert::{Style, play_episode};
    ensure_dir(&cfg.out, "output folder")?;
    let mut env = PourEnv::new(scene).map_err(|e| e.to_string())?;
    let style = Style {
        noise: cfg.noise,
        dart: cfg.dart,
        ..Style::default()
    };
    let mut tally = Tally::default();
    let mut steps = 0;
    let t0 = std::time::Instant::now();
    for k in 0..cfg.episodes {
        let seed = cfg.seed.wrapping_add(k as u64);
        let mut rng = Rng::new(seed);
        let ep = play_episode(
            &mut env,
            &mut rng,
            cfg.behaviours_per_episode,
            style,
            &mut tally,
        )
        .map_err(|e| format!("episode {k}: {e}"))?;
        steps += ep.actions.len();
        write_atomic(&episode_path(&cfg.out, k), &episode_json(&ep, k, seed))?;
        progress(k, &tally);
    }
    let seconds = t0.elapsed().as_secs_f64();
    write_atomic(
        &cfg.out.join("summary.json"),
        &summary_json(&tally, cfg, steps),
    )?;
    Ok(CollectReport {
        tally,
        steps,
        seconds,
    })
}

/// Runs demonstrations until `steps` control steps have run (resets, the
/// expert and the labeler included); (steps, seconds, behaviours).
#[cfg(feature = "mujoco")]
pub fn bench(
    scene: &super::scene::PourScene,
    steps: usize,
    seed: u64,
) -> Result<(usize, f64, usize), String> {
    use super::env::{PourEnv, Rng};
    use super::expert::{Style, play_episode};
    let mut env = PourEnv::new(scene).map_err(|e| e.to_string())?;
    let mut tally = Tally::default();
    let (mut done, mut k) = (0, 0);
    let t0 = std::time::Instant::now();
    while done < steps {
        let mut rng = Rng::new(seed.wrapping_add(k));
        let ep = play_episode(&mut env, &mut rng, 3, Style::default(), &mut tally)
            .map_err(|e| e.to_string())?;
        done += ep.actions.len();
        k += 1;
    }
    Ok((
        done,
        t0.elapsed().as_secs_f64(),
        tally.attempts.iter().sum(),
    ))
}
