//! `hint2c`, the spec compiler: argument parsing and the `inspect` command.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use serde_json::json;

use super::{Failure, finish, load_env, read_file, run_with_big_stack};
use crate::automata::translate::{self, Options, Translation};
use crate::automata::{dot, hoa};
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
    /// Show what the compiler makes of a spec: the normalized formula, its labels
    /// and low-level atoms, its classes, and its deterministic Büchi automaton.
    Inspect(InspectArgs),
    /// Translate every formula of a bench table (results.csv format) and write
    /// per-formula time and states as CSV beside Spot's.
    Bench(BenchArgs),
}

#[derive(Args, Debug)]
struct BenchArgs {
    /// The bench table (columns index, formula, sem_class, ref_states, time_ms, wall_ms).
    #[arg(
        long,
        value_name = "CSV",
        default_value = "tests/data/bench/results.csv"
    )]
    table: PathBuf,
    /// Where to write the CSV (default: standard output).
    #[arg(short = 'o', long, value_name = "OUT.csv")]
    out: Option<PathBuf>,
    /// Translations per formula; the median time is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    reps: u32,
    /// Largest automaton built along the way.
    #[arg(long, value_name = "N", default_value_t = translate::DEFAULT_MAX_STATES, value_parser = parse_max_states)]
    max_states: usize,
}

