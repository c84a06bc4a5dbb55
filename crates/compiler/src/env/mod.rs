//! The env description: what the world exposes to a spec (`hint2-env` JSON).
//!
//! An env names the high-level labels AP_hi in model order, the feasible label
//! set Σ_M (as exclusion groups or an explicit list of label sets), the state
//! signals that predicates may use (name → indices into the state vector) and
//! the time step. `docs/env.md` documents the format.
//!
//! Loading validates everything and reports the first problem with the JSON path
//! of the offending field (`feasible.exclusive[0][2]`). Signal names must be
//! names a spec can write, so this module uses the lexer's name rule
//! (`syntax::lexer::is_bare_name`); the runtime never reads env files (the
//! artifact carries what it needs).

use std::collections::BTreeMap;
use std::fmt;

use serde_json::Value;

use crate::diagnostic::did_you_mean;

pub const FORMAT: &str = "hint2-env";
pub const VERSION: u64 = 1;

/// At most this many labels (a letter of Σ_M is a `u64` bit set).
pub const MAX_LABELS: usize = 64;

/// Longest label or signal name, in bytes.
pub const MAX_NAME: usize = 256;

/// Most state indices of one signal.
pub const MAX_SIGNAL_INDICES: usize = 4096;

/// `name` for a message: cut at 60 bytes (a name read from a hostile file may
/// be megabytes long).
fn short(name: &str) -> String {
    if name.len() <= 60 {
        return name.to_string();
    }
    let mut cut = 60;
    while !name.is_char_boundary(cut) {
        cut -= 1;
    }
    format!("{}… ({} bytes)", &name[..cut], name.len())
}

/// A JSON value for a message, cut like [`short`].
fn short_value(v: &Value) -> String {
    match v {
        Value::Array(a) => format!("an array of {}", a.len()),
        Value::Object(o) => format!("an object of {} fields", o.len()),
        Value::String(x) => format!("\"{}\"", short(x)),
        _ => v.to_string(),
    }
}

/// A label set (a letter of 2^AP_hi): bit `i` is label `i` of [`Env::labels`].
pub type LabelSet = u64;

#[derive(Clone, Debug, PartialEq)]
pub struct Env {
    /// Optional identifier of the environment (`"toy-squares"`, `"calvin-ur5e"`).
    pub id: Option<String>,
    /// AP_hi, in model order.
    pub labels: Vec<String>,
    pub feasible: Feasible,
    /// Signals by name, in name order.
    pub signals: BTreeMap<String, Signal>,
    /// Length of the state vector, if declared.
    pub state_dim: Option<usize>,
    /// Time step in seconds.
    pub dt: f64,
}

/// Σ_M, the label sets that can occur.
#[derive(Clone, Debug, PartialEq)]
pub enum Feasible {
    /// Every label set (Σ_M = 2^AP_hi).
    All,
    /// At most one label of each group holds (groups are label indices).
    Exclusive(Vec<Vec<usize>>),
    /// Exactly these label sets.
    Sets(Vec<LabelSet>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    /// Indices into the state vector; one index is a scalar signal.
    pub index: Vec<u32>,
}

/// A problem with an env file: the JSON path of the field, what is wrong, and
/// possibly a hint.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvError {
    pub path: String,
    pub message: String,
    pub hint: Option<String>,
}

impl fmt::Display for EnvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)?;
        } else {
            write!(f, "field `{}`: {}", self.path, self.message)?;
        }
        if let Some(h) = &self.hint {
            write!(f, " ({h})")?;
        }
        Ok(())
    }
}

impl std::error::Error for EnvError {}

fn err(path: impl Into<String>, message: impl Into<String>) -> EnvError {
    EnvError {
        path: path.into(),
        message: message.into(),
        hint: None,
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn expect_obj<'a>(
    v: &'a Value,
    path: &str,
) -> Result<&'a serde_json::Map<String, Value>, EnvError> {
    v.as_object()
        .ok_or_else(|| err(path, format!("expected an object, found {}", kind(v))))
}

fn expect_arr<'a>(v: &'a Value, path: &str) -> Result<&'a Vec<Value>, EnvError> {
    v.as_array()
        .ok_or_else(|| err(path, format!("expected an array, found {}", kind(v))))
}

