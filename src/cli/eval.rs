//! `hint2 eval`: an experiment (a `hint2-experiment` file) run as a grid of
//! (spec, guide, episode) items on the same resets, whole or as shards, and
//! `hint2 eval merge`, which combines shards into the files a whole run
//! writes.
//!
//! This is CLI glue on both sides of the compiler/runtime boundary: it calls
//! the compiler's facade ([`crate::compile::compile`]) for the specs and the
//! runtime's [`World::run_episode`] for the rollouts; the runtime itself
//! still knows only artifacts.
//!
//! Invariants:
//! - **Every output but the timings is a function of the plan and the
//!   episode records alone**, and a record depends on its (spec, guide,
//!   episode) item only (episode k starts from seed + k, and its noise is the
//!   seed's), so a whole run and the merge of any sharding of it write the
//!   same bytes. Decision times are wall times: they go to the timings file
//!   only.
//! - Item j of the grid (specs in order, each spec's guides in order, then
//!   episodes) belongs to shard `j mod N + 1` of N: round robin, so every
//!   shard gets a share of every cell.
//! - A shard file carries the plan and its fingerprint (the plan, the
//!   compiled artifacts, the bundle's manifest and the goals file hashed);
//!   merge refuses shards of different plans, a shard twice, a missing
//!   shard, or a shard whose records are not its slice.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::runtime::{EngineArgs, Tally, auto_max_steps, automaton_distance, load_bundle};
use super::{Failure, out};
use crate::artifact::Artifact;
use crate::bundle::Bundle;
use crate::experiment::{Chart, Experiment, Group, Outputs};
use crate::runtime::episode::Outcome;
use crate::runtime::{ControlOptions, Controller, Guide};
use crate::sim::{EpisodeSetup, World};

pub const SHARD_FORMAT: &str = "hint2-eval-shard";
pub const SHARD_VERSION: u64 = 1;

/// Largest shard file merge reads.
const MAX_SHARD_BYTES: u64 = 256 << 20;

/// Episodes of a map spec whose trajectories are kept (and drawn).
const MAP_EPISODES: usize = 20;

/// `--shard I/N`: the I-th (1-based) of N slices of the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// Most shards of one run.
pub const MAX_SHARDS: usize = 100_000;

impl Shard {
    /// Parses `I/N` with 1 ≤ I ≤ N ≤ [`MAX_SHARDS`].
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || format!("`{s}`: expected I/N with 1 ≤ I ≤ N ≤ {MAX_SHARDS}, e.g. 3/16");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if index == 0 || index > count || count > MAX_SHARDS {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Does grid item `j` belong to this shard?
    pub fn owns(&self, j: usize) -> bool {
        j % self.count + 1 == self.index
    }

    /// The shard's file name in its folder (`shard-03-of-16.json`).
    pub fn file_name(&self) -> String {
        let w = self.count.to_string().len();
        format!("shard-{:0w$}-of-{}.json", self.index, self.count)
    }
}

/// `hint2 eval EXPERIMENT`: an experiment file, with the command line's
/// overrides (`None`: the file's value).
pub(crate) struct EvalArgs {
    pub experiment: String,
    pub bundle: Option<PathBuf>,
    pub episodes: Option<usize>,
    pub seed: Option<u64>,
    pub guides: Option<String>,
    pub specs: Option<String>,
    pub outputs: OutputArgs,
    pub shard: Option<Shard>,
    pub shard_dir: Option<PathBuf>,
    pub engine: EngineArgs,
}

/// `hint2 eval merge DIR...`.
pub(crate) struct MergeArgs {
    pub inputs: Vec<PathBuf>,
    pub outputs: OutputArgs,
}

/// Where a run's (or a merge's) files go, overriding the experiment's.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct OutputArgs {
    /// The JSON results (default: the experiment's).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The Markdown tables (default: the experiment's).
    #[arg(long)]
    pub table: Option<PathBuf>,
    /// The SVG figure, where the run draws one (default: the experiment's).
    #[arg(long)]
    pub figure: Option<PathBuf>,
    /// The decision-time statistics (default: the JSON's path, .timings.json).
    #[arg(long)]
    pub timings: Option<PathBuf>,
    /// The folder of the film strips (default: the experiment's, if any).
    #[arg(long)]
    pub strips: Option<PathBuf>,
}

impl OutputArgs {
    /// Applies the overrides to a plan's outputs and figures (`--figure`
    /// only where there is one figure; `--out` moves the default timings
    /// file with it).
    fn apply(&self, o: &mut Outputs, groups: &mut [Group]) -> Result<(), Failure> {
        if let Some(p) = &self.out {
            o.json = p.clone();
            if self.timings.is_none() {
                o.timings = p.with_extension("timings.json");
            }
        }
        if let Some(p) = &self.table {
            o.table = p.clone();
        }
        if let Some(p) = &self.timings {
            o.timings = p.clone();
        }
        if let Some(d) = &self.strips {
            o.strips = Some(d.clone());
        }
        if let Some(f) = &self.figure {
            set_figure(groups, f)?;
        }
        Ok(())
    }
}

