//! `hint2 eval`: an experiment (a `hint2-experiment` file) run spec by spec and
//! guide by guide on the same episodes, with the specs compiled in-process.
//!
//! This is CLI glue on both sides of the compiler/runtime boundary: it calls
//! the compiler's facade ([`crate::compile::compile`]) for the specs and the
//! runtime's episode loop ([`super::runtime::run_episodes`]) for the rollouts;
//! the runtime itself still knows only artifacts.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::runtime::{
    Batch, EngineArgs, RunArgs, RunResults, auto_max_steps, automaton_distance, check_output,
    load_bundle, options, outcome_colour, run_episodes, summarize,
};
use super::{Failure, out};
use crate::artifact::Artifact;
use crate::bundle::Bundle;
use crate::experiment::Experiment;
use crate::runtime::{Guide, Mode, Timings};
use crate::sim::World;

/// `hint2 eval EXPERIMENT`: an experiment file, with the command line's
/// overrides (`None`: the file's value).
pub(crate) struct EvalArgs {
    pub experiment: String,
    pub bundle: Option<PathBuf>,
    pub episodes: Option<usize>,
    pub seed: Option<u64>,
    pub guides: Option<String>,
    pub out: Option<PathBuf>,
    pub table: Option<PathBuf>,
    pub figure: Option<PathBuf>,
    pub engine: EngineArgs,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EvalRow {
    pub spec: String,
    pub distance: Option<usize>,
    pub max_steps: usize,
    pub guide: String,
    pub episodes: usize,
    pub satisfied: usize,
    pub violated: usize,
    pub undecided: usize,
    pub rate: f64,
    pub ci95: [f64; 2],
    pub mean_steps: f64,
    pub decision_ms: f64,
}

/// The experiment `name` names: a file path, or a name among
/// `specs/*/experiment.json` under `$HINT2_ROOT` or the current folder (never
/// the folder the binary was built in).
fn find_experiment(name: &str) -> Result<Experiment, Failure> {
    let p = Path::new(name);
    if p.extension().is_some_and(|x| x == "json") || p.is_file() {
        return Experiment::load(p).map_err(Failure::usage);
    }
    let root = std::env::var_os("HINT2_ROOT").map_or_else(|| PathBuf::from("."), PathBuf::from);
    Experiment::find(&root, name).map_err(Failure::usage)
}

/// The experiment with the command line's overrides applied and checked.
fn eval_plan(a: &EvalArgs) -> Result<Experiment, Failure> {
    let mut x = find_experiment(&a.experiment)?;
    if let Some(b) = &a.bundle {
        x.bundle = b.clone();
    }
    if let Some(n) = a.episodes {
        x.episodes = n;
    }
    if let Some(s) = a.seed {
        x.seed = s;
    }
    if let Some(g) = &a.guides {
        x.guides = g
            .split(',')
            .map(str::trim)
            .filter(|g| !g.is_empty())
            .map(str::to_string)
            .collect();
        for g in &x.guides {
            if Guide::parse(g).is_none() {
                return Err(Failure::usage(format!(
                    "--guides: `{g}` is not hint2, none or stl-gpc"
                )));
            }
        }
        if x.guides.is_empty() {
            return Err(Failure::usage("--guides: name at least one guide"));
        }
    }
    for (flag, over, p) in [
        ("--out", &a.out, &mut x.outputs.json),
        ("--table", &a.table, &mut x.outputs.table),
        ("--figure", &a.figure, &mut x.outputs.figure),
    ] {
        if let Some(o) = over {
            *p = o.clone();
        }
        check_output(flag, p)?;
    }
    Ok(x)
}

/// One row of an evaluation: a spec under a guide.
fn eval_row(
    name: &str,
    artifact: &Artifact,
    max_steps: usize,
    r: &RunResults,
    timings: Timings,
) -> EvalRow {
    EvalRow {
        spec: name.to_string(),
        distance: automaton_distance(artifact),
        max_steps,
        guide: r.guide.clone(),
        episodes: r.episodes,
        satisfied: r.satisfied,
        violated: r.violated,
        undecided: r.undecided,
        rate: r.rate,
        ci95: r.ci95,
        mean_steps: r.mean_steps,
        decision_ms: if timings.decisions == 0 {
            0.0
        } else {
            1000.0 * (timings.sampling + timings.scoring + timings.low_level)
                / timings.decisions as f64
        },
    }
}

/// The Markdown table: a line per spec, a column per guide.
fn eval_table(x: &Experiment, rows: &[EvalRow]) -> String {
    let mut md = String::from("| spec | automaton distance | step limit |");
    for g in &x.guides {
        md += &format!(" {g} |");
    }
    md += "\n|---|---:|---:|";
    for _ in &x.guides {
        md += "---|";
    }
    md += "\n";
    for s in &x.specs {
        let rs: Vec<&EvalRow> = rows.iter().filter(|r| r.spec == s.name).collect();
        let d = rs
            .first()
            .and_then(|r| r.distance)
            .map_or("–".into(), |d| d.to_string());
        md += &format!(
            "| {} | {d} | {} |",
            s.name,
            rs.first().map_or(0, |r| r.max_steps)
        );
        for r in rs {
            md += &format!(" {}/{} ({:.0}%) |", r.satisfied, r.episodes, 100.0 * r.rate);
        }
        md += "\n";
    }
    md
}

/// The bar chart: satisfaction per spec (its label on the axis), a series per
/// guide.
fn eval_figure(x: &Experiment, rows: &[EvalRow]) -> String {
    let colours = ["#1f77b4", "#7f7f7f", "#d62728"];
    let series: Vec<(String, Vec<f64>, &str)> = x
        .guides
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let rates = x
                .specs
                .iter()
                .map(|s| {
                    rows.iter()
                        .find(|r| r.spec == s.name && &r.guide == g)
                        .map_or(0.0, |r| r.rate)
                })
                .collect();
            (g.clone(), rates, colours[k % colours.len()])
        })
        .collect();
    let cats: Vec<String> = x.specs.iter().map(|s| s.label.clone()).collect();
    let title = x.title.replace("{episodes}", &x.episodes.to_string());
    crate::plot::rates_svg(&title, &cats, &series)
}