fn expect_str<'a>(v: &'a Value, path: &str) -> Result<&'a str, EnvError> {
    v.as_str()
        .ok_or_else(|| err(path, format!("expected a string, found {}", kind(v))))
}

fn check_keys(
    obj: &serde_json::Map<String, Value>,
    path: &str,
    allowed: &[&'static str],
) -> Result<(), EnvError> {
    for k in obj.keys() {
        if !allowed.contains(&k.as_str()) {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            let mut e = err(p, "unknown field");
            e.hint = Some(match did_you_mean(k, allowed.iter().copied()) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!("the fields here are {}", allowed.join(", ")),
            });
            return Err(e);
        }
    }
    Ok(())
}

impl Env {
    /// Parses and validates an env description from JSON text.
    pub fn from_json(text: &str) -> Result<Env, EnvError> {
        let v: Value = serde_json::from_str(text).map_err(|e| {
            err(
                "",
                format!(
                    "invalid JSON at line {}, column {}: {e}",
                    e.line(),
                    e.column()
                ),
            )
        })?;
        Env::from_value(&v)
    }

    pub fn from_value(v: &Value) -> Result<Env, EnvError> {
        let top = expect_obj(v, "")?;
        check_keys(
            top,
            "",
            &[
                "format",
                "version",
                "id",
                "description",
                "labels",
                "feasible",
                "signals",
                "state_dim",
                "dt",
            ],
        )?;
        hint2_contract::header::check(v, FORMAT, VERSION).map_err(|h| err(h.field, h.message))?;
        let id = match top.get("id") {
            None => None,
            Some(x) => Some(expect_str(x, "id")?.to_string()),
        };
        if let Some(d) = top.get("description") {
            expect_str(d, "description")?;
        }

        let labels_v = top.get("labels").ok_or_else(|| err("labels", "missing"))?;
        let labels_a = expect_arr(labels_v, "labels")?;
        // The count first: what follows compares labels pairwise.
        if labels_a.len() > MAX_LABELS {
            return Err(err(
                "labels",
                format!(
                    "{} labels; at most {MAX_LABELS} are supported",
                    labels_a.len()
                ),
            ));
        }
        let mut labels: Vec<String> = Vec::new();
        for (k, l) in labels_a.iter().enumerate() {
            let path = format!("labels[{k}]");
            let name = expect_str(l, &path)?;
            if name.is_empty() {
                return Err(err(path, "a label name cannot be empty"));
            }
            if name.len() > MAX_NAME {
                return Err(err(
                    path,
                    format!(
                        "the label \"{}\" is longer than {MAX_NAME} bytes",
                        short(name)
                    ),
                ));
            }
            if let Some(j) = labels.iter().position(|x| x == name) {
                return Err(err(
                    path,
                    format!("duplicate label \"{name}\" (also labels[{j}])"),
                ));
            }
            labels.push(name.to_string());
        }

        let label_index = |name: &Value, path: &str| -> Result<usize, EnvError> {
            let name = expect_str(name, path)?;
            labels.iter().position(|l| l == name).ok_or_else(|| {
                let mut e = err(path, format!("unknown label \"{}\"", short(name)));
                e.hint = Some(
                    match did_you_mean(name, labels.iter().map(String::as_str)) {
                        Some(s) => format!("did you mean \"{s}\"?"),
                        None => "every label here must be listed in `labels`".to_string(),
                    },
                );
                e
            })
        };

        let feasible = match top.get("feasible") {
            None | Some(Value::Null) => Feasible::All,
            Some(f) => {
                let obj = expect_obj(f, "feasible")?;
                check_keys(obj, "feasible", &["exclusive", "sets"])?;
                match (obj.get("exclusive"), obj.get("sets")) {
                    (Some(_), Some(_)) => {
                        return Err(err(
                            "feasible",
                            "give either `exclusive` or `sets`, not both",
                        ));
                    }
                    (None, None) => {
                        return Err(err("feasible", "expected `exclusive` or `sets`"));
                    }
                    (Some(groups), None) => {
                        let mut out = Vec::new();
                        for (g, group) in
                            expect_arr(groups, "feasible.exclusive")?.iter().enumerate()
                        {
                            let gpath = format!("feasible.exclusive[{g}]");
                            let mut members: Vec<usize> = Vec::new();
                            for (k, name) in expect_arr(group, &gpath)?.iter().enumerate() {
                                let path = format!("{gpath}[{k}]");
                                let i = label_index(name, &path)?;
                                if members.contains(&i) {
                                    return Err(err(
                                        path,
                                        format!("label \"{}\" repeated in this group", labels[i]),
                                    ));
                                }
                                members.push(i);
                            }
                            out.push(members);
                        }
                        Feasible::Exclusive(out)
                    }
                    (None, Some(sets)) => {
                        let mut out: Vec<LabelSet> = Vec::new();
                        let mut seen: std::collections::HashMap<LabelSet, usize> =
                            std::collections::HashMap::new();
                        for (s, set) in expect_arr(sets, "feasible.sets")?.iter().enumerate() {
                            let spath = format!("feasible.sets[{s}]");
                            let mut bits: LabelSet = 0;
                            for (k, name) in expect_arr(set, &spath)?.iter().enumerate() {
                                let path = format!("{spath}[{k}]");
                                let i = label_index(name, &path)?;
                                if bits & (1 << i) != 0 {
                                    return Err(err(
                                        path,
                                        format!("label \"{}\" repeated in this set", labels[i]),
                                    ));
                                }
                                bits |= 1 << i;
                            }
                            if let Some(j) = seen.insert(bits, s) {
                                return Err(err(
                                    spath,
                                    format!("the same set as feasible.sets[{j}]"),
                                ));
                            }
                            out.push(bits);
                        }
                        if out.is_empty() {
                            return Err(err(
                                "feasible.sets",
                                "Σ_M cannot be empty: list at least one label set",
                            ));
                        }
                        Feasible::Sets(out)
                    }
                }
            }
        };

        let state_dim = match top.get("state_dim") {
            None => None,
            Some(x) => match x.as_u64() {
                Some(n) if n > 0 && n <= u64::from(u32::MAX) => Some(n as usize),
                _ => return Err(err("state_dim", "expected a positive integer")),
            },
        };

        let mut signals = BTreeMap::new();
        if let Some(s) = top.get("signals") {
            for (name, sig) in expect_obj(s, "signals")? {
                let spath = format!("signals.{}", short(name));
                if name.len() > MAX_NAME {
                    return Err(err(
                        &spath,
                        format!("the signal name is longer than {MAX_NAME} bytes"),
                    ));
                }
                if !crate::syntax::lexer::is_bare_name(name) {
                    let mut e = err(
                        &spath,
                        format!("\"{name}\" cannot be written as a signal name in a spec"),
                    );
                    e.hint = Some(
                        "use letters, digits and `_`, do not start with F, G or X followed by a letter, and avoid keywords".into(),
                    );
                    return Err(e);
                }
                if labels.iter().any(|l| l == name) {
                    return Err(err(
                        &spath,
                        format!("\"{name}\" is both a label and a signal"),
                    ));
                }
                let obj = expect_obj(sig, &spath)?;
                check_keys(obj, &spath, &["index", "unit", "description"])?;
                let ipath = format!("{spath}.index");
                let idx = obj.get("index").ok_or_else(|| err(&ipath, "missing"))?;
                let mut index = Vec::new();
                let mut seen = std::collections::HashSet::new();
                let idx = expect_arr(idx, &ipath)?;
                if idx.len() > MAX_SIGNAL_INDICES {
                    return Err(err(
                        ipath,
                        format!(
                            "{} indices; a signal has at most {MAX_SIGNAL_INDICES}",
                            idx.len()
                        ),
                    ));
                }
                for (k, x) in idx.iter().enumerate() {
                    let path = format!("{ipath}[{k}]");
                    let i = match x.as_u64() {
                        Some(i) if i <= u64::from(u32::MAX) => i as u32,
                        _ => {
                            return Err(err(
                                path,
                                format!(
                                    "expected a non-negative integer, found {}",
                                    short_value(x)
                                ),
                            ));
                        }
                    };
                    if let Some(d) = state_dim
                        && i as usize >= d
                    {
                        return Err(err(
                            path,
                            format!("index {i} is outside the state (state_dim is {d})"),
                        ));
                    }
                    if !seen.insert(i) {
                        return Err(err(path, format!("index {i} repeated")));
                    }
                    index.push(i);
                }
                if index.is_empty() {
                    return Err(err(ipath, "a signal needs at least one index"));
                }
                for key in ["unit", "description"] {
                    if let Some(u) = obj.get(key) {
                        expect_str(u, &format!("{spath}.{key}"))?;
                    }
                }
                signals.insert(name.clone(), Signal { index });
            }
        }

        let dt = match top.get("dt") {
            None => return Err(err("dt", "missing; the time step in seconds")),
            Some(x) => match x.as_f64() {
                Some(d) if d.is_finite() && d > 0.0 => d,
                _ => {
                    return Err(err(
                        "dt",
                        format!(
                            "expected a positive number of seconds, found {}",
                            short_value(x)
                        ),
                    ));
                }
            },
        };

        Ok(Env {
            id,
            labels,
            feasible,
            signals,
            state_dim,
            dt,
        })
    }

