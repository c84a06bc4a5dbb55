//! The runtime's commands: `train` (bundle from demonstrations), `run`
//! (guided rollouts, and the episode loop `eval` uses) and `bench-guide`
//! (time per guided decision). Models run on ONNX Runtime
//! (`--threads`, `--provider`), gradients on hint2's engine.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Failure, outln};
use crate::artifact::Artifact;
use crate::bundle::{Bundle, Role};
use crate::engine::Forward;
use crate::engine::{Provider, SessionOptions};
use crate::rng::Rng;
use crate::runtime::episode::{self, Episode, Outcome};
use crate::runtime::{ControlOptions, Controller, Guide, Mode, Timings};
use crate::sim::{World, toy};
use crate::train;

/// `hint2 train --env ENV --out DIR`.
pub(crate) fn train(
    env: &str,
    out: &Path,
    seed: u64,
    tiny: bool,
    policy_steps: Option<usize>,
    world_steps: Option<usize>,
    lr: Option<f64>,
) -> Result<(), Failure> {
    if env != crate::sim::toy::ID {
        return Err(Failure::usage(format!(
            "unknown env `{env}` for training (available: {})",
            crate::sim::toy::ID
        )));
    }
    let mut cfg = if tiny {
        train::Config::tiny()
    } else {
        train::Config::toy_squares()
    };
    cfg.seed = seed;
    if let Some(n) = policy_steps {
        cfg.policy_steps = n;
    }
    if let Some(n) = world_steps {
        cfg.hi_steps = n;
        cfg.lo_steps = n;
    }
    if let Some(x) = lr {
        if !(x > 0.0 && x < 1.0) {
            return Err(Failure::usage(format!(
                "--lr {x}: expected a rate in (0, 1)"
            )));
        }
        cfg.lr = x;
    }
    let summary =
        train::toy_squares(&cfg, out, &mut |line| eprintln!("{line}")).map_err(Failure::usage)?;
    eprintln!(
        "wrote the bundle to {} in {:.0} s ({})",
        out.display(),
        summary.seconds,
        summary.final_loss
    );
    Ok(())
}

/// `hint2 run` arguments.
#[derive(clap::Args, Clone, Debug)]
pub struct RunArgs {
    /// The guidance artifact (from `hint2c compile`).
    #[arg(long)]
    pub artifact: PathBuf,
    /// The model bundle folder.
    #[arg(long)]
    pub bundle: PathBuf,
    #[arg(long, default_value_t = 10, value_parser = crate::cli::count(1, 1_000_000))]
    pub episodes: usize,
    /// Seed of episode 0 (episode k uses seed + k: the same starts for every guide).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// hint2, none (the base policy), stl-gpc (rank K samples by STL
    /// robustness), itps (steer toward a point) or dynaguide (steer toward
    /// goal states); itps and dynaguide need --goal (docs/baselines.md).
    #[arg(long, value_enum, default_value_t = Guide::Hint2)]
    pub guide: Guide,
    /// itps / dynaguide: the behaviour to steer toward (calvin-ur5e: one of
    /// its eight behaviours; toy-squares: a square's label).
    #[arg(long)]
    pub goal: Option<String>,
    /// dynaguide: the goals file with the behaviour's goal states
    /// (calvin-ur5e: specs/calvin/goals.json, from `hint2 goals`).
    #[arg(long)]
    pub goals: Option<PathBuf>,
    /// itps / dynaguide: the largest change of a normalized action in one
    /// goal step on x̂₀ per denoising step.
    #[arg(long, default_value_t = crate::runtime::DEFAULT_GOAL_STEP, allow_negative_numbers = true)]
    pub goal_step: f64,
    /// hint2's use of the score: select (best of K) or gradient (Eq. 3).
    #[arg(long, value_enum, default_value_t = Mode::Select)]
    pub mode: Mode,
    /// Candidate chunks per decision (K).
    #[arg(long, default_value_t = crate::runtime::DEFAULT_CANDIDATES, value_parser = crate::cli::count(1, 4096))]
    pub candidates: usize,
    /// ddim or ddpm (default: the bundle's `scheduler.inference`).
    #[arg(long, value_enum)]
    pub sampler: Option<crate::diffusion::Method>,
    /// Denoising steps for DDIM (default: the bundle's; DDPM visits all 100).
    #[arg(long, value_parser = crate::cli::count(1, 10_000))]
    pub denoise_steps: Option<usize>,
    /// Post-denoising safety gradient steps on the executed actions (0: none).
    #[arg(long, default_value_t = crate::runtime::DEFAULT_SAFETY_STEPS, value_parser = crate::cli::count(0, 1000))]
    pub safety_steps: usize,
    /// No safety guidance inside denoising (only the post-denoising steps).
    #[arg(long)]
    pub no_denoise_safety: bool,
    /// The safety margin ε: a chunk is pushed while its predicted robustness
    /// is below it (in the units of the spec's predicates: metres, degrees).
    #[arg(long, default_value_t = crate::runtime::DEFAULT_EPSILON, allow_negative_numbers = true)]
    pub epsilon: f64,
    /// Step limit of an episode (undecided beyond it); default 100 per
    /// unit of automaton distance (twice for recurrence specs).
    #[arg(long, value_parser = crate::cli::count(1, 100_000_000))]
    pub max_steps: Option<usize>,
    /// Write the results as JSON.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Draw the map and the trajectories (PNG; toy-squares).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Frames of every episode (calvin-ur5e; a build with --features render):
    /// DIR/episode_SEED/frame_TTTTTT.png every --render-every steps and a
    /// film strip DIR/episode_SEED/strip.png.
    #[arg(long)]
    pub render: Option<PathBuf>,
    /// calvin-ur5e: reset only where a behaviour completing each of these
    /// labels can be done first (comma-separated, e.g. `drawer_open` for
    /// `F drawer_open`: the drawer starts closed); default: any play reset.
    #[arg(long, value_delimiter = ',')]
    pub feasible: Vec<String>,
    /// Steps between rendered frames.
    #[arg(long, default_value_t = 8, value_parser = crate::cli::count(1, 100_000))]
    pub render_every: usize,
    /// Only the summary line.
    #[arg(long, short)]
    pub quiet: bool,
    #[command(flatten)]
    pub engine: EngineArgs,
}

