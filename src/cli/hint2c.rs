//! `hint2c`, the spec compiler: argument parsing and the `inspect` command.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use serde_json::json;

use super::{Failure, finish, out, outln, read_file, run_with_big_stack};
use crate::automata::translate::{self, TranslateOptions, Translation};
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
    /// Compile a spec into a guidance artifact (JSON) for the runtime.
    Compile(CompileArgs),
    /// Show what the compiler makes of a spec: the normalized formula, its labels
    /// and low-level atoms, its classes, and its deterministic Büchi automaton.
    Inspect(InspectArgs),
    /// Translate every formula of a bench table (results.csv format) and write
    /// per-formula time and states as CSV beside Spot's.
    Bench(BenchArgs),
    /// Explain a diagnostic code (`hint2c explain E0116`), or list them all.
    Explain {
        /// The code shown as `error[CODE]`; none lists every code.
        code: Option<String>,
    },
}

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["spec", "formula"])))]
struct CompileArgs {
    /// A spec file (`let` definitions, then one formula).
    spec: Option<PathBuf>,
    /// A formula given on the command line instead of a spec file.
    #[arg(short = 'f', long = "formula", value_name = "FORMULA")]
    formula: Option<String>,
    /// The env description: labels, feasible label sets Σ_M, signals.
    #[arg(long, value_name = "ENV.json")]
    env: Option<PathBuf>,
    /// Where to write the artifact (default: standard output).
    #[arg(short = 'o', long, value_name = "ARTIFACT.json")]
    out: Option<PathBuf>,
    /// Discount γ of the automaton potentials, in (0, 1].
    #[arg(long, value_name = "G", default_value_t = compile::guidance::DEFAULT_GAMMA, value_parser = parse_gamma)]
    gamma: f64,
    /// Refuse a spec that is not stutter-invariant relative to the env (Definition 1).
    #[arg(long)]
    strict: bool,
    /// Largest automaton built along the way.
    #[arg(long, value_name = "N", default_value_t = translate::DEFAULT_MAX_STATES, value_parser = parse_max_states)]
    max_states: usize,
    /// The letters the translation reads: every valuation of the propositions
    /// (all), the env's feasible letters from the start (feasible), or
    /// feasible with an env and more than 5 propositions (auto).
    #[arg(long, value_enum, default_value_t = LettersArg::Auto)]
    letters: LettersArg,
}

/// `--letters`: see [`compile::Letters`].
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum LettersArg {
    Auto,
    All,
    Feasible,
}

impl From<LettersArg> for compile::Letters {
    fn from(l: LettersArg) -> compile::Letters {
        match l {
            LettersArg::Auto => compile::Letters::Auto,
            LettersArg::All => compile::Letters::All,
            LettersArg::Feasible => compile::Letters::Feasible,
        }
    }
}

fn parse_gamma(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(g) if g > 0.0 && g <= 1.0 => Ok(g),
        _ => Err(format!("`{s}` is not a discount in (0, 1]")),
    }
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
    /// Instead of the table: the growth curve of a formula family, whole
    /// process, beside Spot's `ltl2tgba -D -B` when it is on the PATH.
    #[arg(long, value_name = "NAME", value_parser = clap::builder::PossibleValuesParser::new(super::family::FAMILIES))]
    family: Option<String>,
    /// The family's sizes, `A..B` (or one size).
    #[arg(long = "n", value_name = "A..B", default_value = "2..16", value_parser = super::family::parse_range, requires = "family")]
    sizes: (usize, usize),
    /// Seconds after which one process is stopped (larger sizes are not run).
    #[arg(long, value_name = "S", default_value_t = 30.0, value_parser = parse_timeout, requires = "family")]
    timeout: f64,
    /// The env the family is compiled against (calvin-chain: specs/calvin/env.json).
    #[arg(
        long,
        value_name = "ENV.json",
        requires = "family",
        conflicts_with = "exclusive"
    )]
    env: Option<PathBuf>,
    /// Compile each family member against a generated env whose labels are
    /// its propositions, mutually exclusive (except `x`, left free).
    #[arg(long, requires = "family")]
    exclusive: bool,
    /// The letters of the translation when compiling against an env (as
    /// `compile --letters`).
    #[arg(long, value_enum, default_value_t = LettersArg::Auto, requires = "family")]
    letters: LettersArg,
    /// `inspect --max-cubes` of each family member printed without an env.
    #[arg(long, value_name = "N", default_value_t = translate::DEFAULT_MAX_CUBES, value_parser = parse_max_cubes, requires = "family")]
    max_cubes: usize,
}

