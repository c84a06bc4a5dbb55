//! Play datasets of calvin-ur5e: the episode records, their JSON format, the
//! atomic writer, the per-behaviour summary, and (with the `mujoco` feature)
//! `collect`, which runs the scripted expert and writes a dataset.
//!
//! Format (docs/calvin.md, "Dataset format"): a folder with one
//! `episode_NNNNN.json` per episode and a `summary.json`. An episode file is
//! `{"format": "hint2-calvin-episode", "version": 1, "episode", "seed",
//! "dt", "state_dim", "action_dim", "labels", "states", "actions",
//! "label_sets", "feasible_at_reset", "segments"}` where `states` has T+1 rows of `state_dim`
//! numbers, `actions` T rows of 7, `label_sets` T+1 integers (bit i set when
//! `labels[i]` holds at that state) and `segments` the behaviours with their
//! state index range `[start, end]` and success.
//!
//! Invariants: every file is written atomically (a temporary file in the same
//! folder, then a rename), so a reader never sees a partial file; numbers are
//! stored at float32 precision; `states.len() == actions.len() + 1 ==
//! label_sets.len()`.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::labels::{DT, LABELS, STATE_DIM};
use super::tasks::Behaviour;

pub const EPISODE_FORMAT: &str = "hint2-calvin-episode";
pub const SUMMARY_FORMAT: &str = "hint2-calvin-dataset";
pub const FORMAT_VERSION: u32 = 1;

/// A behaviour as it ran in an episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    pub behaviour: Behaviour,
    /// Index of the state the behaviour started from.
    pub start: usize,
    /// Index of the state it ended at (`end - start` actions).
    pub end: usize,
    pub success: bool,
}

/// A recorded episode: `states.len() == actions.len() + 1 == labels.len()`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Episode {
    pub states: Vec<[f64; STATE_DIM]>,
    pub actions: Vec<[f64; 7]>,
    /// The held label set at each state (bit i = `LABELS[i]`).
    pub labels: Vec<u64>,
    pub segments: Vec<Segment>,
}

/// Per-behaviour attempt and success counts (indexed by `Behaviour as usize`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tally {
    pub attempts: [usize; 8],
    pub successes: [usize; 8],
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

/// The per-behaviour success table of `hint2 collect` (every env's): one
/// row of (behaviour, attempts, successes) each, then the total.
pub fn tally_table(rows: &[(&str, usize, usize)]) -> String {
    let mut out = format!(
        "{:<14} {:>8} {:>9} {:>8}\n",
        "behaviour", "attempts", "successes", "rate"
    );
    let (mut a, mut s) = (0, 0);
    for &(name, attempts, successes) in rows {
        out.push_str(&format!(
            "{:<14} {:>8} {:>9} {:>8}\n",
            name,
            attempts,
            successes,
            rate(successes, attempts)
        ));
        a += attempts;
        s += successes;
    }
    out.push_str(&format!("{:<14} {a:>8} {s:>9} {:>8}\n", "all", rate(s, a)));
    out
}

fn rate(s: usize, a: usize) -> String {
    if a == 0 {
        "-".into()
    } else {
        format!("{:.1}%", 100.0 * s as f64 / a as f64)
    }
}

#[derive(Serialize)]
struct SegmentJson<'a> {
    behaviour: &'a str,
    label: &'a str,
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
    /// The behaviours feasible from the reset state (`Behaviour::feasible`
    /// on `states[0]`): what a policy could do first from this reset.
    feasible_at_reset: Vec<&'a str>,
    segments: Vec<SegmentJson<'a>>,
}

/// The JSON text of an episode file.
pub fn episode_json(ep: &Episode, episode: usize, seed: u64) -> String {
    let j = EpisodeJson {
        format: EPISODE_FORMAT,
        version: FORMAT_VERSION,
        env: "calvin-ur5e",
        episode,
        seed,
        dt: DT,
        state_dim: STATE_DIM,
        action_dim: 7,
        labels: &LABELS,
        states: ep
            .states
            .iter()
            .map(|s| s.iter().map(|&x| x as f32).collect())
            .collect(),
        actions: ep
            .actions
            .iter()
            .map(|a| a.iter().map(|&x| x as f32).collect())
            .collect(),
        label_sets: &ep.labels,
        feasible_at_reset: ep
            .states
            .first()
            .map(|s0| {
                Behaviour::ALL
                    .into_iter()
                    .filter(|b| b.feasible(s0))
                    .map(|b| b.name())
                    .collect()
            })
            .unwrap_or_default(),
        segments: ep
            .segments
            .iter()
            .map(|s| SegmentJson {
                behaviour: s.behaviour.name(),
                label: s.behaviour.label().name(),
                start: s.start,
                end: s.end,
                success: s.success,
            })
            .collect(),
    };
    // Serializing plain vectors, strings and numbers cannot fail.
    serde_json::to_string(&j).unwrap_or_default()
}