/// Refuses outputs that are an input or one another.
fn check_eval_outputs(x: &Experiment, bundle: &Bundle) -> Result<(), Failure> {
    let mut inputs = bundle.files();
    inputs.push(x.path.clone());
    inputs.push(x.env_file.clone());
    inputs.extend(x.specs.iter().map(|s| s.file.clone()));
    super::refuse_outputs(
        &[
            ("--out", x.outputs.json.as_path()),
            ("--table", x.outputs.table.as_path()),
            ("--figure", x.outputs.figure.as_path()),
        ],
        &inputs,
    )
}

/// Every spec of the experiment compiled in-process against its env and
/// checked against the bundle, before any episode runs.
fn compile_experiment(
    x: &Experiment,
    world: &World,
    bundle: &Bundle,
) -> Result<Vec<Artifact>, Failure> {
    let (env, env_text) = super::load_env_with_text(&x.env_file)?;
    let mut out = Vec::new();
    for s in &x.specs {
        if s.map && !matches!(world, World::Toy) {
            return Err(Failure::usage(format!(
                "experiment `{}`: spec `{}`: maps are drawn for toy-squares only",
                x.path.display(),
                s.name
            )));
        }
        world
            .check_feasible(&s.feasible)
            .map_err(|e| Failure::usage(format!("spec `{}`: {e}", s.name)))?;
        let source = super::read_file(&s.file, "spec")?;
        let c = crate::compile::compile(
            &source,
            Some((&env, &env_text)),
            crate::compile::CompileOptions::default(),
        )
        .map_err(|d| {
            crate::diagnostic::render::to_stderr(&s.file.display().to_string(), &source, &d);
            Failure::usage(format!("spec `{}` does not compile", s.name))
        })?;
        bundle
            .check_artifact(&c.artifact)
            .map_err(|e| Failure::usage(format!("{}: {e}", s.name)))?;
        out.push(c.artifact);
    }
    Ok(out)
}