fn parse_timeout(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t > 0.0 && t <= 3600.0 => Ok(t),
        _ => Err(format!("`{s}` is not a number of seconds in (0, 3600]")),
    }
}

fn parse_max_cubes(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if translate::MAX_CUBES_RANGE.contains(&n) => Ok(n),
        _ => Err(format!(
            "`{s}` is not a number of cubes from 1 to {}",
            translate::MAX_CUBES_RANGE.end()
        )),
    }
}

fn parse_max_states(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if translate::MAX_STATES_RANGE.contains(&n) => Ok(n),
        _ => Err(format!(
            "`{s}` is not a number of states from 1 to 10000000"
        )),
    }
}

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["spec", "formula"])))]
struct InspectArgs {
    /// A spec file (`let` definitions, then one formula), or a guidance artifact.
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
    /// Which automaton --hoa and --dot print: the formula's over all valuations,
    /// or, over Σ_M × 2^AP_lo (with the env), the restricted one or its safety or
    /// liveness part.
    #[arg(long, value_enum, default_value_t = Part::Formula)]
    part: Part,
    /// Largest automaton built along the way; beyond it the spec is refused.
    #[arg(long, value_name = "N", default_value_t = translate::DEFAULT_MAX_STATES, value_parser = parse_max_states)]
    max_states: usize,
    /// The letters the translation reads (as `compile --letters`).
    #[arg(long, value_enum, default_value_t = LettersArg::Auto)]
    letters: LettersArg,
    /// Most cubes (conjunctions of literals) the --hoa or --dot labels may
    /// print as, in all: one per edge within 16 propositions, a label's BDD
    /// paths past 16. Beyond it the spec is refused before anything is
    /// printed.
    #[arg(long, value_name = "N", default_value_t = translate::DEFAULT_MAX_CUBES, value_parser = parse_max_cubes)]
    max_cubes: usize,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    Formula,
    Sigma,
    Safety,
    Liveness,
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
            Command::Compile(a) => compile_cmd(a),
            Command::Inspect(a) => inspect(a),
            Command::Bench(a) => bench(a),
            Command::Explain { code } => explain(code.as_deref()),
        })
    })
}

/// `hint2c explain [CODE]`.
fn explain(code: Option<&str>) -> Result<(), Failure> {
    use crate::diagnostic::codes;
    let Some(code) = code else {
        for (c, summary, _) in codes::CODES {
            outln!("{c}  {summary}");
        }
        return Ok(());
    };
    match codes::lookup(code) {
        Some((c, summary, text)) => {
            outln!("{c}: {summary}\n\n{text}");
            Ok(())
        }
        None => Err(Failure::usage(format!(
            "no diagnostic code `{}`; `hint2c explain` lists them",
            code.chars().take(40).collect::<String>()
        ))),
    }
}

/// `hint2c bench --family`: the CSV to `-o` or standard output, the
/// Markdown table to standard error.
fn bench_family(a: &BenchArgs, family: &str) -> Result<(), Failure> {
    let (csv, md) = super::family::run(&super::family::FamilyArgs {
        family,
        sizes: a.sizes,
        reps: a.reps,
        timeout: a.timeout,
        env: a.env.as_deref(),
        exclusive: a.exclusive,
        letters: compile::Letters::from(a.letters).name(),
        max_states: a.max_states,
        max_cubes: a.max_cubes,
    })?;
    match &a.out {
        Some(p) => super::write_atomic(p, csv.as_bytes())?,
        None => out!("{csv}"),
    }
    eprint!("{md}");
    Ok(())
}

/// The env, and its text (the artifact records its hash).
fn load_env_text(
    path: Option<&std::path::Path>,
) -> Result<Option<(crate::env::Env, String)>, Failure> {
    path.map(super::load_env_with_text).transpose()
}

fn spec_source(
    spec: &Option<PathBuf>,
    formula: &Option<String>,
) -> Result<(String, String), Failure> {
    match (spec, formula) {
        (Some(p), _) => Ok((p.display().to_string(), read_file(p, "spec")?)),
        (None, Some(f)) => Ok(("<formula>".to_string(), f.clone())),
        (None, None) => Err(Failure::usage("give a spec file or -f FORMULA")),
    }
}

