//! `hint2c`, the spec compiler: argument parsing and the `inspect` command.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use serde_json::json;

use super::{Failure, finish, load_env, read_file, run_with_big_stack};
use crate::compile;
use crate::diagnostic::render;
use crate::ltl::print as ltl_print;
use crate::resolve::{AtomKind, Resolved};

#[derive(Parser, Debug)]
#[command(
    name = "hint2c",
    version,
    about = "Compile LTL/STL specs into guidance for diffusion policies",
    long_about = "hint2c reads a spec (LTL with STL predicates) and shows what it means: \
                  the normalized formula, its atoms and its class in the Manna–Pnueli hierarchy."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Show the normalized formula, its labels and low-level atoms, and its class.
    Inspect(InspectArgs),
}

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["spec", "formula"])))]
struct InspectArgs {
    /// A spec file (`let` definitions, then one formula).
    spec: Option<PathBuf>,
    /// A formula given on the command line instead of a spec file.
    #[arg(short = 'f', long = "formula", value_name = "FORMULA")]
    formula: Option<String>,
    /// The env description (labels, feasible label sets, signals) to resolve names against.
    #[arg(long, value_name = "ENV.json")]
    env: Option<PathBuf>,
    /// Print one JSON object instead of a human summary.
    #[arg(long)]
    json: bool,
}

/// Runs `hint2c` with the process arguments; returns the exit code.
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
            Command::Inspect(a) => inspect(a),
        })
    })
}

fn inspect(a: InspectArgs) -> Result<(), Failure> {
    let env = a.env.as_deref().map(load_env).transpose()?;
    let (name, source) = match (&a.spec, &a.formula) {
        (Some(p), _) => (p.display().to_string(), read_file(p, "spec")?),
        (None, Some(f)) => ("<formula>".to_string(), f.clone()),
        (None, None) => return Err(Failure::usage("give a spec file or -f FORMULA")),
    };
    let resolved = match compile::front(&source, env.as_ref()) {
        Ok(r) => r,
        Err(diags) => {
            render::to_stderr(&name, &source, &diags);
            return Err(Failure::rejected());
        }
    };
    if !resolved.warnings.is_empty() {
        render::to_stderr(&name, &source, &resolved.warnings);
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&inspect_json(&resolved)).unwrap_or_default()
        );
    } else {
        print!("{}", inspect_text(&resolved));
    }
    Ok(())
}

fn atom_json(r: &Resolved) -> Vec<serde_json::Value> {
    r.atoms
        .iter()
        .map(|a| match &a.kind {
            AtomKind::Label { index } => json!({"name": a.name, "kind": "label", "index": index}),
            AtomKind::Predicate { text, .. } => {
                json!({"name": a.name, "kind": "predicate", "predicate": text})
            }
        })
        .collect()
}

/// The `inspect --json` object.
pub fn inspect_json(r: &Resolved) -> serde_json::Value {
    let flags = r.arena.flags(r.formula);
    json!({
        "formula": ltl_print::parenthesized(&r.arena, r.formula),
        "formula_readable": ltl_print::readable(&r.arena, r.formula),
        "aps": r.atoms.iter().map(|a| a.name.clone()).collect::<Vec<_>>(),
        "atoms": atom_json(r),
        "syntactic_class": flags.class().letter().to_string(),
        "syntactic_class_name": flags.class().name(),
        "syntactic_flags": flags.letters(),
    })
}

/// The human summary of `inspect`.
pub fn inspect_text(r: &Resolved) -> String {
    let flags = r.arena.flags(r.formula);
    let class = flags.class();
    let labels: Vec<&str> = r.labels().map(|a| a.name.as_str()).collect();
    let mut out = String::new();
    out.push_str(&format!(
        "formula     {}\n",
        ltl_print::readable(&r.arena, r.formula)
    ));
    out.push_str(&format!(
        "class       {} ({}), syntactic flags {}\n",
        class.letter(),
        class.name(),
        if flags.letters().is_empty() {
            "none".to_string()
        } else {
            flags.letters()
        }
    ));
    out.push_str(&format!(
        "labels      {}\n",
        if labels.is_empty() {
            "none".to_string()
        } else {
            labels.join(", ")
        }
    ));
    let preds: Vec<String> = r
        .atoms
        .iter()
        .filter_map(|a| match &a.kind {
            AtomKind::Predicate { text, .. } if *text == a.name => Some(text.clone()),
            AtomKind::Predicate { text, .. } => Some(format!("{} := {text}", a.name)),
            AtomKind::Label { .. } => None,
        })
        .collect();
    if preds.is_empty() {
        out.push_str("low-level   none\n");
    }
    for (k, p) in preds.iter().enumerate() {
        let head = if k == 0 {
            "low-level   "
        } else {
            "            "
        };
        out.push_str(&format!("{head}{p}\n"));
    }
    out
}