/// The results of a batch of episodes (what `--out` writes).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunResults {
    pub guide: String,
    pub mode: String,
    pub spec: String,
    pub artifact: String,
    pub bundle: String,
    pub env: String,
    pub seed: u64,
    pub candidates: usize,
    pub sampler: String,
    pub denoise_steps: usize,
    pub safety_steps: usize,
    pub denoise_safety: bool,
    pub epsilon: f64,
    pub max_steps: usize,
    /// `--feasible`: start conditions that held at every reset.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub feasible: Vec<String>,
    /// itps / dynaguide: the goal's behaviour.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<String>,
    #[serde(flatten)]
    pub outcomes: Tally,
    pub timings: Timings,
    pub per_episode: Vec<EpisodeRow>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EpisodeRow {
    pub seed: u64,
    pub outcome: Outcome,
    pub steps: usize,
    /// The label sets the episode went through, in order (repeats merged,
    /// the empty set left out), each as its labels joined by `&`.
    #[serde(default)]
    pub events: Vec<String>,
}

/// The outcomes of a batch of episodes: counts, the rate, its 95% Wilson
/// interval and the mean steps (what `run --out` and eval's rows report,
/// flattened into their JSON).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tally {
    pub episodes: usize,
    pub satisfied: usize,
    pub violated: usize,
    pub undecided: usize,
    pub rate: f64,
    /// Wilson score interval at 95%.
    pub ci95: [f64; 2],
    pub mean_steps: f64,
}

impl Tally {
    /// From each episode's outcome and steps.
    pub fn of(eps: impl Iterator<Item = (Outcome, usize)>) -> Tally {
        let (mut n, mut counts, mut steps) = (0, [0usize; 3], 0usize);
        for (o, s) in eps {
            n += 1;
            steps += s;
            counts[match o {
                Outcome::Satisfied => 0,
                Outcome::Violated => 1,
                Outcome::Undecided => 2,
            }] += 1;
        }
        let per = |x: f64| if n == 0 { 0.0 } else { x / n as f64 };
        Tally {
            episodes: n,
            satisfied: counts[0],
            violated: counts[1],
            undecided: counts[2],
            rate: per(counts[0] as f64),
            ci95: wilson(counts[0], n),
            mean_steps: per(steps as f64),
        }
    }
}