fn looks_like_artifact(text: &str) -> bool {
    text.trim_start().starts_with('{') && text.contains(crate::artifact::FORMAT)
}

/// Parse and resolve; diagnostics and warnings go to stderr.
fn front(name: &str, source: &str, env: Option<&crate::env::Env>) -> Result<Resolved, Failure> {
    let resolved = match compile::front(source, env) {
        Ok(r) => r,
        Err(diags) => {
            render::to_stderr(name, source, &diags);
            return Err(Failure::rejected());
        }
    };
    if !resolved.warnings.is_empty() {
        render::to_stderr(name, source, &resolved.warnings);
    }
    Ok(resolved)
}

fn compile_cmd(a: CompileArgs) -> Result<(), Failure> {
    if let Some(out) = &a.out {
        let ins: Vec<PathBuf> = a.spec.iter().chain(a.env.iter()).cloned().collect();
        super::refuse_same("-o", out, &ins)?;
    }
    let env = load_env_text(a.env.as_deref())?;
    let (name, source) = spec_source(&a.spec, &a.formula)?;
    let opts = compile::CompileOptions {
        translate: TranslateOptions {
            max_states: a.max_states,
            ..Default::default()
        },
        letters: a.letters.into(),
        guidance: compile::guidance::GuidanceOptions {
            gamma: a.gamma,
            strict: a.strict,
        },
    };
    let built = match compile::compile(&source, env.as_ref().map(|e| (&e.0, e.1.as_str())), opts) {
        Ok(b) => b,
        Err(diags) => {
            render::to_stderr(&name, &source, &diags);
            return Err(Failure::rejected());
        }
    };
    if !built.warnings.is_empty() {
        render::to_stderr(&name, &source, &built.warnings);
    }
    let json = built.artifact.to_json();
    match &a.out {
        Some(p) => super::write_atomic(p, json.as_bytes())?,
        None => out!("{json}"),
    }
    Ok(())
}

/// The formula's automaton with BDD labels, as HOA or DOT on stdout,
/// streamed: millions of edges are never held as one text.
fn print_symbolic(
    a: &InspectArgs,
    resolved: &Resolved,
    d: &mut dyn crate::automata::symbolic::Symbolic,
) -> Result<(), Failure> {
    let title = ltl_print::readable(&resolved.arena, resolved.formula);
    let mut stdout = std::io::stdout().lock();
    let written = if a.hoa {
        hoa::write_symbolic_to(d, Some(&title), &mut stdout)
    } else {
        dot::write_symbolic_to(d, Some(&title), &mut stdout)
    };
    written.map_err(Failure::stdout)
}