#[derive(Serialize)]
struct BehaviourJson {
    attempts: usize,
    successes: usize,
    success_rate: Option<f64>,
}

/// The JSON text of `summary.json`.
pub fn summary_json(
    tally: &Tally,
    episodes: usize,
    seed: u64,
    behaviours_per_episode: usize,
    steps: usize,
) -> String {
    let mut per = serde_json::Map::new();
    for b in Behaviour::ALL {
        let i = b as usize;
        let (a, s) = (tally.attempts[i], tally.successes[i]);
        let j = BehaviourJson {
            attempts: a,
            successes: s,
            success_rate: (a > 0).then(|| s as f64 / a as f64),
        };
        per.insert(
            b.name().into(),
            serde_json::to_value(j).unwrap_or(serde_json::Value::Null),
        );
    }
    let (a, s): (usize, usize) = (tally.attempts.iter().sum(), tally.successes.iter().sum());
    let v = serde_json::json!({
        "format": SUMMARY_FORMAT,
        "version": FORMAT_VERSION,
        "env": "calvin-ur5e",
        "episodes": episodes,
        "seed": seed,
        "behaviours_per_episode": behaviours_per_episode,
        "control_steps": steps,
        "dt": DT,
        "state_dim": STATE_DIM,
        "action_dim": 7,
        "labels": LABELS,
        "behaviours": per,
        "all": {"attempts": a, "successes": s,
                "success_rate": if a > 0 { Some(s as f64 / a as f64) } else { None }},
    });
    let mut text = serde_json::to_string_pretty(&v).unwrap_or_default();
    text.push('\n');
    text
}

/// Writes `text` to `path` with [`hint2_contract::fsutil::write_atomic`].
pub fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    hint2_contract::fsutil::write_atomic(path, text.as_bytes())
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// Creates `dir` (and parents) if needed; an existing non-folder is an error.
pub fn ensure_dir(dir: &Path, what: &str) -> Result<(), String> {
    if dir.exists() && !dir.is_dir() {
        return Err(format!(
            "{what} `{}` exists and is not a folder",
            dir.display()
        ));
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("cannot create {what} `{}`: {e}", dir.display()))
}

/// The file of episode `k` in a dataset folder.
pub fn episode_path(dir: &Path, k: usize) -> PathBuf {
    dir.join(format!("episode_{k:05}.json"))
}

/// What `hint2 collect` does.
#[derive(Clone, Debug)]
pub struct CollectConfig {
    pub episodes: usize,
    pub out: PathBuf,
    pub seed: u64,
    pub behaviours_per_episode: usize,
    /// Write frames under this folder (`episode_NNNNN/frame_NNNNNN.png`).
    pub render: Option<PathBuf>,
    /// Render every k-th state.
    pub render_every: usize,
    /// Action noise of the expert in transit (standard deviation).
    pub noise: f64,
}

/// What `collect` measured.
#[derive(Clone, Debug)]
pub struct CollectReport {
    pub tally: Tally,
    pub steps: usize,
    pub seconds: f64,
}

/// Runs the expert for `cfg.episodes` play episodes and writes the dataset
/// and `summary.json`. Episode `k` uses the seed `cfg.seed + k`, so any
/// episode can be regenerated alone.
#[cfg(feature = "mujoco")]
pub fn collect(
    scene: &super::scene::Scene,
    cfg: &CollectConfig,
    mut progress: impl FnMut(usize, &Tally),
) -> Result<CollectReport, String> {
    use super::env::{CalvinEnv, Rng};
    use super::expert::{Style, play_episode};

    ensure_dir(&cfg.out, "output folder")?;
    if let Some(r) = &cfg.render {
        ensure_dir(r, "render folder")?;
    }
    #[cfg(feature = "render")]
    let mut frames = match &cfg.render {
        Some(_) => Some(super::render::Frames::new(scene).map_err(|e| e.to_string())?),
        None => None,
    };
    #[cfg(not(feature = "render"))]
    if cfg.render.is_some() {
        return Err(crate::sim::NO_RENDER.into());
    }
    let mut env = CalvinEnv::new(scene).map_err(|e| e.to_string())?;
    let style = Style {
        noise: cfg.noise,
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
        #[cfg(feature = "render")]
        if let (Some(fr), Some(dir)) = (frames.as_mut(), &cfg.render) {
            render_episode(
                fr,
                &mut env,
                &ep,
                seed,
                &dir.join(format!("episode_{k:05}")),
                cfg.render_every,
            )?;
        }
        progress(k, &tally);
    }
    let seconds = t0.elapsed().as_secs_f64();
    write_atomic(
        &cfg.out.join("summary.json"),
        &summary_json(
            &tally,
            cfg.episodes,
            cfg.seed,
            cfg.behaviours_per_episode,
            steps,
        ),
    )?;
    Ok(CollectReport {
        tally,
        steps,
        seconds,
    })
}