/// Wilson score interval for k successes of n at 95%.
pub fn wilson(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (n, p, z) = (n as f64, k as f64 / n as f64, 1.959_963_984_540_054f64);
    let d = 1.0 + z * z / n;
    let c = (p + z * z / (2.0 * n)) / d;
    let h = z * ((p * (1.0 - p) + z * z / (4.0 * n)) / n).sqrt() / d;
    [(c - h).max(0.0), (c + h).min(1.0)]
}

pub(crate) fn load_artifact(path: &Path) -> Result<Artifact, Failure> {
    let text = super::read_file(path, "artifact")?;
    Artifact::from_json(&text)
        .map_err(|e| Failure::usage(format!("artifact `{}`: {e}", path.display())))
}

pub(crate) fn load_bundle(dir: &Path, engine: EngineArgs) -> Result<Bundle, Failure> {
    Bundle::load_with(dir, engine.session())
        .map_err(|e| Failure::usage(format!("bundle `{}`: {e}", dir.display())))
}

/// A progress line on stderr: redrawn in place on a terminal, every tenth otherwise.
struct Progress {
    total: usize,
    tty: bool,
    quiet: bool,
}

impl Progress {
    fn show(&self, done: usize, satisfied: usize, label: &str) {
        if self.quiet {
            return;
        }
        let width = 30;
        let filled = (done * width).checked_div(self.total).unwrap_or(width);
        let line = format!(
            "{label} [{}{}] {done}/{} episodes, {satisfied} satisfied",
            "#".repeat(filled),
            " ".repeat(width - filled),
            self.total
        );
        if self.tty {
            eprint!("\r{line}");
            if done == self.total {
                eprintln!();
            }
        } else if done == self.total || (self.total >= 10 && done % (self.total / 10) == 0) {
            eprintln!("{line}");
        }
    }
}

/// How many episodes to run, from which seed, for how long.
pub(crate) struct Batch {
    pub episodes: usize,
    pub seed: u64,
    pub max_steps: usize,
    /// Start conditions of each reset (`--feasible`).
    pub feasible: Vec<String>,
    /// itps / dynaguide: the goal's behaviour and its goal states.
    pub goal: Option<NamedGoal>,
}

/// A goal's behaviour and its goal states (from a goals file; may be empty).
pub(crate) type NamedGoal = (String, Vec<Vec<f64>>);

/// Runs episodes of one artifact with one guide (shared by `run` and `eval`)
/// on the bundle's env.
pub(crate) fn run_episodes(
    world: &World,
    artifact: &Artifact,
    bundle: &Bundle,
    opts: &ControlOptions,
    batch: Batch,
    label: &str,
    quiet: bool,
) -> Result<(Vec<(u64, Episode)>, Timings), Failure> {
    if bundle.manifest.env_id != world.id() {
        return Err(Failure::usage(format!(
            "bundle `{}` is for env `{}`, not `{}`",
            bundle.dir.display(),
            bundle.manifest.env_id,
            world.id()
        )));
    }
    Controller::check_engines(bundle, artifact, opts)?;
    let Batch {
        episodes,
        seed,
        max_steps,
        feasible,
        goal,
    } = batch;
    let progress = Progress {
        total: episodes,
        tty: std::io::stderr().is_terminal(),
        quiet,
    };
    let mut out = Vec::with_capacity(episodes);
    let mut timings = Timings::default();
    let mut satisfied = 0;
    progress.show(0, 0, label);
    for i in 0..episodes {
        let ep_seed = seed.wrapping_add(i as u64);
        let setup = crate::sim::EpisodeSetup {
            seed: ep_seed,
            max_steps,
            feasible: &feasible,
            goal: goal.as_ref().map(|(b, s)| (b.as_str(), s.as_slice())),
        };
        let (ep, t) = world
            .run_episode(bundle, artifact, opts, &setup)
            .map_err(|e| Failure::usage(format!("episode seed {ep_seed}: {e}")))?;
        timings += t;
        satisfied += usize::from(ep.outcome == Outcome::Satisfied);
        out.push((ep_seed, ep));
        progress.show(i + 1, satisfied, label);
    }
    Ok((out, timings))
}