fn inspect(a: InspectArgs) -> Result<(), Failure> {
    let env = load_env_text(a.env.as_deref())?;
    let (name, source) = spec_source(&a.spec, &a.formula)?;
    if a.spec.is_some() && looks_like_artifact(&source) {
        return inspect_artifact(&a, &name, &source);
    }
    let opts = TranslateOptions {
        max_states: a.max_states,
        max_cubes: a.max_cubes,
        ..Default::default()
    };
    let mut resolved = front(&name, &source, env.as_ref().map(|e| &e.0))?;
    // Without an env, the formula's own automaton (what `--hoa` and `--dot`
    // print) through BDD labels when it is a syntactic obligation: the same
    // automaton as the explicit route's (the minimal WDBA, numbered alike),
    // with no table of 2^|AP| letters, so past 16 propositions too (and
    // there every formula: conjunctions of operands over at most 16 each,
    // deterministic reduced tableaux, `G F ψ`, the parity route). Other
    // formulas, and those it refuses within 16 propositions, go the explicit
    // route, which says why when it cannot (and a conjunction it refuses
    // may still print through its operands' product, below).
    let own_automaton = (a.hoa || a.dot) && matches!(a.part, Part::Formula) && !a.dump;
    if env.is_none() && own_automaton {
        match compile::symbolic_automaton(&mut resolved, opts) {
            Ok(Some(mut d)) => return print_symbolic(&a, &resolved, d.as_mut()),
            Ok(None) => {}
            // Within 2^16 letters, a symbolic limit (its simulation stops at
            // smaller tableaux) leaves the explicit route to try.
            Err(e)
                if e.explicit_may_succeed
                    && resolved.atoms.len() <= crate::automata::letters::MAX_APS => {}
            Err(e) => {
                render::to_stderr(&name, &source, &[*e.diagnostic]);
                return Err(Failure::rejected());
            }
        }
    }
    let letters = a.letters.into();
    let t = match compile::automaton_for(&mut resolved, env.as_ref().map(|e| &e.0), letters, opts) {
        Ok(t) => t,
        Err(d) => {
            // A formula the explicit route refused (within 16 propositions:
            // past them the symbolic routes were tried above) may still
            // print as its parts' product over BDD labels, or as its
            // deterministic tableau or restarted `F ψ` over them; when
            // those apply but refuse too, their refusal is the one shown.
            let fallback = if env.is_none()
                && own_automaton
                && resolved.atoms.len() <= crate::automata::letters::MAX_APS
            {
                compile::symbolic_fallback(&mut resolved, opts)
            } else {
                Ok(None)
            };
            let d = match fallback {
                Ok(Some(mut s)) => return print_symbolic(&a, &resolved, s.as_mut()),
                Ok(None) => d,
                Err(e) => e.diagnostic,
            };
            render::to_stderr(&name, &source, &[*d]);
            return Err(Failure::rejected());
        }
    };
    if a.dump {
        let aps = compile::automaton_aps(&mut resolved);
        for (stage, text) in translate::trace(&mut resolved.arena, resolved.formula, &aps, opts) {
            outln!("== {stage}\n{}", text.trim_end());
        }
        return Ok(());
    }
    let refusal = t
        .result
        .as_ref()
        .err()
        .map(|w| compile::refusal(&resolved, t.semantic_class, w));
    // Over Σ_M: the restricted automaton, the stutter checks and the split;
    // not needed for the formula's own automaton as HOA or DOT (what
    // `ltl2tgba -D -B` prints), which it would only slow down.
    let formula_only = (a.hoa || a.dot)
        && matches!(a.part, Part::Formula)
        && t.result.as_ref().is_ok_and(|d| d.reads_every_valuation());
    let built = match &t.result {
        Ok(_) if formula_only => None,
        Ok(dba) => compile::guidance::build(
            &mut resolved,
            &t,
            dba,
            env.as_ref().map(|e| &e.0),
            env.as_ref().map(|e| e.1.as_str()),
            &source,
            compile::guidance::GuidanceOptions::default(),
        )
        .ok(),
        Err(_) => None,
    };
    if a.json {
        let mut v = inspect_json(&resolved, &t);
        if let (Some(b), Some(obj)) = (&built, v.as_object_mut()) {
            obj.insert("sigma_m".into(), json!(b.artifact.sigma_m.len()));
            obj.insert(
                "states_over_sigma_m".into(),
                json!(b.artifact.automaton.states),
            );
            obj.insert(
                "stutter_invariant_env".into(),
                json!(b.artifact.stutter.invariant_env),
            );
            obj.insert(
                "stutter_invariant_classic".into(),
                json!(b.artifact.stutter.invariant_classic),
            );
            obj.insert("safety".into(), json!(b.artifact.analysis.safety));
            obj.insert("liveness".into(), json!(b.artifact.analysis.liveness));
        }
        outln!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else if a.hoa || a.dot {
        let title = ltl_print::readable(&resolved.arena, resolved.formula);
        // Each printed edge is one cube at least: the explicit automata obey
        // --max-cubes as the symbolic ones do, before anything is printed.
        let within = |d: &crate::automata::dba::Dba| {
            let edges = d.num_edges();
            if edges <= a.max_cubes {
                return Ok(());
            }
            let e = translate::Error::TooManyCubes {
                cubes: edges as u64,
                limit: a.max_cubes,
            };
            render::to_stderr(&name, &source, &[*compile::translate_error(&resolved, e)]);
            Err(Failure::rejected())
        };
        match (a.part, &t.result, &built) {
            // Over 2^AP, the formula's own automaton; after a translation
            // over the feasible letters, the one over Σ_M (next arm).
            (Part::Formula, Ok(dba), _) if dba.reads_every_valuation() => {
                within(dba)?;
                if a.hoa {
                    out!("{}", hoa::write(dba, Some(&title)));
                } else {
                    out!("{}", dot::write(dba, Some(&title), None));
                }
            }
            (part, Ok(_), Some(b)) => {
                let d = match part {
                    Part::Safety => compile::guidance::safety_automaton(&b.restricted),
                    Part::Liveness => compile::guidance::liveness_automaton(&b.restricted),
                    _ => b.restricted.clone(),
                };
                within(&d)?;
                out!(
                    "{}",
                    compile::guidance::sigma_output(&b.artifact, &d, &title, a.hoa)
                );
            }
            _ => {}
        }
    } else {
        out!("{}", inspect_text(&resolved, &t));
        if let Some(b) = &built {
            out!("{}", sigma_text(&b.artifact));
        }
    }
    if let Some(d) = refusal {
        render::to_stderr(&name, &source, &[d]);
        return Err(Failure::rejected());
    }
    Ok(())
}

/// The Σ_M lines of the human summary.
fn sigma_text(art: &crate::artifact::Artifact) -> String {
    let yn = |b: bool| if b { "yes" } else { "no" };
    let mut out = format!(
        "over Σ_M    {} states ({} label sets × 2^{} atom valuations)\n",
        art.automaton.states,
        art.sigma_m.len(),
        art.atoms.len()
    );
    out.push_str(&format!(
        "stutter     env-relative: {}, classic: {}\n",
        yn(art.stutter.invariant_env),
        match art.stutter.invariant_classic {
            Some(b) => yn(b),
            None => "not decided (translated over Σ_M only)",
        }
    ));
    if let Some(c) = &art.stutter.counterexample {
        out.push_str(&format!(
            "            state {} on {{{}}}: {}\n",
            c.state,
            c.labels.join(", "),
            c.explanation
        ));
    }
    match (&art.analysis.safety, &art.analysis.liveness) {
        (Some(s), Some(l)) => out.push_str(&format!("safety      {s}\nliveness    {l}\n")),
        _ => out.push_str(
            "split       no syntactic safety/liveness split (see --part safety|liveness)\n",
        ),
    }
    out
}

/// `hint2c inspect ARTIFACT`.
fn inspect_artifact(a: &InspectArgs, name: &str, text: &str) -> Result<(), Failure> {
    let art = crate::artifact::Artifact::from_json(text)
        .map_err(|e| Failure::usage(format!("artifact `{name}`: {e}")))?;
    if a.json {
        let v = json!({
            "format": art.format,
            "version": art.version,
            "formula": art.analysis.formula,
            "labels": art.labels,
            "atoms": art.atoms.iter().map(|x| json!({"name": x.name, "predicate": x.text})).collect::<Vec<_>>(),
            "sigma_m": art.sigma_m.len(),
            "states": art.automaton.states,
            "initial": art.automaton.initial,
            "accepting": art.automaton.accepting,
            "potentials": art.potentials,
            "gamma": art.gamma,
            "stutter_invariant_env": art.stutter.invariant_env,
            "stutter_invariant_hi": art.stutter.invariant_hi,
            "stutter_invariant_classic": art.stutter.invariant_classic,
            "stutter_counterexample": art.stutter.counterexample,
            "syntactic_class": art.analysis.syntactic_class,
            "semantic_class": art.analysis.semantic_class,
            "safety": art.analysis.safety,
            "liveness": art.analysis.liveness,
            "liveness_atoms": art.low_level.liveness_atoms,
            "warnings": art.analysis.warnings,
        });
        outln!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        return Ok(());
    }
    let d = compile::guidance::artifact_dba(&art);
    if a.hoa || a.dot {
        let d = match a.part {
            Part::Safety => compile::guidance::safety_automaton(&d),
            Part::Liveness => compile::guidance::liveness_automaton(&d),
            _ => d,
        };
        out!(
            "{}",
            compile::guidance::sigma_output(&art, &d, &art.analysis.formula, a.hoa)
        );
        return Ok(());
    }
    let mut out = format!(
        "artifact    {} v{} ({})\n",
        art.format, art.version, art.source.compiler
    );
    out.push_str(&format!("formula     {}\n", art.analysis.formula));
    out.push_str(&format!("labels      {}\n", art.labels.join(", ")));
    for (k, at) in art.atoms.iter().enumerate() {
        let head = if k == 0 {
            "low-level   "
        } else {
            "            "
        };
        out.push_str(&format!("{head}{} := {}\n", at.name, at.text));
    }
    out.push_str(&format!(
        "classes     syntactic {}, semantic {}\n",
        art.analysis.syntactic_class, art.analysis.semantic_class
    ));
    out.push_str(&format!(
        "accepting   {:?} of {} states, initial {}\n",
        art.automaton.accepting, art.automaton.states, art.automaton.initial
    ));
    let pots: Vec<String> = art.potentials.iter().map(|v| format!("{v:.3}")).collect();
    out.push_str(&format!(
        "potentials  [{}] (γ = {})\n",
        pots.join(", "),
        art.gamma
    ));
    out.push_str(&sigma_text(&art));
    out!("{out}");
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
    use crate::automata::labels::{letters_to_formula, valuations_to_formula};
    let mut edges = Vec::new();
    let every = dba.reads_every_valuation();
    for q in 0..dba.num_states() {
        if every {
            for (d, set) in dba.edge_sets(q) {
                edges
                    .push(json!({"src": q, "dst": d, "label": letters_to_formula(&set, &dba.aps)}));
            }
        } else {
            // Over the feasible letters only: each label lists its valuations.
            for (d, idx) in dba.edges_by_successor(q) {
                let vals: Vec<u64> = idx.iter().map(|&i| dba.letters[i]).collect();
                edges.push(
                    json!({"src": q, "dst": d, "label": valuations_to_formula(&vals, &dba.aps)}),
                );
            }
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
        "translated_over": if t.feasible_only { "sigma_m" } else { "2^ap" },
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
        "semantic    {} ({}){}\n",
        t.semantic_class.letter(),
        t.semantic_class.name(),
        if t.feasible_only {
            ", over the env's feasible letters"
        } else {
            ""
        }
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

/// The columns `hint2c bench` reads from a bench table (results.csv; the
/// others are ignored).
#[derive(serde::Deserialize)]
struct BenchIn {
    index: String,
    formula: String,
    sem_class: String,
    ref_states: String,
    time_ms: String,
    wall_ms: String,
}

/// One line of `hint2c bench`'s output.
#[derive(serde::Serialize)]
struct BenchOut<'a> {
    index: &'a str,
    formula: &'a str,
    sem_class: &'a str,
    our_class: String,
    states: Option<usize>,
    ref_states: usize,
    time_ms: String,
    spot_time_ms: &'a str,
    spot_wall_ms: &'a str,
}

fn bench(a: BenchArgs) -> Result<(), Failure> {
    if let Some(family) = &a.family {
        return bench_family(&a, family);
    }
    let text = read_file(&a.table, "bench table")?;
    let table = a.table.display().to_string();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let opts = TranslateOptions {
        max_states: a.max_states,
        ..Default::default()
    };
    let mut writer = csv::Writer::from_writer(Vec::new());
    let (mut ours, mut spot, mut le, mut compared) = (Vec::new(), Vec::new(), 0usize, 0usize);
    for (k, row) in reader.deserialize::<BenchIn>().enumerate() {
        let row = row.map_err(|e| Failure::usage(format!("bench table `{table}`: {e}")))?;
        let formula = row.formula.as_str();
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
        let ref_states: usize = row.ref_states.parse().unwrap_or(0);
        if let Some(s) = states {
            compared += 1;
            le += usize::from(s <= ref_states + 1);
        }
        ours.push(med);
        spot.push(row.time_ms.parse::<f64>().unwrap_or(f64::NAN));
        writer
            .serialize(BenchOut {
                index: &row.index,
                formula,
                sem_class: &row.sem_class,
                our_class: class,
                states,
                ref_states,
                time_ms: format!("{med:.4}"),
                spot_time_ms: &row.time_ms,
                spot_wall_ms: &row.wall_ms,
            })
            .map_err(|e| Failure::usage(e.to_string()))?;
    }
    let out = String::from_utf8(
        writer
            .into_inner()
            .map_err(|e| Failure::usage(e.to_string()))?,
    )
    .map_err(|e| Failure::usage(e.to_string()))?;
    match &a.out {
        Some(p) => super::write_atomic(p, out.as_bytes())?,
        None => out!("{out}"),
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
