//! Experiments as data: what `hint2 eval` runs (an env, its specs, the guides,
//! episodes and seed, what to draw), read from a `hint2-experiment` JSON file.
//!
//! Paths in the file are relative to the file's folder. Loading checks the
//! format label and version, every field (unknown fields are refused, with the
//! field's path) and the values (counts in range, guides known, spec names
//! unique); the specs themselves are compiled by the caller, through the
//! library. `docs/experiments.md` documents the format; the committed
//! experiments are `specs/*/experiment.json`.

use std::path::{Path, PathBuf};

use serde::Deserialize;

pub const FORMAT: &str = "hint2-experiment";
pub const VERSION: u64 = 1;

/// Most episodes per (spec, guide).
pub const MAX_EPISODES: usize = 1_000_000;

/// The guides an experiment may name.
pub const GUIDES: &[&str] = &["hint2", "none", "stl-gpc"];

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    // Checked by `header::check` before the rest is read.
    #[allow(dead_code)]
    format: String,
    #[allow(dead_code)]
    version: u64,
    name: String,
    #[serde(default)]
    description: String,
    env: PathBuf,
    bundle: PathBuf,
    #[serde(default = "default_episodes")]
    episodes: usize,
    #[serde(default)]
    seed: u64,
    guides: Vec<String>,
    specs: Vec<SpecFile>,
    outputs: Outputs,
    /// The figure's title; `{episodes}` is replaced by the episode count.
    title: String,
}

fn default_episodes() -> usize {
    100
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    name: String,
    file: PathBuf,
    #[serde(default)]
    label: Option<String>,
    #[serde(default)]
    map: bool,
    #[serde(default)]
    feasible: Vec<String>,
}

/// Where the results go (relative to the experiment file).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    pub json: PathBuf,
    pub table: PathBuf,
    pub figure: PathBuf,
}

/// One spec of an experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// The row's name in the table and the JSON.
    pub name: String,
    /// The spec file (resolved against the experiment's folder).
    pub file: PathBuf,
    /// Its category on the figure's axis (default: the name).
    pub label: String,
    /// Draw the trajectories of its first episodes (Toy Squares maps).
    pub map: bool,
    /// Reset only where behaviours completing these labels are feasible.
    pub feasible: Vec<String>,
}

/// A loaded, validated experiment.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// The file it was read from.
    pub path: PathBuf,
    pub name: String,
    pub description: String,
    pub env_file: PathBuf,
    pub bundle: PathBuf,
    pub episodes: usize,
    pub seed: u64,
    pub guides: Vec<String>,
    pub specs: Vec<Spec>,
    pub outputs: Outputs,
    pub title: String,
}