/// What a run does, resolved: written into every shard, so merge needs
/// nothing else.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub experiment: String,
    /// The command line that gives these results (without `--shard`).
    pub command: String,
    pub bundle: String,
    pub env: String,
    pub episodes: usize,
    pub seed: u64,
    /// The groups with the guides their specs run under.
    pub groups: Vec<Group>,
    pub specs: Vec<SpecPlan>,
    pub outputs: Outputs,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpecPlan {
    pub name: String,
    pub label: String,
    pub group: String,
    pub guides: Vec<String>,
    pub feasible: Vec<String>,
    pub goal: Option<String>,
    /// The safety margin ε, where the spec sets one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<f64>,
    pub distance: Option<usize>,
    pub max_steps: usize,
    pub map: bool,
    /// Has low-level (STL) atoms: its violations are safety violations.
    pub safety: bool,
    /// sha256 of the compiled artifact's JSON.
    pub artifact_sha256: String,
}

/// One episode's result: all a whole run's outputs are made of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Index into the plan's specs.
    pub spec: usize,
    /// Index into that spec's guides.
    pub guide: usize,
    pub episode: usize,
    pub seed: u64,
    pub outcome: Outcome,
    pub steps: usize,
    pub decisions: usize,
    /// The label sets the episode went through (repeats merged, the empty
    /// set left out), each as its labels joined by `&`.
    pub events: Vec<String>,
    /// The trajectory, for the first episodes of a map spec.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub states: Vec<Vec<f64>>,
    /// The actions and the last state, for the episodes a film strip shows.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub actions: Vec<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub last_state: Vec<f64>,
    /// Wall time of each decision (ms): the timings file only.
    pub decision_ms: Vec<f64>,
}

/// A shard file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShardFile {
    format: String,
    version: u64,
    fingerprint: String,
    shard: Shard,
    plan: Plan,
    records: Vec<Record>,
}

