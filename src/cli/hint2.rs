//! `hint2`, the runtime: argument parsing and commands. For now it checks env
//! descriptions and runs the simulated envs' expert (`collect`, `bench-env`,
//! in [`super::sim`]); guided rollouts come with the runtime.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use super::{finish, load_env, models, run_with_big_stack, runtime, sim};
use crate::env::Env;

#[derive(Parser, Debug)]
#[command(
    name = "hint2",
    version,
    about = "Steer diffusion policies with compiled temporal-logic guidance"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Validate an env description and summarize it (labels, Σ_M, signals).
    Env {
        /// The env description (JSON).
        path: PathBuf,
    },
    /// Run the scripted expert in a simulated env and write play data
    /// (needs the `mujoco` feature).
    Collect {
        /// The simulated env (calvin-ur5e, ur5e-pour).
        #[arg(long)]
        env: String,
        /// Number of play episodes.
        #[arg(long, value_parser = crate::cli::count(1, 1_000_000))]
        episodes: usize,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Seed of episode 0 (episode k uses seed + k).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Behaviours chained per episode.
        #[arg(long, default_value_t = 4, value_parser = crate::cli::count(1, 1000))]
        behaviours: usize,
        /// Write PNG frames from the fixed camera under this folder (needs the
        /// `render` feature).
        #[arg(long)]
        render: Option<PathBuf>,
        /// With --render, write every k-th frame.
        #[arg(long, default_value_t = 1, value_parser = crate::cli::count(1, 1_000_000))]
        render_every: usize,
        /// Standard deviation of the expert's action noise in transit.
        #[arg(long, default_value_t = 0.1)]
        noise: f64,
        /// ur5e-pour: DART noise, the standard deviation of Gaussian noise on
        /// the position part of the executed actions, the expert's own
        /// actions recorded (0: off).
        #[arg(long, default_value_t = 0.0)]
        dart: f64,
    },
    /// Write the goals file of the dynaguide baseline: per behaviour, the
    /// final states of successful expert demonstrations (needs the `mujoco`
    /// feature; calvin-ur5e's is specs/calvin/goals.json).
    Goals {
        /// The simulated env (calvin-ur5e).
        #[arg(long)]
        env: String,
        /// Demonstrations per behaviour.
        #[arg(long, default_value_t = 16, value_parser = crate::cli::count(1, crate::runtime::goal::MAX_GOAL_STATES as u64))]
        per_behaviour: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The goals file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Measure control steps per second of a simulated env with the expert
    /// running (needs the `mujoco` feature).
    BenchEnv {
        /// The simulated env (calvin-ur5e, ur5e-pour).
        #[arg(long)]
        env: String,
        /// Control steps to run.
        #[arg(long, default_value_t = 3000, value_parser = crate::cli::count(1, 100_000_000))]
        steps: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Train the policy and both world models from scripted demonstrations
    /// and export them as a model bundle (ONNX + manifest).
    Train {
        /// The env (toy-squares).
        #[arg(long)]
        env: String,
        /// The bundle folder to write.
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// A small, fast configuration (for tests; not a useful policy).
        #[arg(long)]
        tiny: bool,
        /// Override the policy's training steps.
        #[arg(long, value_parser = crate::cli::count(1, 100_000_000))]
        policy_steps: Option<usize>,
        /// Override the world models' training steps (hi and lo).
        #[arg(long, value_parser = crate::cli::count(1, 100_000_000))]
        world_steps: Option<usize>,
        /// Override the learning rate.
        #[arg(long)]
        lr: Option<f64>,
    },
    /// Guided rollouts of a compiled spec with a model bundle.
    Run(runtime::RunArgs),
    /// Run an experiment: every spec of it under each of its guides on the
    /// same episodes; writes JSON, Markdown tables, SVG figures and the
    /// decision times. The experiment is a `hint2-experiment` file or the
    /// name of one under specs/*/experiment.json (toy-squares: the paper's
    /// chains 1–8, rich and patrol; calvin-ur5e: the single behaviours and
    /// the Table-1 specs; ur5e-pour: the five pouring specs). The flags override the file's values. With
    /// --shard I/N it runs one slice of the grid; `hint2 eval merge`
    /// combines the slices (docs/experiments.md).
    Eval(EvalCmd),
    /// Benchmark one guided decision (sampling, scoring, low-level steps) and
    /// the models' forward passes.
    BenchGuide {
        #[arg(long)]
        artifact: PathBuf,
        #[arg(long, default_value = "models/toy-squares")]
        bundle: PathBuf,
        #[arg(long, default_value_t = 100, value_parser = crate::cli::count(1, 1_000_000))]
        decisions: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Also write the numbers as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        #[command(flatten)]
        engine: runtime::EngineArgs,
    },
    /// Median forward time of ONNX files on ONNX Runtime and on hint2's
    /// gradient engine, and of the gradient engine's forward + input gradient,
    /// side by side (seeded inputs, free dimensions = the batch).
    BenchOnnx(models::BenchOnnxArgs),
    /// Make or check a model bundle.
    #[command(subcommand)]
    Bundle(BundleCommand),
    /// Run one ONNX file.
    #[command(subcommand)]
    Model(ModelCommand),
}

#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct EvalCmd {
    #[command(subcommand)]
    merge: Option<EvalSub>,
    /// An experiment name (toy-squares, calvin-ur5e, ur5e-pour) or file.
    #[arg(required = true)]
    experiment: Option<String>,
    /// The model bundle folder (default: the experiment's).
    #[arg(long)]
    bundle: Option<PathBuf>,
    /// Episodes per spec and guide (default: the experiment's).
    #[arg(long, value_parser = crate::cli::count(1, crate::experiment::MAX_EPISODES as u64))]
    episodes: Option<usize>,
    /// Seed of episode 0 (default: the experiment's).
    #[arg(long)]
    seed: Option<u64>,
    /// Run only these specs or groups (comma-separated names).
    #[arg(long)]
    specs: Option<String>,
    /// Run only these guides (comma-separated; of each spec's guides).
    #[arg(long)]
    guides: Option<String>,
    #[command(flatten)]
    outputs: super::eval::OutputArgs,
    /// Run the I-th of N slices of the (spec, guide, episode) grid (1-based)
    /// and write it to --shard-dir as shard-I-of-N.json.
    #[arg(long, value_parser = super::eval::Shard::parse)]
    shard: Option<super::eval::Shard>,
    /// The folder of the shard file.
    #[arg(long)]
    shard_dir: Option<PathBuf>,
    #[command(flatten)]
    engine: runtime::EngineArgs,
}

