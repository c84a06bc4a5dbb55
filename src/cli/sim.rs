//! `hint2 collect` and `hint2 bench-env`: argument checks and printing around
//! the simulator in `crate::sim` (which needs the `mujoco` feature; without it
//! both commands fail with [`NO_MUJOCO`] and exit 2).

use std::path::PathBuf;

use super::Failure;

/// The environments `collect` and `bench-env` know.
pub const SIM_ENVS: [&str; 2] = ["calvin-ur5e", "ur5e-pour"];

pub const NO_MUJOCO: &str =
    "built without MuJoCo support; run scripts/setup-mujoco.sh and build with --features mujoco";

/// Options of `hint2 collect`.
#[derive(Clone, Debug)]
pub struct CollectArgs {
    pub env: String,
    pub episodes: usize,
    pub out: PathBuf,
    pub seed: u64,
    pub behaviours: usize,
    pub render: Option<PathBuf>,
    pub render_every: usize,
    pub noise: f64,
    pub dart: f64,
}

fn check_env(env: &str) -> Result<(), Failure> {
    if SIM_ENVS.contains(&env) {
        Ok(())
    } else {
        Err(Failure::usage(format!(
            "unknown env `{env}`; the simulated envs are: {}",
            SIM_ENVS.join(", ")
        )))
    }
}

fn check_args(a: &CollectArgs) -> Result<(), Failure> {
    check_env(&a.env)?;
    if a.episodes == 0 {
        return Err(Failure::usage("--episodes must be at least 1"));
    }
    if a.behaviours == 0 {
        return Err(Failure::usage("--behaviours must be at least 1"));
    }
    if a.render_every == 0 {
        return Err(Failure::usage("--render-every must be at least 1"));
    }
    #[cfg(not(feature = "render"))]
    if a.render.is_some() {
        return Err(Failure::usage(crate::sim::NO_RENDER));
    }
    if !a.noise.is_finite() || a.noise < 0.0 || a.noise > 1.0 {
        return Err(Failure::usage(format!(
            "--noise must be between 0 and 1, found {}",
            a.noise
        )));
    }
    if !a.dart.is_finite() || a.dart < 0.0 || a.dart > 1.0 {
        return Err(Failure::usage(format!(
            "--dart must be between 0 and 1, found {}",
            a.dart
        )));
    }
    if a.dart > 0.0 && a.env != crate::sim::pour::ID {
        return Err(Failure::usage(format!(
            "--dart: only ur5e-pour's expert records DART demonstrations, not {}",
            a.env
        )));
    }
    Ok(())
}

#[cfg(feature = "mujoco")]
fn load_scene() -> Result<crate::sim::calvin::scene::Scene, Failure> {
    crate::sim::calvin::scene::Scene::load_default().map_err(|e| Failure::usage(e.to_string()))
}

pub(crate) fn collect(a: CollectArgs) -> Result<(), Failure> {
    check_args(&a)?;
    #[cfg(not(feature = "mujoco"))]
    {
        Err(Failure::usage(NO_MUJOCO))
    }
    #[cfg(feature = "mujoco")]
    if a.env == crate::sim::pour::ID {
        return collect_pour(&a);
    }
    #[cfg(feature = "mujoco")]
    {
        use crate::sim::calvin::dataset::{CollectConfig, collect};
        crate::sim::calvin::dataset::ensure_dir(&a.out, "output folder").map_err(Failure::usage)?;
        let scene = load_scene()?;
        let cfg = CollectConfig {
            episodes: a.episodes,
            out: a.out.clone(),
            seed: a.seed,
            behaviours_per_episode: a.behaviours,
            render: a.render.clone(),
            render_every: a.render_every,
            noise: a.noise,
        };
        let report = collect(&scene, &cfg, progress(a.episodes)).map_err(Failure::usage)?;
        print_collected(&a, &report.tally.table(), report.steps, report.seconds)
    }
}

/// `collect`'s progress line every ten episodes.
#[cfg(feature = "mujoco")]
fn progress<T>(episodes: usize) -> impl FnMut(usize, &T) {
    move |k, _| {
        if (k + 1) % 10 == 0 {
            eprintln!("collect: {} / {episodes} episodes", k + 1);
        }
    }
}

