//! `hint2`, the runtime: argument parsing and commands. For now it checks env
//! descriptions and runs the simulated envs' expert (`collect`, `bench-env`,
//! in [`super::sim`]); guided rollouts come with the runtime.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use super::{finish, load_env, run_with_big_stack, sim};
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
        /// The simulated env (calvin-ur5e).
        #[arg(long)]
        env: String,
        /// Number of play episodes.
        #[arg(long)]
        episodes: usize,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Seed of episode 0 (episode k uses seed + k).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Behaviours chained per episode.
        #[arg(long, default_value_t = 4)]
        behaviours: usize,
        /// Write PNG frames from the fixed camera under this folder (needs the
        /// `render` feature).
        #[arg(long)]
        render: Option<PathBuf>,
        /// With --render, write every k-th frame.
        #[arg(long, default_value_t = 1)]
        render_every: usize,
        /// Standard deviation of the expert's action noise in transit.
        #[arg(long, default_value_t = 0.1)]
        noise: f64,
    },
    /// Measure control steps per second of a simulated env with the expert
    /// running (needs the `mujoco` feature).
    BenchEnv {
        /// The simulated env (calvin-ur5e).
        #[arg(long)]
        env: String,
        /// Control steps to run.
        #[arg(long, default_value_t = 3000)]
        steps: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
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
            Command::Env { path } => load_env(&path).map(|env| print!("{}", env_summary(&env))),
            Command::Collect {
                env,
                episodes,
                out,
                seed,
                behaviours,
                render,
                render_every,
                noise,
            } => sim::collect(sim::CollectArgs {
                env,
                episodes,
                out,
                seed,
                behaviours,
                render,
                render_every,
                noise,
            }),
            Command::BenchEnv { env, steps, seed } => sim::bench_env(&env, steps, seed),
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