/// Replays an episode's actions from its seed and writes every `every`-th
/// state as a PNG (the replay is deterministic, so the frames are the
/// recorded states; a mismatch is reported as an error).
#[cfg(feature = "render")]
fn render_episode(
    frames: &mut super::render::Frames,
    env: &mut super::env::CalvinEnv,
    ep: &Episode,
    seed: u64,
    dir: &Path,
    every: usize,
) -> Result<(), String> {
    use super::env::Rng;
    use super::expert::random_reachable_init;
    ensure_dir(dir, "render folder")?;
    let mut rng = Rng::new(seed);
    random_reachable_init(env, &mut rng).map_err(|e| e.to_string())?;
    let every = every.max(1);
    for (t, a) in std::iter::once(None)
        .chain(ep.actions.iter().map(Some))
        .enumerate()
    {
        if let Some(a) = a {
            env.step(a).map_err(|e| e.to_string())?;
        }
        if t % every == 0 {
            frames
                .write(env, &dir.join(format!("frame_{t:06}.png")))
                .map_err(|e| e.to_string())?;
        }
    }
    let last = ep.states.last().copied().unwrap_or([0.0; STATE_DIM]);
    let now = env.state();
    if (0..STATE_DIM).any(|i| (now[i] - last[i]).abs() > 1e-6) {
        return Err("the replay for rendering diverged from the recorded episode".into());
    }
    Ok(())
}

/// What [`bench()`] measured.
#[derive(Clone, Debug)]
pub struct BenchReport {
    pub steps: usize,
    pub seconds: f64,
    pub behaviours: usize,
}

/// Runs play episodes with the expert until `steps` control steps have run;
/// the time includes resets, the expert and the labeler.
#[cfg(feature = "mujoco")]
pub fn bench(scene: &super::scene::Scene, steps: usize, seed: u64) -> Result<BenchReport, String> {
    use super::env::{CalvinEnv, Rng};
    use super::expert::{Style, play_episode};
    let mut env = CalvinEnv::new(scene).map_err(|e| e.to_string())?;
    let mut tally = Tally::default();
    let mut done = 0;
    let mut k = 0;
    let t0 = std::time::Instant::now();
    while done < steps {
        let mut rng = Rng::new(seed.wrapping_add(k));
        let ep = play_episode(&mut env, &mut rng, 4, Style::default(), &mut tally)
            .map_err(|e| e.to_string())?;
        done += ep.actions.len();
        k += 1;
    }
    Ok(BenchReport {
        steps: done,
        seconds: t0.elapsed().as_secs_f64(),
        behaviours: tally.attempts.iter().sum(),
    })
}

/// The DynaGuide baseline's goal states from demonstrations: for each of the
/// eight behaviours, the final states of `per_behaviour` successful expert
/// demonstrations, each from a play reset (seeded from `seed`, redrawn until
/// the behaviour is feasible) with the play data's style. Deterministic in
/// `seed`.
#[cfg(feature = "mujoco")]
pub fn goal_states(
    scene: &super::scene::Scene,
    per_behaviour: usize,
    seed: u64,
    source: &str,
) -> Result<crate::runtime::goal::GoalFile, String> {
    use super::env::{CalvinEnv, Rng};
    use super::expert::{Recorder, Style, random_reachable_init};
    use super::tasks::Behaviour;
    use crate::runtime::goal::{FORMAT, GoalEntry, GoalFile, VERSION};

    let mut env = CalvinEnv::new(scene).map_err(|e| e.to_string())?;
    let mut behaviours = std::collections::BTreeMap::new();
    for (bi, b) in Behaviour::ALL.into_iter().enumerate() {
        let mut rng = Rng::new(seed.wrapping_add(bi as u64)).fork(7);
        let mut states = Vec::with_capacity(per_behaviour);
        let mut tries = 0;
        while states.len() < per_behaviour {
            tries += 1;
            if tries > 50 * per_behaviour.max(1) {
                return Err(format!(
                    "{}: only {} successful demonstrations in {} tries",
                    b.name(),
                    states.len(),
                    tries - 1
                ));
            }
            random_reachable_init(&mut env, &mut rng).map_err(|e| e.to_string())?;
            if !b.feasible(&env.state()) {
                continue;
            }
            let mut rec = Recorder::new(&env);
            let seg = rec
                .run(&mut env, b, Style::default(), &mut rng)
                .map_err(|e| e.to_string())?;
            if seg.success {
                states.push(env.state().iter().map(|&x| f64::from(x as f32)).collect());
            }
        }
        behaviours.insert(
            b.name().to_string(),
            GoalEntry {
                label: b.label().name().to_string(),
                states,
            },
        );
    }
    Ok(GoalFile {
        format: FORMAT.into(),
        version: VERSION,
        env: super::ID.into(),
        source: source.into(),
        behaviours,
    })
}