pub(crate) fn summarize(
    a: &RunArgs,
    artifact: &Artifact,
    bundle: &Bundle,
    eps: &[(u64, Episode)],
    timings: Timings,
) -> RunResults {
    let t = Tally::of(eps.iter().map(|(_, e)| (e.outcome, e.steps)));
    RunResults {
        guide: a.guide.name().to_string(),
        mode: a.mode.name().to_string(),
        spec: artifact.analysis.formula.clone(),
        artifact: a.artifact.display().to_string(),
        bundle: a.bundle.display().to_string(),
        env: bundle.manifest.env_id.clone(),
        seed: a.seed,
        candidates: a.candidates,
        sampler: a
            .sampler
            .unwrap_or(bundle.manifest.scheduler.inference)
            .name()
            .to_ascii_lowercase(),
        denoise_steps: match a.sampler.unwrap_or(bundle.manifest.scheduler.inference) {
            crate::diffusion::Method::Ddpm => bundle.manifest.scheduler.train_steps,
            _ => a
                .denoise_steps
                .unwrap_or(bundle.manifest.scheduler.inference_steps),
        },
        safety_steps: a.safety_steps,
        denoise_safety: !a.no_denoise_safety,
        epsilon: a.epsilon,
        max_steps: a.max_steps.unwrap_or(0),
        feasible: a.feasible.clone(),
        goal: a.goal.clone(),
        outcomes: t,
        timings,
        per_episode: eps
            .iter()
            .map(|(s, e)| EpisodeRow {
                seed: *s,
                outcome: e.outcome,
                steps: e.steps,
                events: e
                    .events()
                    .into_iter()
                    .map(|l| artifact.label_names(l).join("&"))
                    .collect(),
            })
            .collect(),
    }
}

pub(crate) fn options(a: &RunArgs, bundle: &Bundle) -> Result<ControlOptions, Failure> {
    let mut opts = ControlOptions::new(a.guide, bundle);
    opts.mode = a.mode;
    if a.candidates == 0 || a.candidates > 4096 {
        return Err(Failure::usage(format!(
            "--candidates {}: expected 1..=4096",
            a.candidates
        )));
    }
    opts.candidates = a.candidates;
    if a.safety_steps > 1000 {
        return Err(Failure::usage(format!(
            "--safety-steps {}: expected 0..=1000",
            a.safety_steps
        )));
    }
    opts.safety_steps = a.safety_steps;
    if let Some(m) = a.sampler {
        opts.method = m;
    }
    if let Some(n) = a.denoise_steps {
        let t = bundle.manifest.scheduler.train_steps;
        if n == 0 || n > t {
            return Err(Failure::usage(format!(
                "--denoise-steps {n}: expected 1..={t} (the training steps)"
            )));
        }
        opts.denoise_steps = n;
    }
    opts.denoise_safety = !a.no_denoise_safety;
    if !(a.epsilon >= 0.0 && a.epsilon.is_finite()) {
        return Err(Failure::usage(format!(
            "--epsilon {}: expected a margin ≥ 0",
            a.epsilon
        )));
    }
    opts.epsilon = a.epsilon;
    if !(a.goal_step > 0.0 && a.goal_step <= 2.0) {
        return Err(Failure::usage(format!(
            "--goal-step {}: expected a step in (0, 2]",
            a.goal_step
        )));
    }
    opts.goal_step = a.goal_step;
    if a.guide.needs_goal() && a.goal.is_none() {
        return Err(Failure::usage(format!(
            "--guide {} steers toward a goal: give --goal BEHAVIOUR",
            a.guide.name()
        )));
    }
    if !a.guide.needs_goal() && (a.goal.is_some() || a.goals.is_some()) {
        return Err(Failure::usage(format!(
            "--goal and --goals are for --guide itps or dynaguide, not {}",
            a.guide.name()
        )));
    }
    Ok(opts)
}

/// The goal of `--goal` for `world`: its name checked, and for dynaguide
/// the behaviour's states from the goals file (required where the env has
/// no goal states of its own).
pub(crate) fn load_goal(
    world: &World,
    guide: Guide,
    goal: Option<&str>,
    goals: Option<(&Path, &crate::runtime::goal::GoalFile)>,
) -> Result<Option<NamedGoal>, Failure> {
    let Some(name) = goal else {
        return Ok(None);
    };
    world.check_goal_name(name).map_err(Failure::usage)?;
    let states = match goals {
        Some((p, f)) => f
            .states(name)
            .map_err(|e| Failure::usage(format!("goals `{}`: {e}", p.display())))?
            .to_vec(),
        None if guide == Guide::Dynaguide && !world.has_built_in_goal_states() => {
            return Err(Failure::usage(format!(
                "--guide dynaguide on {} needs goal states: give --goals FILE (specs/calvin/goals.json)",
                world.id()
            )));
        }
        None => Vec::new(),
    };
    Ok(Some((name.to_string(), states)))
}