/// `collect`'s report: the per-behaviour table and what was written.
#[cfg(feature = "mujoco")]
fn print_collected(
    a: &CollectArgs,
    table: &str,
    steps: usize,
    seconds: f64,
) -> Result<(), Failure> {
    super::out!("{table}");
    super::outln!(
        "wrote {} episodes ({steps} control steps) to {} in {seconds:.1} s",
        a.episodes,
        a.out.display(),
    );
    Ok(())
}

/// `hint2 collect --env ur5e-pour`: demonstrations (no frames yet).
#[cfg(feature = "mujoco")]
fn collect_pour(a: &CollectArgs) -> Result<(), Failure> {
    use crate::sim::pour::dataset::{CollectConfig, collect};
    if a.render.is_some() {
        return Err(Failure::usage(
            "--render: ur5e-pour collects no frames; render rollouts with `hint2 run --render`",
        ));
    }
    crate::sim::calvin::dataset::ensure_dir(&a.out, "output folder").map_err(Failure::usage)?;
    let scene = crate::sim::pour::scene::PourScene::load_default()
        .map_err(|e| Failure::usage(e.to_string()))?;
    let cfg = CollectConfig {
        episodes: a.episodes,
        out: a.out.clone(),
        seed: a.seed,
        behaviours_per_episode: a.behaviours,
        noise: a.noise,
        dart: a.dart,
    };
    let report = collect(&scene, &cfg, progress(a.episodes)).map_err(Failure::usage)?;
    print_collected(a, &report.tally.table(), report.steps, report.seconds)
}

pub(crate) fn bench_env(env: &str, steps: usize, seed: u64) -> Result<(), Failure> {
    check_env(env)?;
    if steps == 0 {
        return Err(Failure::usage("--steps must be at least 1"));
    }
    #[cfg(not(feature = "mujoco"))]
    {
        let _ = seed;
        Err(Failure::usage(NO_MUJOCO))
    }
    #[cfg(feature = "mujoco")]
    if env == crate::sim::pour::ID {
        let scene = crate::sim::pour::scene::PourScene::load_default()
            .map_err(|e| Failure::usage(e.to_string()))?;
        let (n, secs, behaviours) =
            crate::sim::pour::dataset::bench(&scene, steps, seed).map_err(Failure::usage)?;
        super::outln!(
            "env {env}: {n} control steps ({behaviours} behaviours, expert running) in {secs:.2} s: {:.0} control steps/s ({:.0} physics steps/s)",
            n as f64 / secs,
            n as f64 * crate::sim::pour::env::SUBSTEPS as f64 / secs
        );
        return Ok(());
    }
    #[cfg(feature = "mujoco")]
    {
        let scene = load_scene()?;
        let r = crate::sim::calvin::dataset::bench(&scene, steps, seed).map_err(Failure::usage)?;
        super::outln!(
            "env {env}: {} control steps ({} behaviours, expert running) in {:.2} s: {:.0} control steps/s ({:.0} physics steps/s)",
            r.steps,
            r.behaviours,
            r.seconds,
            r.steps as f64 / r.seconds,
            r.steps as f64 * crate::sim::calvin::env::SUBSTEPS as f64 / r.seconds
        );
        Ok(())
    }
}

/// `hint2 goals`: the dynaguide baseline's goals file from expert
/// demonstrations.
pub(crate) fn goals(
    env: &str,
    per_behaviour: usize,
    seed: u64,
    out: &std::path::Path,
) -> Result<(), Failure> {
    check_env(env)?;
    super::runtime::check_output("--out", out)?;
    #[cfg(not(feature = "mujoco"))]
    {
        let _ = (per_behaviour, seed);
        Err(Failure::usage(NO_MUJOCO))
    }
    #[cfg(feature = "mujoco")]
    {
        let scene = load_scene()?;
        let source = format!(
            "hint2 goals --env {env} --per-behaviour {per_behaviour} --seed {seed} --out {}",
            out.display()
        );
        let f = crate::sim::calvin::dataset::goal_states(&scene, per_behaviour, seed, &source)
            .map_err(Failure::usage)?;
        let mut text = serde_json::to_string(&f).map_err(|e| Failure::usage(e.to_string()))?;
        text.push('\n');
        super::write_atomic(out, text.as_bytes())?;
        super::outln!(
            "wrote {per_behaviour} goal states for each of {} behaviours to {}",
            f.behaviours.len(),
            out.display()
        );
        Ok(())
    }
}