    pub fn label_index(&self, name: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == name)
    }

    /// Is the label set feasible (in Σ_M)?
    pub fn is_feasible(&self, set: LabelSet) -> bool {
        if self.labels.len() < 64 && set >> self.labels.len() != 0 {
            return false;
        }
        match &self.feasible {
            Feasible::All => true,
            Feasible::Exclusive(groups) => groups
                .iter()
                .all(|g| g.iter().filter(|&&i| set & (1 << i) != 0).count() <= 1),
            Feasible::Sets(sets) => sets.contains(&set),
        }
    }

    /// Σ_M in increasing bit order, or `None` if it has more than `limit` letters.
    pub fn feasible_sets(&self, limit: usize) -> Option<Vec<LabelSet>> {
        if let Feasible::Sets(s) = &self.feasible {
            let mut s = s.clone();
            s.sort_unstable();
            return (s.len() <= limit).then_some(s);
        }
        let n = self.labels.len();
        // Count before enumerating: labels in no group are free.
        let count = if let Feasible::Exclusive(groups) = &self.feasible {
            let mut grouped = vec![false; n];
            for g in groups {
                for &i in g {
                    grouped[i] = true;
                }
            }
            let free = grouped.iter().filter(|&&g| !g).count();
            2f64.powi(free as i32) * groups.iter().map(|g| g.len() as f64 + 1.0).product::<f64>()
        } else {
            2f64.powi(n as i32)
        };
        if count > limit as f64 {
            return None;
        }
        let mut out = Vec::new();
        let mut stack: Vec<(usize, LabelSet)> = vec![(0, 0)];
        while let Some((i, set)) = stack.pop() {
            // Feasibility is monotone (a superset of an infeasible set is
            // infeasible) for `All` and `Exclusive`, so partial sets prune.
            if !self.is_feasible(set) {
                continue;
            }
            if i == n {
                out.push(set);
                continue;
            }
            stack.push((i + 1, set | (1 << i)));
            stack.push((i + 1, set));
        }
        out.sort_unstable();
        (out.len() <= limit).then_some(out)
    }

    /// The names of the labels in a set, in label order.
    pub fn set_names(&self, set: LabelSet) -> Vec<&str> {
        (0..self.labels.len())
            .filter(|&i| set & (1 << i) != 0)
            .map(|i| self.labels[i].as_str())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CALVINISH: &str = r#"{"format": "hint2-env", "version": 1,
        "labels": ["a", "b", "c", "d"],
        "feasible": {"exclusive": [["a", "b", "c"]]},
        "signals": {"pos": {"index": [0, 1]}, "w": {"index": [2]}},
        "dt": 0.1}"#;

    #[test]
    fn exclusive_groups_enumerate_sigma_m() {
        let env = Env::from_json(CALVINISH).unwrap();
        let sets = env.feasible_sets(1000).unwrap();
        // (none or one of a, b, c) × (d or not): 4 × 2.
        assert_eq!(sets.len(), 8);
        assert!(env.is_feasible(0b1001));
        assert!(!env.is_feasible(0b0011));
        assert_eq!(env.set_names(0b1001), ["a", "d"]);
    }

    #[test]
    fn errors_name_the_field() {
        let bad = CALVINISH.replace("[\"a\", \"b\", \"c\"]]", "[\"a\", \"bb\", \"c\"]]");
        let e = Env::from_json(&bad).unwrap_err();
        assert_eq!(e.path, "feasible.exclusive[0][1]");
        assert!(e.hint.unwrap().contains("\"b\""));
        let e = Env::from_json(&CALVINISH.replace("\"dt\"", "\"dtt\"")).unwrap_err();
        assert_eq!(e.path, "dtt");
    }
}