/// A goals file read and checked against the bundle's env and state size.
pub(crate) fn read_goals(
    path: &Path,
    bundle: &Bundle,
) -> Result<crate::runtime::goal::GoalFile, Failure> {
    crate::runtime::goal::GoalFile::load(path, &bundle.manifest.env_id, bundle.manifest.state_dim)
        .map_err(Failure::usage)
}

/// Trajectory colours by outcome.
pub(crate) fn outcome_colour(o: Outcome) -> [u8; 3] {
    match o {
        Outcome::Satisfied => [20, 120, 40],
        Outcome::Violated => [200, 30, 30],
        Outcome::Undecided => [120, 120, 120],
    }
}

/// Refuses an output path whose folder does not exist, before any work
/// (a long run should not end in "cannot write").
pub(crate) fn check_output(flag: &str, p: &Path) -> Result<(), Failure> {
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(Failure::usage(format!(
            "{flag} `{}`: the folder `{}` does not exist",
            p.display(),
            dir.display()
        )));
    }
    if p.is_dir() || p.as_os_str().to_string_lossy().ends_with('/') {
        return Err(Failure::usage(format!(
            "{flag} `{}`: a file name is needed, not a folder",
            p.display()
        )));
    }
    Ok(())
}

/// `--render DIR`: a folder (created if missing), never a file; refused in
/// a build without rendering before any work.
fn check_render_dir(d: &Path) -> Result<(), Failure> {
    if cfg!(not(feature = "render")) {
        return Err(Failure::usage(crate::sim::NO_RENDER));
    }
    if d.exists() && !d.is_dir() {
        return Err(Failure::usage(format!(
            "--render `{}` exists and is not a folder",
            d.display()
        )));
    }
    Ok(())
}

/// Frames and a film strip of each episode, by replaying its actions from
/// its seed (the MuJoCo envs).
#[cfg(feature = "render")]
fn render_episodes(
    world: &World,
    eps: &[(u64, Episode)],
    dir: &Path,
    every: usize,
    feasible: &[String],
) -> Result<(), Failure> {
    use crate::sim::calvin::render;
    let io = |e: std::io::Error, p: &Path| {
        Failure::usage(format!("cannot write `{}`: {e}", p.display()))
    };
    let mut frames = world
        .frames()
        .map_err(|e| Failure::usage(format!("--render: {e}")))?;
    for (seed, ep) in eps {
        let sub = dir.join(format!("episode_{seed:06}"));
        std::fs::create_dir_all(&sub).map_err(|e| io(e, &sub))?;
        let last = ep.states.last().cloned().unwrap_or_default();
        let shots = world
            .replay(&mut frames, *seed, feasible, &ep.actions, &last, every)
            .map_err(|e| Failure::usage(format!("episode seed {seed}: {e}")))?;
        for (t, c) in &shots {
            let p = sub.join(format!("frame_{t:06}.png"));
            c.write_png(&p).map_err(|e| io(e, &p))?;
        }
        if let Some(s) = render::strip(&shots, 6, 2) {
            let p = sub.join("strip.png");
            s.write_png(&p).map_err(|e| io(e, &p))?;
        }
        eprintln!(
            "rendered {} frames of episode seed {seed} to {}",
            shots.len(),
            sub.display()
        );
    }
    Ok(())
}

#[cfg(not(feature = "render"))]
fn render_episodes(
    _world: &World,
    _eps: &[(u64, Episode)],
    _dir: &Path,
    _every: usize,
    _feasible: &[String],
) -> Result<(), Failure> {
    Err(Failure::usage(crate::sim::NO_RENDER))
}