fn parse_max_states(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if (1..=10_000_000).contains(&n) => Ok(n),
        _ => Err(format!(
            "`{s}` is not a number of states from 1 to 10000000"
        )),
    }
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
    /// Print one JSON object (formula, classes, automaton) instead of a human summary.
    #[arg(long, group = "format")]
    json: bool,
    /// Print the deterministic Büchi automaton in HOA v1.
    #[arg(long, group = "format")]
    hoa: bool,
    /// Print the deterministic Büchi automaton as Graphviz DOT.
    #[arg(long, group = "format")]
    dot: bool,
    /// Print text dumps of every intermediate form (normalized formula, tableau,
    /// reduced TGBA, degeneralized TBA, parity automaton, DBA), for debugging.
    #[arg(long, group = "format")]
    dump: bool,
    /// Largest automaton built along the way; beyond it the spec is refused.
    #[arg(long, value_name = "N", default_value_t = translate::DEFAULT_MAX_STATES, value_parser = parse_max_states)]
    max_states: usize,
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
            Command::Bench(a) => bench(a),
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
    let mut resolved = resolved;
    let opts = Options {
        max_states: a.max_states,
    };
    if a.dump {
        let aps = compile::automaton_aps(&mut resolved);
        for (stage, text) in translate::trace(&mut resolved.arena, resolved.formula, &aps, opts) {
            println!("== {stage}\n{}", text.trim_end());
        }
        return Ok(());
    }
    let t = match compile::automaton(&mut resolved, opts) {
        Ok(t) => t,
        Err(d) => {
            render::to_stderr(&name, &source, &[*d]);
            return Err(Failure::rejected());
        }
    };
    let refusal = t
        .result
        .as_ref()
        .err()
        .map(|w| compile::refusal(&resolved, t.semantic_class, w));
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&inspect_json(&resolved, &t)).unwrap_or_default()
        );
    } else if a.hoa || a.dot {
        if let Ok(dba) = &t.result {
            let title = ltl_print::readable(&resolved.arena, resolved.formula);
            if a.hoa {
                print!("{}", hoa::write(dba, Some(&title)));
            } else {
                print!("{}", dot::write(dba, Some(&title), None));
            }
        }
    } else {
        print!("{}", inspect_text(&resolved, &t));
    }
    if let Some(d) = refusal {
        render::to_stderr(&name, &source, &[d]);
        return Err(Failure::rejected());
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

/// The automaton as JSON: states, initial state, accepting states, and one
/// edge per (source, destination) with its label over the proposition names.
pub fn automaton_json(dba: &crate::automata::dba::Dba) -> serde_json::Value {
    use crate::automata::labels::letters_to_formula;
    use crate::automata::letters::LetterSet;
    let l = dba.num_letters();
    let n_letters = 1usize << dba.aps.len();
    let mut edges = Vec::new();
    for q in 0..dba.num_states() {
        let mut groups: Vec<(u32, LetterSet)> = Vec::new();
        for i in 0..l {
            let d = dba.next[q * l + i];
            match groups.iter_mut().find(|(x, _)| *x == d) {
                Some((_, s)) => s.insert(dba.letters[i]),
                None => groups.push((d, LetterSet::single(n_letters, dba.letters[i]))),
            }
        }
        for (d, set) in groups {
            edges.push(json!({"src": q, "dst": d, "label": letters_to_formula(&set, &dba.aps)}));
        }
    }
    json!({
        "aps": dba.aps,
        "states": dba.num_states(),
        "initial": dba.init,
        "accepting": (0..dba.num_states()).filter(|&q| dba.accepting[q]).collect::<Vec<_>>(),
        "edges": edges,
    })
}

/// The `inspect --json` object.
pub fn inspect_json(r: &Resolved, t: &Translation) -> serde_json::Value {
    let flags = r.arena.flags(r.formula);
    let names: Vec<String> = r.atoms.iter().map(|a| a.name.clone()).collect();
    let word = |w: &[u64]| -> Vec<Vec<String>> {
        w.iter()
            .map(|&l| {
                (0..names.len())
                    .filter(|&i| l >> i & 1 == 1)
                    .map(|i| names[i].clone())
                    .collect()
            })
            .collect()
    };
    json!({
        "formula": ltl_print::parenthesized(&r.arena, r.formula),
        "formula_readable": ltl_print::readable(&r.arena, r.formula),
        "aps": names,
        "atoms": atom_json(r),
        "syntactic_class": flags.class().letter().to_string(),
        "syntactic_class_name": flags.class().name(),
        "syntactic_flags": flags.letters(),
        "semantic_class": t.semantic_class.letter().to_string(),
        "semantic_class_name": t.semantic_class.name(),
        "route": t.route.name(),
        "states": t.result.as_ref().ok().map(|d| d.num_states()),
        "deterministic": t.result.is_ok(),
        "automaton": t.result.as_ref().ok().map(automaton_json),
        "refusal": t.result.as_ref().err().map(|w| json!({
            "prefix": word(&w.prefix),
            "cycle": word(&w.cycle),
            "spoiler": word(&w.spoiler),
        })),
    })
}

/// The human summary of `inspect`.
pub fn inspect_text(r: &Resolved, t: &Translation) -> String {
    let flags = r.arena.flags(r.formula);
    let class = flags.class();
    let none = |v: String| if v.is_empty() { "none".to_string() } else { v };
    let labels: Vec<&str> = r.labels().map(|a| a.name.as_str()).collect();
    let mut out = String::new();
    out.push_str(&format!(
        "formula     {}\n",
        ltl_print::readable(&r.arena, r.formula)
    ));
    out.push_str(&format!("labels      {}\n", none(labels.join(", "))));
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
    out.push_str(&format!(
        "syntactic   {} ({}), flags {}\n",
        class.letter(),
        class.name(),
        none(flags.letters())
    ));
    out.push_str(&format!(
        "semantic    {} ({})\n",
        t.semantic_class.letter(),
        t.semantic_class.name()
    ));
    match &t.result {
        Ok(d) => out.push_str(&format!(
            "automaton   {} states, deterministic Büchi, state-based, complete ({})\n",
            d.num_states(),
            t.route.name()
        )),
        Err(_) => out.push_str("automaton   none: no deterministic Büchi automaton exists\n"),
    }
    out
}

fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    out
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn bench(a: BenchArgs) -> Result<(), Failure> {
    let text = read_file(&a.table, "bench table")?;
    let mut lines = text.lines();
    let header = split_csv(lines.next().unwrap_or(""));
    let col = |name: &str| -> Result<usize, Failure> {
        header.iter().position(|h| h == name).ok_or_else(|| {
            Failure::usage(format!(
                "bench table `{}` has no column `{name}`",
                a.table.display()
            ))
        })
    };
    let (ci, cf, cs, cr, ct, cw) = (
        col("index")?,
        col("formula")?,
        col("sem_class")?,
        col("ref_states")?,
        col("time_ms")?,
        col("wall_ms")?,
    );
    let opts = Options {
        max_states: a.max_states,
    };
    let mut out = String::from(
        "index,formula,sem_class,our_class,states,ref_states,time_ms,spot_time_ms,spot_wall_ms\n",
    );
    let (mut ours, mut spot, mut le, mut compared) = (Vec::new(), Vec::new(), 0usize, 0usize);
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let f = split_csv(line);
        let get = |c: usize| -> Result<&str, Failure> {
            f.get(c).map(String::as_str).ok_or_else(|| {
                Failure::usage(format!("bench table line {}: too few columns", k + 2))
            })
        };
        let formula = get(cf)?;
        let mut times = Vec::new();
        let mut last: Option<(String, Option<usize>)> = None;
        for _ in 0..a.reps {
            let t0 = std::time::Instant::now();
            let mut r = compile::front(formula, None).map_err(|_| {
                Failure::usage(format!(
                    "bench table line {}: formula does not parse",
                    k + 2
                ))
            })?;
            let res = compile::automaton(&mut r, opts);
            times.push(t0.elapsed().as_secs_f64() * 1e3);
            last = Some(match res {
                Ok(t) => (
                    t.semantic_class.letter().to_string(),
                    t.result.ok().map(|d| d.num_states()),
                ),
                Err(_) => ("!".to_string(), None),
            });
        }
        times.sort_by(f64::total_cmp);
        let med = times[times.len() / 2];
        let (class, states) = last.unwrap_or_default();
        let ref_states: usize = get(cr)?.parse().unwrap_or(0);
        if let Some(s) = states {
            compared += 1;
            le += usize::from(s <= ref_states + 1);
        }
        ours.push(med);
        spot.push(get(ct)?.parse::<f64>().unwrap_or(f64::NAN));
        out.push_str(&format!(
            "{},{},{},{},{},{},{:.4},{},{}\n",
            get(ci)?,
            csv_field(formula),
            get(cs)?,
            class,
            states.map_or(String::new(), |s| s.to_string()),
            ref_states,
            med,
            get(ct)?,
            get(cw)?
        ));
    }
    match &a.out {
        Some(p) => super::write_atomic(p, out.as_bytes())?,
        None => print!("{out}"),
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    eprintln!(
        "{} formulas: median in-process time {:.3} ms (Spot {:.3} ms); {le}/{compared} DBAs within Spot's size (+1 for completion)",
        ours.len(),
        median(&mut ours),
        median(&mut spot)
    );
    Ok(())
}