impl Experiment {
    /// Reads and validates an experiment file.
    pub fn load(path: &Path) -> Result<Experiment, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read experiment `{}`: {e}", path.display()))?;
        Experiment::from_json(&text, path)
            .map_err(|e| format!("experiment `{}`: {e}", path.display()))
    }

    /// Parses `text` as the experiment file at `path` (paths resolve against
    /// its folder).
    pub fn from_json(text: &str, path: &Path) -> Result<Experiment, String> {
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            format!(
                "invalid JSON at line {}, column {}: {e}",
                e.line(),
                e.column()
            )
        })?;
        crate::header::check(&v, FORMAT, VERSION)
            .map_err(|h| format!("field `{}`: {}", h.field, h.message))?;
        let f: File = serde_path_to_error::deserialize(v).map_err(|e| {
            let at = e.path().to_string();
            if at == "." {
                e.inner().to_string()
            } else {
                format!("field `{at}`: {}", e.inner())
            }
        })?;
        if !(1..=MAX_EPISODES).contains(&f.episodes) {
            return Err(format!(
                "field `episodes`: {} is not in 1..={MAX_EPISODES}",
                f.episodes
            ));
        }
        if f.guides.is_empty() {
            return Err("field `guides`: name at least one guide".into());
        }
        for (i, g) in f.guides.iter().enumerate() {
            if !GUIDES.contains(&g.as_str()) {
                return Err(format!(
                    "field `guides[{i}]`: `{g}` is not one of {}",
                    GUIDES.join(", ")
                ));
            }
            if f.guides[..i].contains(g) {
                return Err(format!("field `guides[{i}]`: `{g}` is named twice"));
            }
        }
        if f.specs.is_empty() {
            return Err("field `specs`: list at least one spec".into());
        }
        for (i, s) in f.specs.iter().enumerate() {
            if s.name.is_empty() {
                return Err(format!("field `specs[{i}].name`: a name cannot be empty"));
            }
            if f.specs[..i].iter().any(|t| t.name == s.name) {
                return Err(format!(
                    "field `specs[{i}].name`: `{}` is named twice",
                    s.name
                ));
            }
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let at = |p: &Path| dir.join(p);
        Ok(Experiment {
            path: path.to_path_buf(),
            name: f.name,
            description: f.description,
            env_file: at(&f.env),
            bundle: at(&f.bundle),
            episodes: f.episodes,
            seed: f.seed,
            guides: f.guides,
            specs: f
                .specs
                .into_iter()
                .map(|s| Spec {
                    label: s.label.unwrap_or_else(|| s.name.clone()),
                    name: s.name,
                    file: at(&s.file),
                    map: s.map,
                    feasible: s.feasible,
                })
                .collect(),
            outputs: Outputs {
                json: at(&f.outputs.json),
                table: at(&f.outputs.table),
                figure: at(&f.outputs.figure),
            },
            title: f.title,
        })
    }

    /// The experiment named `name` among `root/specs/*/experiment.json`, or
    /// an error listing the names there.
    pub fn find(root: &Path, name: &str) -> Result<Experiment, String> {
        let specs = root.join("specs");
        let mut found = Vec::new();
        let entries = std::fs::read_dir(&specs).map_err(|e| {
            format!(
                "no experiment `{name}`: cannot read `{}` ({e}); give the experiment file's path, run from the repository root, or set HINT2_ROOT",
                specs.display()
            )
        })?;
        let mut dirs: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
        dirs.sort();
        for d in dirs {
            let p = d.join("experiment.json");
            if p.is_file() {
                let e = Experiment::load(&p)?;
                if e.name == name {
                    return Ok(e);
                }
                found.push(e.name);
            }
        }
        Err(format!(
            "no experiment `{name}` under `{}` (there: {})",
            specs.display(),
            if found.is_empty() {
                "none".to_string()
            } else {
                found.join(", ")
            }
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"{"format": "hint2-experiment", "version": 1, "name": "x",
        "env": "env.json", "bundle": "../../models/x", "guides": ["hint2", "none"],
        "specs": [{"name": "a", "file": "a.spec", "feasible": ["l"]}],
        "outputs": {"json": "r.json", "table": "r.md", "figure": "r.svg"},
        "title": "X over {episodes} episodes"}"#;

    #[test]
    fn paths_resolve_against_the_file_and_defaults_fill_in() {
        let e = Experiment::from_json(GOOD, Path::new("specs/x/experiment.json")).unwrap();
        assert_eq!(e.env_file, Path::new("specs/x/env.json"));
        assert_eq!(e.specs[0].file, Path::new("specs/x/a.spec"));
        assert_eq!(e.specs[0].label, "a");
        assert_eq!((e.episodes, e.seed), (100, 0));
        assert_eq!(e.outputs.table, Path::new("specs/x/r.md"));
    }

    #[test]
    fn bad_fields_are_named_with_their_path() {
        let p = Path::new("e.json");
        for (bad, want) in [
            (GOOD.replace("\"a.spec\"", "3"), "field `specs[0].file`"),
            (
                GOOD.replace("\"feasible\"", "\"feasable\""),
                "unknown field `feasable`",
            ),
            (
                GOOD.replace("\"none\"", "\"oracle\""),
                "`oracle` is not one of",
            ),
            (GOOD.replace("\"none\"", "\"hint2\""), "named twice"),
            (
                GOOD.replace("\"version\": 1", "\"version\": 2"),
                "unsupported version 2",
            ),
            (
                GOOD.replace("\"name\": \"x\",", "\"name\": \"x\", \"episodes\": 0,"),
                "0 is not in 1..=1000000",
            ),
            (
                GOOD.replace("hint2-experiment", "hint2-env"),
                "field `format`",
            ),
        ] {
            let e = Experiment::from_json(&bad, p).unwrap_err();
            assert!(e.contains(want), "{want}: {e}");
        }
    }
}