/// `hint2 run`.
pub(crate) fn run(a: RunArgs) -> Result<(), Failure> {
    if a.episodes == 0 {
        return Err(Failure::usage("--episodes must be at least 1"));
    }
    if let Some(p) = &a.out {
        check_output("--out", p)?;
    }
    if let Some(p) = &a.plot {
        check_output("--plot", p)?;
    }
    if let Some(d) = &a.render {
        check_render_dir(d)?;
    }
    let artifact = load_artifact(&a.artifact)?;
    let bundle = load_bundle(&a.bundle, a.engine)?;
    let mut inputs = bundle.files();
    inputs.push(a.artifact.clone());
    inputs.extend(a.goals.clone());
    let outs: Vec<(&str, &Path)> = [("--out", &a.out), ("--plot", &a.plot)]
        .into_iter()
        .filter_map(|(f, p)| p.as_deref().map(|p| (f, p)))
        .collect();
    super::refuse_outputs(&outs, &inputs)?;
    bundle.check_artifact(&artifact).map_err(|e| {
        Failure::usage(format!(
            "`{}` with `{}`: {e}",
            a.artifact.display(),
            a.bundle.display()
        ))
    })?;
    let opts = options(&a, &bundle)?;
    let world = World::new(&bundle.manifest.env_id)
        .map_err(|e| Failure::usage(format!("bundle `{}`: {e}", a.bundle.display())))?;
    if a.plot.is_some() && world.id() != toy::ID {
        return Err(Failure::usage(format!(
            "--plot draws the Toy Squares map; for {} use --render DIR",
            world.id()
        )));
    }
    world.check_feasible(&a.feasible).map_err(Failure::usage)?;
    if a.render.is_some() && world.id() == toy::ID {
        return Err(Failure::usage(
            "--render renders MuJoCo scenes; for toy-squares use --plot FILE.png",
        ));
    }
    let max_steps = a
        .max_steps
        .unwrap_or_else(|| auto_max_steps(&artifact, world.steps_per_distance()));
    if max_steps == 0 {
        return Err(Failure::usage("--max-steps must be at least 1"));
    }
    let goals = match &a.goals {
        Some(p) => Some((p.as_path(), read_goals(p, &bundle)?)),
        None => None,
    };
    let goal = load_goal(
        &world,
        a.guide,
        a.goal.as_deref(),
        goals.as_ref().map(|(p, f)| (*p, f)),
    )?;
    let (eps, timings) = run_episodes(
        &world,
        &artifact,
        &bundle,
        &opts,
        Batch {
            episodes: a.episodes,
            seed: a.seed,
            max_steps,
            feasible: a.feasible.clone(),
            goal,
        },
        a.guide.name(),
        a.quiet,
    )?;
    let a = RunArgs {
        max_steps: Some(max_steps),
        ..a
    };
    let r = summarize(&a, &artifact, &bundle, &eps, timings);
    for row in &r.per_episode {
        if !a.quiet {
            let o = match row.outcome {
                Outcome::Satisfied => "satisfied",
                Outcome::Violated => "violated",
                Outcome::Undecided => "undecided",
            };
            if row.events.is_empty() {
                outln!("episode seed {:>6}  {o:<9}  {} steps", row.seed, row.steps);
            } else {
                outln!(
                    "episode seed {:>6}  {o:<9}  {} steps  labels: {}",
                    row.seed,
                    row.steps,
                    row.events.join(" → ")
                );
            }
        }
    }
    outln!(
        "{}: {}/{} satisfied, rate {:.3} (95% CI {:.3}–{:.3}); {} violated, {} undecided",
        r.guide,
        r.outcomes.satisfied,
        r.outcomes.episodes,
        r.outcomes.rate,
        r.outcomes.ci95[0],
        r.outcomes.ci95[1],
        r.outcomes.violated,
        r.outcomes.undecided
    );
    if let Some(path) = &a.out {
        let mut text =
            serde_json::to_string_pretty(&r).map_err(|e| Failure::usage(e.to_string()))?;
        text.push('\n');
        super::write_atomic(path, text.as_bytes())?;
    }
    if let Some(dir) = &a.render {
        render_episodes(&world, &eps, dir, a.render_every, &a.feasible)?;
    }
    if let Some(path) = &a.plot {
        let trajs: Vec<(Vec<Vec<f64>>, [u8; 3])> = eps
            .iter()
            .map(|(_, e)| (e.states.clone(), outcome_colour(e.outcome)))
            .collect();
        crate::plot::toy_squares(&trajs, 512)
            .write_png(path)
            .map_err(|e| Failure::usage(format!("cannot write `{}`: {e}", path.display())))?;
    }
    Ok(())
}

/// Automaton distance from the initial state to acceptance, from the
/// potentials (v = γ^d), or None if no accepting state is reachable.
pub fn automaton_distance(a: &Artifact) -> Option<usize> {
    let v = a.potentials[a.automaton.initial as usize];
    if v <= 0.0 {
        return None;
    }
    if a.gamma >= 1.0 {
        return Some(0);
    }
    Some((v.ln() / a.gamma.ln()).round().max(0.0) as usize)
}