/// One (spec, guide) cell of the results.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EvalRow {
    pub spec: String,
    pub group: String,
    pub distance: Option<usize>,
    pub max_steps: usize,
    pub guide: String,
    #[serde(flatten)]
    pub outcomes: Tally,
    pub per_episode: Vec<EpisodeOutcome>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EpisodeOutcome {
    pub seed: u64,
    pub outcome: Outcome,
    pub steps: usize,
    pub events: Vec<String>,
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

/// A comma-separated list of names (empty entries dropped).
fn names(s: &str) -> Vec<String> {
    s.split(',')
        .map(str::trim)
        .filter(|g| !g.is_empty())
        .map(str::to_string)
        .collect()
}

/// The experiment with the command line's overrides and filters applied:
/// `--specs` keeps the specs (or groups) named, `--guides` the guides named.
fn eval_plan(a: &EvalArgs) -> Result<(Experiment, String), Failure> {
    let mut x = find_experiment(&a.experiment)?;
    let mut command = format!("hint2 eval {}", x.name);
    if let Some(b) = &a.bundle {
        x.bundle = b.clone();
        command += &format!(" --bundle {}", b.display());
    }
    if let Some(n) = a.episodes {
        x.episodes = n;
    }
    if let Some(s) = a.seed {
        x.seed = s;
    }
    command += &format!(" --episodes {} --seed {}", x.episodes, x.seed);
    if let Some(s) = &a.specs {
        let want = names(s);
        if want.is_empty() {
            return Err(Failure::usage("--specs: name at least one spec or group"));
        }
        for w in &want {
            if !x.specs.iter().any(|s| &s.name == w || &s.group == w) {
                return Err(Failure::usage(format!(
                    "--specs: `{w}` is not a spec or group of `{}` (specs: {})",
                    x.name,
                    x.specs
                        .iter()
                        .map(|s| s.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        x.specs
            .retain(|s| want.contains(&s.name) || want.contains(&s.group));
        command += &format!(" --specs {}", want.join(","));
    }
    if let Some(g) = &a.guides {
        let want = names(g);
        if want.is_empty() {
            return Err(Failure::usage("--guides: name at least one guide"));
        }
        for g in &want {
            if !crate::experiment::GUIDES.contains(&g.as_str()) {
                return Err(Failure::usage(format!(
                    "--guides: `{g}` is not one of {}",
                    crate::experiment::GUIDES.join(", ")
                )));
            }
            if !x.specs.iter().any(|s| s.guides.contains(g)) {
                return Err(Failure::usage(format!(
                    "--guides: no spec of the experiment runs under `{g}`"
                )));
            }
        }
        for s in &mut x.specs {
            s.guides.retain(|g| want.contains(g));
        }
        x.specs.retain(|s| !s.guides.is_empty());
        command += &format!(" --guides {}", want.join(","));
    }
    x.groups
        .retain(|g| x.specs.iter().any(|s| s.group == g.name));
    a.outputs.apply(&mut x.outputs, &mut x.groups)?;
    Ok((x, command))
}

/// `--figure` for the one group there is (several need the experiment
/// file's figures).
fn set_figure(groups: &mut [Group], f: &Path) -> Result<(), Failure> {
    match groups {
        [g] => {
            g.figure = f.to_path_buf();
            Ok(())
        }
        _ => Err(Failure::usage(format!(
            "--figure: this run draws {} figures (one per group); set them in the experiment file",
            groups.len()
        ))),
    }
}

/// Every output path of a plan, with its flag: checked before any work.
fn output_paths(p: &Plan) -> Vec<(&'static str, PathBuf)> {
    let mut v = vec![
        ("--out", p.outputs.json.clone()),
        ("--table", p.outputs.table.clone()),
        ("--timings", p.outputs.timings.clone()),
    ];
    for g in &p.groups {
        v.push(("--figure", g.figure.clone()));
    }
    v
}

/// Refuses outputs whose folder is missing, that are an input, or that are
/// one another.
fn check_outputs(outs: &[(&'static str, PathBuf)], inputs: &[PathBuf]) -> Result<(), Failure> {
    for (flag, p) in outs {
        super::runtime::check_output(flag, p)?;
    }
    let pairs: Vec<(&str, &Path)> = outs.iter().map(|(f, p)| (*f, p.as_path())).collect();
    super::refuse_outputs(&pairs, inputs)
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

/// The control options of an experiment guide on this bundle (the runtime's
/// defaults; `hint2-no-lo` is hint2 without low-level guidance).
fn guide_options(guide: &str, bundle: &Bundle) -> ControlOptions {
    let runtime_guide = match guide {
        "hint2-no-lo" => Guide::Hint2,
        g => Guide::parse(g).expect("checked on load"),
    };
    let mut o = ControlOptions::new(runtime_guide, bundle);
    if guide == "hint2-no-lo" {
        o.safety_steps = 0;
        o.denoise_safety = false;
    }
    o
}

/// Everything the episodes of one (spec, guide) cell need.
struct Cell {
    opts: ControlOptions,
    goal: Option<super::runtime::NamedGoal>,
}

/// A loaded experiment ready to run: the plan, its fingerprint, and per
/// spec the artifact and per guide the cell.
struct Prepared {
    plan: Plan,
    fingerprint: String,
    artifacts: Vec<Artifact>,
    cells: Vec<Vec<Cell>>,
    world: World,
    bundle: Bundle,
}

fn prepare(a: &EvalArgs) -> Result<Prepared, Failure> {
    let (x, command) = eval_plan(a)?;
    let bundle = load_bundle(&x.bundle, a.engine)?;
    let world = World::new(&bundle.manifest.env_id).map_err(Failure::usage)?;
    let artifacts = compile_experiment(&x, &world, &bundle)?;
    let goals = match &x.goals {
        Some(p)
            if x.specs
                .iter()
                .any(|s| s.guides.iter().any(|g| g == "dynaguide")) =>
        {
            Some((p.clone(), super::runtime::read_goals(p, &bundle)?))
        }
        _ => None,
    };
    let goals = goals.as_ref().map(|(p, f)| (p.as_path(), f));
    let (cells, specs) = prepare_cells(&x, &world, &bundle, &artifacts, goals)?;
    let plan = Plan {
        experiment: x.name.clone(),
        command,
        bundle: x.bundle.display().to_string(),
        env: bundle.manifest.env_id.clone(),
        episodes: x.episodes,
        seed: x.seed,
        groups: group_plans(&x),
        specs,
        outputs: x.outputs.clone(),
    };
    check_run_outputs(a, &x, &plan, &bundle)?;
    let fingerprint = fingerprint(&plan, &bundle, goals.map(|(_, f)| f))?;
    Ok(Prepared {
        plan,
        fingerprint,
        artifacts,
        cells,
        world,
        bundle,
    })
}

/// Per spec, the cell of each guide (options checked against the bundle,
/// the goal loaded) and the spec's plan.
fn prepare_cells(
    x: &Experiment,
    world: &World,
    bundle: &Bundle,
    artifacts: &[Artifact],
    goals: Option<(&Path, &crate::runtime::goal::GoalFile)>,
) -> Result<(Vec<Vec<Cell>>, Vec<SpecPlan>), Failure> {
    let mut cells = Vec::new();
    let mut specs = Vec::new();
    for (s, art) in x.specs.iter().zip(artifacts) {
        let mut row = Vec::new();
        for g in &s.guides {
            let mut opts = guide_options(g, bundle);
            if let Some(e) = s.epsilon {
                opts.epsilon = e;
            }
            Controller::check_engines(bundle, art, &opts)?;
            let goal = if opts.guide.needs_goal() {
                let goals = goals.filter(|_| opts.guide == Guide::Dynaguide);
                super::runtime::load_goal(world, opts.guide, s.goal.as_deref(), goals).map_err(
                    |f| {
                        Failure::usage(format!(
                            "spec `{}`, {g}: {}",
                            s.name,
                            f.message.unwrap_or_default()
                        ))
                    },
                )?
            } else {
                None
            };
            row.push(Cell { opts, goal });
        }
        cells.push(row);
        let json = art.to_json();
        specs.push(SpecPlan {
            name: s.name.clone(),
            label: s.label.clone(),
            group: s.group.clone(),
            guides: s.guides.clone(),
            feasible: s.feasible.clone(),
            goal: s.goal.clone(),
            epsilon: s.epsilon,
            distance: automaton_distance(art),
            max_steps: auto_max_steps(art, world.steps_per_distance()),
            map: s.map,
            safety: !art.atoms.is_empty(),
            artifact_sha256: crate::fsutil::sha256_hex(json.as_bytes()),
        });
    }
    Ok((cells, specs))
}

/// The outputs of a run checked before any episode: a shard's file, or
/// every output of a whole run (folders exist, none is an input or another).
fn check_run_outputs(
    a: &EvalArgs,
    x: &Experiment,
    plan: &Plan,
    bundle: &Bundle,
) -> Result<(), Failure> {
    let mut inputs = bundle.files();
    inputs.push(x.path.clone());
    inputs.push(x.env_file.clone());
    inputs.extend(x.specs.iter().map(|s| s.file.clone()));
    inputs.extend(x.goals.clone());
    match (a.shard, &a.shard_dir) {
        (Some(sh), Some(dir)) => {
            if !dir.is_dir() {
                return Err(Failure::usage(format!(
                    "--shard-dir `{}` is not a folder",
                    dir.display()
                )));
            }
            check_outputs(&[("--shard-dir", dir.join(sh.file_name()))], &inputs)?;
        }
        (Some(_), None) => {
            return Err(Failure::usage(
                "--shard I/N needs --shard-dir DIR (where the shard file goes)",
            ));
        }
        (None, Some(_)) => {
            return Err(Failure::usage("--shard-dir is for --shard I/N runs"));
        }
        (None, None) => check_outputs(&output_paths(plan), &inputs)?,
    }
    if let Some(d) = &plan.outputs.strips
        && d.exists()
        && !d.is_dir()
    {
        return Err(Failure::usage(format!(
            "outputs.strips `{}` exists and is not a folder",
            d.display()
        )));
    }
    Ok(())
}

/// The groups of a plan: each with the guides its specs run under (the
/// group's own, in its order, then any a spec adds, by name).
fn group_plans(x: &Experiment) -> Vec<Group> {
    x.groups
        .iter()
        .map(|g| {
            let specs: Vec<&crate::experiment::Spec> =
                x.specs.iter().filter(|s| s.group == g.name).collect();
            let mut guides: Vec<String> = g
                .guides
                .iter()
                .filter(|guide| specs.iter().any(|s| s.guides.contains(guide)))
                .cloned()
                .collect();
            let extra: std::collections::BTreeSet<&String> = specs
                .iter()
                .flat_map(|s| s.guides.iter())
                .filter(|guide| !g.guides.contains(guide))
                .collect();
            guides.extend(extra.into_iter().cloned());
            Group {
                guides,
                ..g.clone()
            }
        })
        .collect()
}

/// The hash that tells shards of one run: the plan without its outputs,
/// the bundle's manifest and the goals.
fn fingerprint(
    plan: &Plan,
    bundle: &Bundle,
    goals: Option<&crate::runtime::goal::GoalFile>,
) -> Result<String, Failure> {
    let manifest =
        serde_json::to_string(&bundle.manifest).map_err(|e| Failure::usage(e.to_string()))?;
    let goals = goals
        .map(serde_json::to_string)
        .transpose()
        .map_err(|e| Failure::usage(e.to_string()))?;
    let doc = serde_json::json!({
        "experiment": plan.experiment,
        "command": plan.command,
        "env": plan.env,
        "episodes": plan.episodes,
        "seed": plan.seed,
        "specs": plan.specs,
        "manifest_sha256": crate::fsutil::sha256_hex(manifest.as_bytes()),
        "goals_sha256": goals.map(|g| crate::fsutil::sha256_hex(g.as_bytes())),
    });
    Ok(crate::fsutil::sha256_hex(doc.to_string().as_bytes()))
}

/// The grid's items in order: (spec, guide index, episode).
fn grid(plan: &Plan) -> Vec<(usize, usize, usize)> {
    let mut v = Vec::new();
    for (i, s) in plan.specs.iter().enumerate() {
        for g in 0..s.guides.len() {
            for k in 0..plan.episodes {
                v.push((i, g, k));
            }
        }
    }
    v
}

/// Runs the items of the grid that `shard` owns (all without one).
fn run_items(p: &Prepared, shard: Option<Shard>) -> Result<Vec<Record>, Failure> {
    let items: Vec<(usize, usize, usize)> = grid(&p.plan)
        .into_iter()
        .enumerate()
        .filter(|(j, _)| shard.is_none_or(|s| s.owns(*j)))
        .map(|(_, it)| it)
        .collect();
    let tty = std::io::stderr().is_terminal();
    let total = items.len();
    let mut records = Vec::with_capacity(total);
    let mut last_cell = None;
    let mut satisfied = 0;
    for (done, &(i, g, k)) in items.iter().enumerate() {
        let s = &p.plan.specs[i];
        let cell = &p.cells[i][g];
        let seed = p.plan.seed.wrapping_add(k as u64);
        let setup = EpisodeSetup {
            seed,
            max_steps: s.max_steps,
            feasible: &s.feasible,
            goal: cell
                .goal
                .as_ref()
                .map(|(b, st)| (b.as_str(), st.as_slice())),
        };
        let (ep, t) = p
            .world
            .run_episode(&p.bundle, &p.artifacts[i], &cell.opts, &setup)
            .map_err(|e| {
                Failure::usage(format!(
                    "spec `{}`, guide {}, episode seed {seed}: {e}",
                    s.name, s.guides[g]
                ))
            })?;
        if last_cell != Some((i, g)) {
            last_cell = Some((i, g));
            satisfied = 0;
        }
        satisfied += usize::from(ep.outcome == Outcome::Satisfied);
        let art = &p.artifacts[i];
        let strip = p.plan.outputs.strips.is_some()
            && k == 0
            && matches!(s.guides[g].as_str(), "hint2" | "none");
        records.push(Record {
            spec: i,
            guide: g,
            episode: k,
            seed,
            outcome: ep.outcome,
            steps: ep.steps,
            decisions: ep.decisions,
            events: ep
                .events()
                .into_iter()
                .map(|l| art.label_names(l).join("&"))
                .collect(),
            actions: if strip { ep.actions } else { Vec::new() },
            last_state: if strip {
                ep.states.last().cloned().unwrap_or_default()
            } else {
                Vec::new()
            },
            states: if s.map && k < MAP_EPISODES {
                ep.states
            } else {
                Vec::new()
            },
            decision_ms: t
                .per_decision
                .iter()
                .map(|x| (x * 1e6).round() / 1e3)
                .collect(),
        });
        let line = format!(
            "{:<12} {:<11} {}/{total} episodes; this cell {satisfied} satisfied",
            s.name,
            s.guides[g],
            done + 1
        );
        if tty {
            eprint!("\r{line}   ");
            if done + 1 == total {
                eprintln!();
            }
        } else if k + 1 == p.plan.episodes || (done + 1) % (total / 20).max(1) == 0 {
            // A line per cell and one per 5% of the run.
            eprintln!("{line}");
        }
    }
    Ok(records)
}

/// `hint2 eval`: the whole grid (every output), or one shard of it (the
/// shard file).
pub(crate) fn eval(a: EvalArgs) -> Result<(), Failure> {
    let p = prepare(&a)?;
    let records = run_items(&p, a.shard)?;
    match (a.shard, &a.shard_dir) {
        (Some(shard), Some(dir)) => {
            let f = ShardFile {
                format: SHARD_FORMAT.into(),
                version: SHARD_VERSION,
                fingerprint: p.fingerprint.clone(),
                shard,
                plan: p.plan.clone(),
                records,
            };
            let mut text = serde_json::to_string(&f).map_err(|e| Failure::usage(e.to_string()))?;
            text.push('\n');
            let path = dir.join(shard.file_name());
            super::write_atomic(&path, text.as_bytes())?;
            eprintln!(
                "wrote shard {}/{} ({} episodes) to {}",
                shard.index,
                shard.count,
                f.records.len(),
                path.display()
            );
            Ok(())
        }
        _ => write_outputs(&p.plan, &records),
    }
}

/// The shard files named by `inputs`: files, or folders whose
/// `shard-*-of-*.json` files are read.
fn shard_paths(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, Failure> {
    let mut out = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let rd = std::fs::read_dir(p)
                .map_err(|e| Failure::usage(format!("cannot read `{}`: {e}", p.display())))?;
            let mut found: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                        n.starts_with("shard-") && n.ends_with(".json") && n.contains("-of-")
                    })
                })
                .collect();
            if found.is_empty() {
                return Err(Failure::usage(format!(
                    "`{}` holds no shard files (shard-I-of-N.json)",
                    p.display()
                )));
            }
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    if out.is_empty() {
        return Err(Failure::usage(
            "eval merge: name the shard folders or files",
        ));
    }
    Ok(out)
}

fn read_shard(path: &Path) -> Result<ShardFile, Failure> {
    let text = super::read_file_limited(path, "shard file", MAX_SHARD_BYTES)?;
    let fail = |m: String| Failure::usage(format!("shard `{}`: {m}", path.display()));
    crate::header::parse(&text, SHARD_FORMAT, SHARD_VERSION).map_err(fail)
}

/// `hint2 eval merge`: the shards of one run combined into the files the
/// whole run writes.
pub(crate) fn merge(a: MergeArgs) -> Result<(), Failure> {
    let paths = shard_paths(&a.inputs)?;
    let mut shards: Vec<(PathBuf, ShardFile)> = Vec::new();
    for p in paths {
        let f = read_shard(&p)?;
        shards.push((p, f));
    }
    let (first_path, first) = &shards[0];
    let n = first.shard.count;
    let mut seen: BTreeMap<usize, &Path> = BTreeMap::new();
    for (p, f) in &shards {
        if f.fingerprint != first.fingerprint || f.plan != first.plan {
            return Err(Failure::usage(format!(
                "`{}` and `{}` are shards of different runs (`{}` vs `{}`)",
                first_path.display(),
                p.display(),
                first.plan.command,
                f.plan.command
            )));
        }
        if f.shard.count != n {
            return Err(Failure::usage(format!(
                "`{}` is a shard of {} and `{}` of {}",
                first_path.display(),
                n,
                p.display(),
                f.shard.count
            )));
        }
        if let Some(q) = seen.insert(f.shard.index, p) {
            return Err(Failure::usage(format!(
                "shard {}/{n} is given twice: `{}` and `{}`",
                f.shard.index,
                q.display(),
                p.display()
            )));
        }
    }
    let missing: Vec<String> = (1..=n)
        .filter(|i| !seen.contains_key(i))
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(Failure::usage(format!(
            "shards {} of {n} are missing",
            missing.join(", ")
        )));
    }
    let mut plan = first.plan.clone();
    let items = grid(&plan);
    let mut slots: Vec<Option<Record>> = vec![None; items.len()];
    let index: BTreeMap<(usize, usize, usize), usize> =
        items.iter().enumerate().map(|(j, &it)| (it, j)).collect();
    for (p, f) in &mut shards {
        for r in std::mem::take(&mut f.records) {
            let bad = |m: &str| {
                Failure::usage(format!(
                    "shard `{}`: the record of spec {}, guide {}, episode {} {m}",
                    p.display(),
                    r.spec,
                    r.guide,
                    r.episode
                ))
            };
            let &j = index
                .get(&(r.spec, r.guide, r.episode))
                .ok_or_else(|| bad("is not in the plan's grid"))?;
            if !f.shard.owns(j) {
                return Err(bad("belongs to another shard"));
            }
            if slots[j].is_some() {
                return Err(bad("is there twice"));
            }
            if r.seed != plan.seed.wrapping_add(r.episode as u64) {
                return Err(bad("has the wrong seed"));
            }
            slots[j] = Some(r);
        }
    }
    if let Some(j) = slots.iter().position(Option::is_none) {
        let (i, g, k) = items[j];
        return Err(Failure::usage(format!(
            "shard {}/{n} lacks the episode {k} of spec `{}` under {}",
            j % n + 1,
            plan.specs[i].name,
            plan.specs[i].guides[g]
        )));
    }
    a.outputs.apply(&mut plan.outputs, &mut plan.groups)?;
    let inputs: Vec<PathBuf> = shards.iter().map(|(p, _)| p.clone()).collect();
    check_outputs(&output_paths(&plan), &inputs)?;
    let records: Vec<Record> = slots.into_iter().map(|r| r.expect("checked")).collect();
    write_outputs(&plan, &records)
}

/// The results rows, one per (spec, guide), in plan order.
fn eval_rows(plan: &Plan, records: &[Record]) -> Vec<EvalRow> {
    let mut rows = Vec::new();
    for (i, s) in plan.specs.iter().enumerate() {
        for (g, guide) in s.guides.iter().enumerate() {
            let rs: Vec<&Record> = records
                .iter()
                .filter(|r| r.spec == i && r.guide == g)
                .collect();
            rows.push(EvalRow {
                spec: s.name.clone(),
                group: s.group.clone(),
                distance: s.distance,
                max_steps: s.max_steps,
                guide: guide.clone(),
                outcomes: Tally::of(rs.iter().map(|r| (r.outcome, r.steps))),
                per_episode: rs
                    .iter()
                    .map(|r| EpisodeOutcome {
                        seed: r.seed,
                        outcome: r.outcome,
                        steps: r.steps,
                        events: r.events.clone(),
                    })
                    .collect(),
            });
        }
    }
    rows
}

/// The mean rate of `guide` over the group's specs, if it ran all of them.
fn group_average(plan: &Plan, rows: &[EvalRow], group: &str, guide: &str) -> Option<f64> {
    let specs: Vec<&SpecPlan> = plan.specs.iter().filter(|s| s.group == group).collect();
    let rates: Vec<f64> = specs
        .iter()
        .filter_map(|s| {
            rows.iter()
                .find(|r| r.spec == s.name && r.guide == guide)
                .map(|r| r.outcomes.rate)
        })
        .collect();
    (rates.len() == specs.len() && !rates.is_empty())
        .then(|| rates.iter().sum::<f64>() / rates.len() as f64)
}

/// The Markdown tables: per group, satisfaction (with the 95% Wilson
/// interval) and, where a spec has safety atoms or any episode violated
/// it, the violations.
fn eval_table(plan: &Plan, rows: &[EvalRow]) -> String {
    let mut md = String::new();
    for (gi, grp) in plan.groups.iter().enumerate() {
        if gi > 0 {
            md += "\n";
        }
        if !grp.name.is_empty() {
            md += &format!("### {}\n\n", grp.name);
        }
        let specs: Vec<&SpecPlan> = plan.specs.iter().filter(|s| s.group == grp.name).collect();
        md += "| spec | automaton distance | step limit |";
        for g in &grp.guides {
            md += &format!(" {g} |");
        }
        md += "\n|---|---:|---:|";
        for _ in &grp.guides {
            md += "---|";
        }
        md += "\n";
        for s in &specs {
            let d = s.distance.map_or("–".into(), |d| d.to_string());
            md += &format!("| {} | {d} | {} |", s.name, s.max_steps);
            for g in &grp.guides {
                match rows.iter().find(|r| r.spec == s.name && &r.guide == g) {
                    Some(r) => {
                        md += &format!(
                            " {}/{} ({:.0}%, {:.0}–{:.0}) |",
                            r.outcomes.satisfied,
                            r.outcomes.episodes,
                            100.0 * r.outcomes.rate,
                            100.0 * r.outcomes.ci95[0],
                            100.0 * r.outcomes.ci95[1]
                        )
                    }
                    None => md += " – |",
                }
            }
            md += "\n";
        }
        if specs.len() > 1 {
            md += "| **average** | | |";
            for g in &grp.guides {
                match group_average(plan, rows, &grp.name, g) {
                    Some(v) => md += &format!(" **{:.1}%** |", 100.0 * v),
                    None => md += " – |",
                }
            }
            md += "\n";
        }
        let unsafe_specs: Vec<&&SpecPlan> = specs
            .iter()
            .filter(|s| {
                s.safety
                    || rows
                        .iter()
                        .any(|r| r.spec == s.name && r.outcomes.violated > 0)
            })
            .collect();
        if !unsafe_specs.is_empty() {
            md += "\nViolated (the automaton left every accepting continuation: for specs with \
                   safety atoms, the safety part broken):\n\n| spec |";
            for g in &grp.guides {
                md += &format!(" {g} |");
            }
            md += "\n|---|";
            for _ in &grp.guides {
                md += "---:|";
            }
            md += "\n";
            for s in unsafe_specs {
                md += &format!("| {} |", s.name);
                for g in &grp.guides {
                    match rows.iter().find(|r| r.spec == s.name && &r.guide == g) {
                        Some(r) => {
                            md += &format!(" {}/{} |", r.outcomes.violated, r.outcomes.episodes)
                        }
                        None => md += " – |",
                    }
                }
                md += "\n";
            }
        }
    }
    md
}

/// A guide's colour in the figures (fixed, so charts agree).
fn guide_colour(guide: &str) -> &'static str {
    match guide {
        "hint2" => "#1f77b4",
        "none" => "#7f7f7f",
        "stl-gpc" => "#d62728",
        "itps" => "#2ca02c",
        "dynaguide" => "#ff7f0e",
        "hint2-no-lo" => "#9ecae1",
        _ => "#000000",
    }
}

/// A group's figure: satisfaction per spec (its label on the axis), a
/// series per guide.
fn eval_figure(plan: &Plan, grp: &Group, rows: &[EvalRow]) -> String {
    let specs: Vec<&SpecPlan> = plan.specs.iter().filter(|s| s.group == grp.name).collect();
    let cats: Vec<String> = specs.iter().map(|s| s.label.clone()).collect();
    let title = grp.title.replace("{episodes}", &plan.episodes.to_string());
    let cell = |s: &SpecPlan, g: &str| rows.iter().find(|r| r.spec == s.name && r.guide == g);
    match grp.chart {
        Chart::Lines => {
            let series: Vec<(String, Vec<f64>, &str)> = grp
                .guides
                .iter()
                .map(|g| {
                    let rates = specs
                        .iter()
                        .map(|s| cell(s, g).map_or(0.0, |r| r.outcomes.rate))
                        .collect();
                    (g.clone(), rates, guide_colour(g))
                })
                .collect();
            crate::plot::rates_svg(&title, &cats, &series)
        }
        Chart::Bars => {
            let series: Vec<crate::plot::BarSeries<'_>> = grp
                .guides
                .iter()
                .map(|g| {
                    let vals = specs
                        .iter()
                        .map(|s| {
                            cell(s, g)
                                .map_or((0.0, [0.0, 0.0]), |r| (r.outcomes.rate, r.outcomes.ci95))
                        })
                        .collect();
                    (g.clone(), vals, guide_colour(g))
                })
                .collect();
            crate::plot::bars_svg(&title, "spec", &cats, &series)
        }
    }
}

/// Median, 95th percentile and mean of `v` (nearest rank), or zeros.
fn stats(v: &mut [f64]) -> (f64, f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    v.sort_by(f64::total_cmp);
    let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
    (
        rank(0.5),
        rank(0.95),
        v.iter().sum::<f64>() / v.len() as f64,
    )
}

/// The timings file: decision-time statistics per guide and per cell.
fn timings_doc(plan: &Plan, records: &[Record]) -> serde_json::Value {
    let mut per_guide: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    let mut cells = Vec::new();
    for (i, s) in plan.specs.iter().enumerate() {
        for (g, guide) in s.guides.iter().enumerate() {
            let mut v: Vec<f64> = records
                .iter()
                .filter(|r| r.spec == i && r.guide == g)
                .flat_map(|r| r.decision_ms.iter().copied())
                .collect();
            per_guide
                .entry(guide.as_str())
                .or_default()
                .extend(v.iter().copied());
            let (med, p95, mean) = stats(&mut v);
            cells.push(serde_json::json!({
                "spec": s.name, "guide": guide, "decisions": v.len(),
                "median_ms": med, "p95_ms": p95, "mean_ms": mean,
            }));
        }
    }
    let guides: Vec<serde_json::Value> = per_guide
        .into_iter()
        .map(|(g, mut v)| {
            let (med, p95, mean) = stats(&mut v);
            serde_json::json!({"guide": g, "decisions": v.len(), "median_ms": med, "p95_ms": p95, "mean_ms": mean})
        })
        .collect();
    serde_json::json!({
        "experiment": plan.experiment,
        "command": plan.command,
        "note": "wall time of one decision (sampling, scoring and low-level guidance) on the machines that ran the episodes; unlike the other outputs these differ from run to run",
        "guides": guides,
        "cells": cells,
    })
}

/// Every output of a run from its plan and records (see the module's
/// invariants): the JSON, the tables, the figures, the maps, the timings.
fn write_outputs(plan: &Plan, records: &[Record]) -> Result<(), Failure> {
    let rows = eval_rows(plan, records);
    let averages: Vec<serde_json::Value> = plan
        .groups
        .iter()
        .flat_map(|grp| {
            grp.guides.iter().filter_map(|g| {
                group_average(plan, &rows, &grp.name, g)
                    .map(|v| serde_json::json!({"group": grp.name, "guide": g, "rate": v}))
            })
        })
        .collect();
    let doc = serde_json::json!({
        "experiment": plan.experiment,
        "command": plan.command,
        "bundle": plan.bundle,
        "env": plan.env,
        "episodes": plan.episodes,
        "seed": plan.seed,
        "rows": rows,
        "averages": averages,
    });
    let mut text = serde_json::to_string_pretty(&doc).map_err(|e| Failure::usage(e.to_string()))?;
    text.push('\n');
    super::write_atomic(&plan.outputs.json, text.as_bytes())?;
    let md = eval_table(plan, &rows);
    super::write_atomic(&plan.outputs.table, md.as_bytes())?;
    for grp in &plan.groups {
        super::write_atomic(&grp.figure, eval_figure(plan, grp, &rows).as_bytes())?;
    }
    for (i, s) in plan.specs.iter().enumerate().filter(|(_, s)| s.map) {
        let grp = plan
            .groups
            .iter()
            .find(|g| g.name == s.group)
            .expect("every spec's group is in the plan");
        for (g, guide) in s.guides.iter().enumerate() {
            let trajs: Vec<(Vec<Vec<f64>>, [u8; 3])> = records
                .iter()
                .filter(|r| r.spec == i && r.guide == g && !r.states.is_empty())
                .map(|r| (r.states.clone(), super::runtime::outcome_colour(r.outcome)))
                .collect();
            let png = grp
                .figure
                .with_file_name(format!("{}-{}-{guide}.png", plan.experiment, s.name));
            crate::plot::toy_squares(&trajs, 400)
                .write_png(&png)
                .map_err(|e| Failure::usage(format!("cannot write `{}`: {e}", png.display())))?;
        }
    }
    if let Some(dir) = &plan.outputs.strips {
        write_strips(plan, records, dir)?;
    }
    let mut t = serde_json::to_string_pretty(&timings_doc(plan, records))
        .map_err(|e| Failure::usage(e.to_string()))?;
    t.push('\n');
    super::write_atomic(&plan.outputs.timings, t.as_bytes())?;
    out!("{md}");
    eprintln!(
        "wrote {}, {}, {} and {} figure(s)",
        plan.outputs.json.display(),
        plan.outputs.table.display(),
        plan.outputs.timings.display(),
        plan.groups.len()
    );
    Ok(())
}

/// Film strips (`outputs.strips`): per spec, six frames of episode 0
/// under hint2 above six of the same episode under the base policy,
/// replayed from the recorded actions (the replay must end in the recorded
/// state). Skipped, with a note, in a build without rendering.
#[cfg(feature = "render")]
fn write_strips(plan: &Plan, records: &[Record], dir: &Path) -> Result<(), Failure> {
    use crate::sim::calvin::render;
    let world = World::new(&plan.env).map_err(Failure::usage)?;
    if matches!(world, World::Toy) {
        eprintln!(
            "film strips are drawn for MuJoCo envs; none for {}",
            plan.env
        );
        return Ok(());
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::usage(format!("cannot create `{}`: {e}", dir.display())))?;
    let mut frames = world.frames().map_err(Failure::usage)?;
    for (i, s) in plan.specs.iter().enumerate() {
        let mut rows = Vec::new();
        for guide in ["hint2", "none"] {
            let Some(r) = records.iter().find(|r| {
                r.spec == i && r.episode == 0 && s.guides[r.guide] == guide && !r.actions.is_empty()
            }) else {
                continue;
            };
            let every = (r.actions.len() / 5).max(1);
            let shots = world
                .replay(
                    &mut frames,
                    r.seed,
                    &s.feasible,
                    &r.actions,
                    &r.last_state,
                    every,
                )
                .map_err(|e| Failure::usage(format!("spec `{}`, {guide}: {e}", s.name)))?;
            rows.extend(render::strip(&shots, 6, 2));
        }
        if let Some(c) = render::stack(&rows, 8) {
            let p = dir.join(format!("{}-{}.png", plan.experiment, s.name));
            c.write_png(&p)
                .map_err(|e| Failure::usage(format!("cannot write `{}`: {e}", p.display())))?;
        }
    }
    eprintln!("wrote the film strips to {}", dir.display());
    Ok(())
}

#[cfg(not(feature = "render"))]
fn write_strips(_plan: &Plan, _records: &[Record], _dir: &Path) -> Result<(), Failure> {
    eprintln!(
        "no film strips: {} (the shards keep what they need: merge them with such a build)",
        crate::sim::NO_RENDER
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_parsed_checked_and_cover_the_grid_once() {
        assert_eq!(
            Shard::parse("3/16"),
            Ok(Shard {
                index: 3,
                count: 16
            })
        );
        for bad in ["0/4", "5/4", "4", "a/4", "1/0", "1/1000000"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let shards: Vec<Shard> = (1..=4).map(|i| Shard { index: i, count: 4 }).collect();
        for j in 0..37 {
            assert_eq!(shards.iter().filter(|s| s.owns(j)).count(), 1, "item {j}");
        }
        assert_eq!(shards[2].file_name(), "shard-3-of-4.json");
        assert_eq!(
            Shard {
                index: 7,
                count: 120
            }
            .file_name(),
            "shard-007-of-120.json"
        );
    }

    #[test]
    fn percentiles_are_nearest_rank() {
        let mut v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(stats(&mut v), (50.0, 95.0, 50.5));
        assert_eq!(stats(&mut []), (0.0, 0.0, 0.0));
        assert_eq!(stats(&mut [3.0]), (3.0, 3.0, 3.0));
    }
}