#[derive(Subcommand, Debug)]
enum EvalSub {
    /// Combine the shard files of one run (folders or files) into the files
    /// the whole run writes (the same bytes, but the decision times).
    Merge {
        /// Shard folders (their shard-*-of-*.json) or shard files.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        #[command(flatten)]
        outputs: super::eval::OutputArgs,
    },
}

#[derive(Subcommand, Debug)]
enum BundleCommand {
    /// Make a bundle from three ONNX exports, the env and normalization
    /// statistics: copies the files, hashes them, reads the sizes, writes
    /// manifest.json, and checks the result as `hint2 run` would.
    New(models::NewArgs),
    /// Load a bundle as `hint2 run` would and summarize it.
    Check {
        dir: PathBuf,
        #[command(flatten)]
        engine: runtime::EngineArgs,
    },
}

#[derive(Subcommand, Debug)]
enum ModelCommand {
    /// Run an ONNX file on .npy inputs and write every output to an .npz
    /// archive (ONNX Runtime, or `--engine hint2` for the gradient engine).
    Run(models::ModelRunArgs),
}

/// Runs `hint2` with the process arguments; returns the exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                super::EXIT_USAGE
            } else {
                super::EXIT_OK
            };
        }
    };
    run_with_big_stack(move || {
        finish(match cli.command {
            Command::Env { path } => load_env(&path)
                .and_then(|env| super::write_stdout(format_args!("{}", env_summary(&env)))),
            Command::Collect {
                env,
                episodes,
                out,
                seed,
                behaviours,
                render,
                render_every,
                noise,
                dart,
            } => sim::collect(sim::CollectArgs {
                env,
                episodes,
                out,
                seed,
                behaviours,
                render,
                render_every,
                noise,
                dart,
            }),
            Command::BenchEnv { env, steps, seed } => sim::bench_env(&env, steps, seed),
            Command::Goals {
                env,
                per_behaviour,
                seed,
                out,
            } => sim::goals(&env, per_behaviour, seed, &out),
            Command::Train {
                env,
                out,
                seed,
                tiny,
                policy_steps,
                world_steps,
                lr,
            } => runtime::train(&env, &out, seed, tiny, policy_steps, world_steps, lr),
            Command::Run(args) => runtime::run(args),
            Command::Eval(EvalCmd {
                merge: Some(EvalSub::Merge { inputs, outputs }),
                ..
            }) => super::eval::merge(super::eval::MergeArgs { inputs, outputs }),
            Command::Eval(e) => super::eval::eval(super::eval::EvalArgs {
                experiment: e.experiment.unwrap_or_default(),
                bundle: e.bundle,
                episodes: e.episodes,
                seed: e.seed,
                guides: e.guides,
                specs: e.specs,
                outputs: e.outputs,
                shard: e.shard,
                shard_dir: e.shard_dir,
                engine: e.engine,
            }),
            Command::BenchGuide {
                artifact,
                bundle,
                decisions,
                seed,
                json,
                engine,
            } => runtime::bench_guide(&artifact, &bundle, decisions, seed, json.as_deref(), engine),
            Command::BenchOnnx(args) => models::bench_onnx(args),
            Command::Bundle(BundleCommand::New(args)) => models::bundle_new(args),
            Command::Bundle(BundleCommand::Check { dir, engine }) => {
                models::bundle_check(&dir, engine)
            }
            Command::Model(ModelCommand::Run(args)) => models::model_run(args),
        })
    })
}

/// A human summary of an env.
pub fn env_summary(env: &Env) -> String {
    let mut out = String::new();
    if let Some(id) = &env.id {
        out.push_str(&format!("env         {id}\n"));
    }
    out.push_str(&format!("labels      {}\n", env.labels.join(", ")));
    match env.feasible_sets(4096) {
        Some(sets) => out.push_str(&format!("feasible    {} label sets (Σ_M)\n", sets.len())),
        None => out.push_str("feasible    more than 4096 label sets (Σ_M)\n"),
    }
    for (name, s) in &env.signals {
        let idx: Vec<String> = s.index.iter().map(u32::to_string).collect();
        out.push_str(&format!("signal      {name} = state[{}]\n", idx.join(", ")));
    }
    out.push_str(&format!("dt          {} s\n", env.dt));
    out
}