/// The default step limit: `per_unit` steps per unit of automaton distance
/// (the env's [`World::steps_per_distance`]: 100 on Toy Squares, where a leg
/// between squares takes 25–45 steps; 360 on calvin-ur5e), at least one
/// unit; twice that for recurrence specs, which must be completed twice.
pub fn auto_max_steps(a: &Artifact, per_unit: usize) -> usize {
    let d = automaton_distance(a).unwrap_or(8).max(1);
    let base = per_unit * d;
    base * episode::required_visits(&a.analysis.semantic_class)
}

/// ONNX Runtime options shared by the commands that run models.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct EngineArgs {
    /// ONNX Runtime intra-op threads.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub threads: u16,
    /// ONNX Runtime execution provider (cuda needs `--features cuda` and a GPU build of the library).
    #[arg(long, value_enum, default_value_t = Provider::Cpu)]
    pub provider: Provider,
}

impl EngineArgs {
    pub fn session(&self) -> SessionOptions {
        SessionOptions {
            threads: usize::from(self.threads),
            provider: self.provider,
        }
    }
}

/// The median of `v` (0 for none).
pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// Median wall time in ms of `reps` calls of `f`.
pub(crate) fn median_ms(reps: usize, mut f: impl FnMut()) -> f64 {
    median(
        (0..reps.max(1))
            .map(|_| {
                let t = std::time::Instant::now();
                f();
                t.elapsed().as_secs_f64() * 1000.0
            })
            .collect(),
    )
}

/// Most values `random_feeds` makes for one call (2^26: 256 MiB of f32).
pub const MAX_FEED_VALUES: usize = 1 << 26;

/// Seeded inputs of the declared shapes, free dims = `batch`: `label`-like
/// names get 0/1, `timestep` whole steps, the rest values in [−1, 1]; more
/// than [`MAX_FEED_VALUES`] in all is refused before allocating.
pub(crate) fn random_feeds(
    decls: &[(String, Vec<Option<usize>>)],
    batch: usize,
) -> Result<Vec<crate::nn::Tensor>, String> {
    let mut total = 0usize;
    let mut named = Vec::with_capacity(decls.len());
    for (name, dims) in decls {
        let n = dims
            .iter()
            .try_fold(1usize, |n, d| n.checked_mul(d.unwrap_or(batch)))
            .filter(|&n| n <= MAX_FEED_VALUES)
            .ok_or_else(|| format!("input `{name}` {dims:?} at batch {batch} is too large (more than {MAX_FEED_VALUES} values)"))?;
        total += n;
        if total > MAX_FEED_VALUES {
            return Err(format!(
                "the inputs at batch {batch} hold more than {MAX_FEED_VALUES} values"
            ));
        }
        named.push((
            name.as_str(),
            dims.iter().map(|d| d.unwrap_or(batch)).collect(),
        ));
    }
    Ok(crate::bundle::seeded_inputs(&named, 100, 7))
}

/// Median ms of `reps` forward passes of a bundle model on seeded inputs of
/// its contract's shapes at `batch`.
fn time_forward(
    m: &crate::engine::Model,
    man: &crate::bundle::Manifest,
    role: Role,
    batch: usize,
    reps: usize,
) -> f64 {
    let (ins, _) = man.contract(role);
    let decls: Vec<(String, Vec<Option<usize>>)> = ins
        .iter()
        .map(|(n, s)| (n.to_string(), s.clone()))
        .collect();
    let Ok(feeds) = random_feeds(&decls, batch) else {
        return f64::NAN;
    };
    median_ms(reps, || {
        let _ = std::hint::black_box(m.forward(feeds.clone()));
    })
}

