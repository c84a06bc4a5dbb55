//! `hint2`, the runtime: argument parsing and commands. For now it checks env
//! descriptions; guided rollouts come with the runtime.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use super::{finish, load_env, run_with_big_stack};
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