/// One (spec, guide) cell of an experiment: its episodes through the episode
/// loop of `hint2 run` (the runtime's defaults, the spec's default step
/// limit), and the map of the first 20 where the spec asks for one.
fn eval_cell(
    x: &Experiment,
    s: &crate::experiment::Spec,
    guide: &str,
    artifact: &Artifact,
    ctx: (&World, &Bundle, EngineArgs),
) -> Result<EvalRow, Failure> {
    let (world, bundle, engine) = ctx;
    let max_steps = auto_max_steps(artifact, world.steps_per_distance());
    let run_args = RunArgs {
        artifact: s.file.clone(),
        bundle: x.bundle.clone(),
        episodes: x.episodes,
        seed: x.seed,
        guide: Guide::parse(guide).expect("checked on load"),
        mode: Mode::Select,
        candidates: crate::runtime::DEFAULT_CANDIDATES,
        sampler: None,
        denoise_steps: None,
        safety_steps: crate::runtime::DEFAULT_SAFETY_STEPS,
        no_denoise_safety: false,
        max_steps: Some(max_steps),
        out: None,
        plot: None,
        render: None,
        feasible: s.feasible.clone(),
        render_every: 8,
        quiet: false,
        engine,
    };
    let opts = options(&run_args, bundle)?;
    let label = format!("{:<8} {guide:<7}", s.name);
    let batch = Batch {
        episodes: x.episodes,
        seed: x.seed,
        max_steps,
        feasible: s.feasible.clone(),
    };
    let (eps, timings) = run_episodes(world, artifact, bundle, &opts, batch, &label, false)?;
    let r = summarize(&run_args, artifact, bundle, &eps, timings);
    if s.map {
        let trajs: Vec<(Vec<Vec<f64>>, [u8; 3])> = eps
            .iter()
            .take(20)
            .map(|(_, e)| (e.states.clone(), outcome_colour(e.outcome)))
            .collect();
        let png = x
            .outputs
            .figure
            .with_file_name(format!("{}-{}-{guide}.png", x.name, s.name));
        crate::plot::toy_squares(&trajs, 400)
            .write_png(&png)
            .map_err(|e| Failure::usage(format!("cannot write `{}`: {e}", png.display())))?;
    }
    Ok(eval_row(&s.name, artifact, max_steps, &r, timings))
}

/// The JSON rows, the Markdown table (also printed) and the figure.
fn write_eval_outputs(x: &Experiment, rows: &[EvalRow]) -> Result<(), Failure> {
    let doc = serde_json::json!({
        "experiment": x.name,
        "command": format!(
            "hint2 eval {} --episodes {} --seed {} --guides {}",
            x.name,
            x.episodes,
            x.seed,
            x.guides.join(",")
        ),
        "bundle": x.bundle.display().to_string(),
        "rows": rows,
    });
    let mut text = serde_json::to_string_pretty(&doc).map_err(|e| Failure::usage(e.to_string()))?;
    text.push('\n');
    super::write_atomic(&x.outputs.json, text.as_bytes())?;
    let md = eval_table(x, rows);
    super::write_atomic(&x.outputs.table, md.as_bytes())?;
    super::write_atomic(&x.outputs.figure, eval_figure(x, rows).as_bytes())?;
    out!("{md}");
    eprintln!(
        "wrote {}, {} and {}",
        x.outputs.json.display(),
        x.outputs.table.display(),
        x.outputs.figure.display()
    );
    Ok(())
}

/// `hint2 eval`: every spec of an experiment under every guide on the same
/// episodes (episode k uses seed + k); the specs are compiled in-process.
pub(crate) fn eval(a: EvalArgs) -> Result<(), Failure> {
    let x = eval_plan(&a)?;
    let bundle = load_bundle(&x.bundle, a.engine)?;
    check_eval_outputs(&x, &bundle)?;
    let world = World::new(&bundle.manifest.env_id).map_err(Failure::usage)?;
    let compiled = compile_experiment(&x, &world, &bundle)?;
    let mut rows = Vec::new();
    for (s, artifact) in x.specs.iter().zip(&compiled) {
        for g in &x.guides {
            rows.push(eval_cell(&x, s, g, artifact, (&world, &bundle, a.engine))?);
        }
    }
    write_eval_outputs(&x, &rows)
}