/// `hint2 bench-guide`: time per guided decision and per model forward pass.
pub(crate) fn bench_guide(
    artifact: &Path,
    bundle: &Path,
    decisions: usize,
    seed: u64,
    json: Option<&Path>,
    engine: EngineArgs,
) -> Result<(), Failure> {
    let art = load_artifact(artifact)?;
    let b = load_bundle(bundle, engine)?;
    if let Some(p) = json {
        let mut inputs = b.files();
        inputs.push(artifact.to_path_buf());
        super::refuse_same("--json", p, &inputs)?;
    }
    b.check_artifact(&art)
        .map_err(|e| Failure::usage(e.to_string()))?;
    let opts = ControlOptions::new(Guide::Hint2, &b);
    Controller::check_engines(&b, &art, &opts)?;
    let world = World::new(&b.manifest.env_id)
        .map_err(|e| Failure::usage(format!("bundle `{}`: {e}", bundle.display())))?;
    let labeler = world.state_labeler();
    let mut rng = Rng::new(seed);
    let mut per: Vec<[f64; 3]> = Vec::with_capacity(decisions);
    let mut env = world.reset(&mut rng).map_err(Failure::usage)?;
    let mut ctrl = Controller::new(&b, &art, opts.clone(), labeler);
    ctrl.observe(&env.state(), env.labels())?;
    for i in 0..decisions {
        if i % 20 == 0 {
            env = world.reset(&mut rng).map_err(Failure::usage)?;
            ctrl = Controller::new(&b, &art, opts.clone(), labeler);
            ctrl.observe(&env.state(), env.labels())?;
        }
        let before = ctrl.timings.clone();
        let plan = ctrl.decide(&mut rng)?;
        let t = &ctrl.timings;
        per.push([
            t.sampling - before.sampling,
            t.scoring - before.scoring,
            t.low_level - before.low_level,
        ]);
        for act in &plan {
            env.step(act).map_err(Failure::usage)?;
            ctrl.observe(&env.state(), env.labels())?;
        }
    }
    let median_of = |k: usize| -> f64 { median(per.iter().map(|x| x[k]).collect()) * 1000.0 };
    let mean = |k: usize| -> f64 {
        if per.is_empty() {
            0.0
        } else {
            per.iter().map(|x| x[k]).sum::<f64>() / per.len() as f64 * 1000.0
        }
    };
    let (samp, score, low) = (median_of(0), median_of(1), median_of(2));
    let (samp_mean, score_mean, low_mean) = (mean(0), mean(1), mean(2));
    // Forward passes on zero-mean random inputs.
    let m = &b.manifest;
    let k = opts.candidates;
    let forward = serde_json::json!({
        "policy_b32_ms": time_forward(&b.policy, m, Role::Policy, k, 300),
        "hi_b32_ms": time_forward(&b.hi, m, Role::Hi, k, 300),
        "lo_b1_ms": time_forward(&b.lo, m, Role::Lo, 1, 300),
        "lo_b32_ms": time_forward(&b.lo, m, Role::Lo, k, 300),
    });
    let doc = serde_json::json!({
        "artifact": artifact.display().to_string(),
        "bundle": bundle.display().to_string(),
        "candidates": k,
        "denoise_steps": opts.denoise_steps,
        "method": opts.method,
        "decisions": decisions,
        "median_ms": {"sampling": samp, "scoring": score, "low_level": low, "total": samp + score + low},
        "mean_ms": {"sampling": samp_mean, "scoring": score_mean, "low_level": low_mean, "total": samp_mean + score_mean + low_mean},
        "scoring_over_sampling": if samp > 0.0 { score / samp } else { 0.0 },
        "forward_median_ms": forward,
        "files": {"policy": b.dir.join(&m.models.policy.file).display().to_string(),
                  "hi": b.dir.join(&m.models.hi.file).display().to_string(),
                  "lo": b.dir.join(&m.models.lo.file).display().to_string()},
    });
    outln!(
        "one guided decision (K = {k}, {} {} steps), over {decisions} decisions:",
        opts.method.name(),
        opts.denoise_steps
    );
    outln!("                    median      mean");
    outln!("  policy sampling   {samp:8.3}  {samp_mean:8.3} ms");
    outln!(
        "  high-level score  {score:8.3}  {score_mean:8.3} ms  ({:.2}% of sampling, median)",
        100.0 * score / samp.max(1e-12)
    );
    outln!("  low-level steps   {low:8.3}  {low_mean:8.3} ms");
    outln!(
        "forward passes (median of 300): policy B={k} {:.3} ms, hi B={k} {:.3} ms, lo B=1 {:.4} ms, lo B={k} {:.4} ms",
        forward["policy_b32_ms"].as_f64().unwrap_or(0.0),
        forward["hi_b32_ms"].as_f64().unwrap_or(0.0),
        forward["lo_b1_ms"].as_f64().unwrap_or(0.0),
        forward["lo_b32_ms"].as_f64().unwrap_or(0.0)
    );
    if let Some(p) = json {
        let mut text =
            serde_json::to_string_pretty(&doc).map_err(|e| Failure::usage(e.to_string()))?;
        text.push('\n');
        super::write_atomic(p, text.as_bytes())?;
    }
    Ok(())
}
