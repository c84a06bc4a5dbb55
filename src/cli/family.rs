//! `hint2c bench --family NAME --n A..B`: growth curves of the whole-process
//! compile time over a family of formulas with n propositions (or n steps),
//! hint2 beside Spot's `ltl2tgba -D -B` where it is on the PATH, each process
//! run `--reps` times (median) and stopped at `--timeout`.
//!
//! The families (issue 14): `gf-and` (G F a0 & … & G F a(n−1)), `f-and`
//! (F a0 & … & F a(n−1)), `chain` (F(a0 & X F(a1 & X F(… a(n−1))))), and
//! `calvin-chain`, a chain of n CALVIN behaviours compiled against
//! `specs/calvin/env.json` (the labels cycle through the env's seven, so
//! consecutive steps differ); Spot gets the same formula without the env.
//! And three whose parts share a proposition x (n + 1 propositions):
//! `f-and-shared` (F (a0 & x) & … ), `gf-and-shared` (G F (a0 & x) & …) and
//! `response` (G (x -> F a0) & …: every x answered by each a_i). And
//! `response-pairs` (G (x0 -> F y0) & … & G (x(n−1) -> F y(n−1)): n
//! independent requests and answers, 2n propositions; past 16 of them the
//! symbolic product of its parts).
//!
//! `--exclusive` compiles each member against a generated env whose labels
//! are its propositions in one exclusion group (`x` free): Σ_M has n + 1
//! letters (2(n + 1) with `x`), and `--letters` picks the translation's
//! alphabet (all 2^|AP| valuations, or Σ_M from the start).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::Failure;

/// The families `--family` accepts.
pub const FAMILIES: [&str; 8] = [
    "gf-and",
    "f-and",
    "chain",
    "calvin-chain",
    "f-and-shared",
    "gf-and-shared",
    "response",
    "response-pairs",
];

/// The CALVIN behaviours in the order a chain visits them.
const CALVIN_ORDER: [&str; 7] = [
    "drawer_open",
    "switch_on",
    "drawer_close",
    "switch_off",
    "button_pressed",
    "door_left",
    "door_right",
];

/// The formula of `family` at size `n` (n ≥ 1).
pub fn formula(family: &str, n: usize) -> Option<String> {
    let names: Vec<String> = match family {
        "calvin-chain" => (0..n)
            .map(|i| CALVIN_ORDER[i % CALVIN_ORDER.len()].to_string())
            .collect(),
        _ => (0..n).map(|i| format!("a{i}")).collect(),
    };
    let conj = |part: &dyn Fn(&str) -> String| {
        Some(
            names
                .iter()
                .map(|a| part(a))
                .collect::<Vec<_>>()
                .join(" & "),
        )
    };
    match family {
        "gf-and" => conj(&|a| format!("G F {a}")),
        "f-and" => conj(&|a| format!("F {a}")),
        "f-and-shared" => conj(&|a| format!("F ({a} & x)")),
        "gf-and-shared" => conj(&|a| format!("G F ({a} & x)")),
        "response" => conj(&|a| format!("G (x -> F {a})")),
        "response-pairs" => Some(
            (0..n)
                .map(|i| format!("G (x{i} -> F y{i})"))
                .collect::<Vec<_>>()
                .join(" & "),
        ),
        "chain" | "calvin-chain" => {
            let mut s = names.last()?.clone();
            for a in names.iter().rev().skip(1) {
                s = format!("{a} & X F({s})");
            }
            Some(format!("F({s})"))
        }
        _ => None,
    }
}

/// `A..B` or `N`: the sizes, 1 ≤ A ≤ B ≤ 64.
pub fn parse_range(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("`{s}` is not a size range like 2..16 (sizes 1 to 64)");
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => (
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        ),
        None => {
            let n = s.trim().parse().map_err(|_| bad())?;
            (n, n)
        }
    };
    if a == 0 || a > b || b > 64 {
        return Err(bad());
    }
    Ok((a, b))
}

/// One timed process: its median wall time over the runs that finished, the
/// states of the automaton it printed (HOA `States:`), or that it ran past
/// the timeout or failed.
#[derive(Clone, Debug)]
pub enum Timed {
    Done {
        ms: f64,
        states: Option<usize>,
    },
    /// Exit status 1: the spec was refused (a state limit, past `--max-states`).
    Refused {
        ms: f64,
    },
    TimedOut,
    Failed(String),
}

impl Timed {
    fn cell(&self, timeout: f64) -> (String, String) {
        match self {
            Timed::Done { ms, states } => (
                format!("{ms:.1}"),
                states.map_or(String::new(), |s| s.to_string()),
            ),
            Timed::Refused { ms } => (format!("refused in {ms:.1}"), String::new()),
            Timed::TimedOut => (format!(">{:.0}", timeout * 1e3), String::new()),
            Timed::Failed(_) => ("failed".into(), String::new()),
        }
    }
}

/// Runs `program args` `reps` times, each stopped after `timeout` seconds.
fn time_process(program: &Path, args: &[String], reps: u32, timeout: f64) -> Timed {
    let mut times = Vec::new();
    let mut states = None;
    for _ in 0..reps {
        let t0 = Instant::now();
        let child = Command::new(program)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn();
        let mut child = match child {
            Ok(c) => c,
            Err(e) => return Timed::Failed(format!("cannot run `{}`: {e}", program.display())),
        };
        // Drain stdout on a thread so a large automaton cannot block the child.
        let mut out = child.stdout.take();
        let reader = std::thread::spawn(move || {
            let mut s = String::new();
            if let Some(o) = out.as_mut() {
                let _ = std::io::Read::read_to_string(o, &mut s);
            }
            s
        });
        let status = loop {
            match child.try_wait() {
                Ok(Some(st)) => break Some(st),
                Ok(None) if t0.elapsed().as_secs_f64() > timeout => {
                    let _ = child.kill();
                    let _ = child.wait();
                    break None;
                }
                Ok(None) => std::thread::sleep(Duration::from_micros(200)),
                Err(e) => return Timed::Failed(e.to_string()),
            }
        };
        let elapsed = t0.elapsed().as_secs_f64() * 1e3;
        let text = reader.join().unwrap_or_default();
        match status {
            None => return Timed::TimedOut,
            Some(st) if st.code() == Some(1) => return Timed::Refused { ms: elapsed },
            Some(st) if !st.success() => {
                return Timed::Failed(format!("exit status {}", st.code().unwrap_or(-1)));
            }
            Some(_) => {}
        }
        states = automaton_states(&text).or(states);
        times.push(elapsed);
    }
    Timed::Done {
        ms: super::runtime::median(times),
        states,
    }
}

/// The states of the automaton a process printed: HOA's `States:` line, or
/// an artifact's `automaton.states`.
fn automaton_states(text: &str) -> Option<usize> {
    if let Some(n) = text.lines().find_map(|l| l.strip_prefix("States:")) {
        return n.trim().parse().ok();
    }
    let v: serde_json::Value = serde_json::from_str(text).ok()?;
    v["automaton"]["states"].as_u64().map(|n| n as usize)
}

/// `ltl2tgba` on the PATH, if any.
fn find_spot() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ltl2tgba"))
        .find(|p| p.is_file())
}

pub struct FamilyArgs<'a> {
    pub family: &'a str,
    pub sizes: (usize, usize),
    pub reps: u32,
    pub timeout: f64,
    pub env: Option<&'a Path>,
    /// Against a generated env of exclusive labels (see the module docs).
    pub exclusive: bool,
    /// `compile --letters` with an env: auto, all or feasible.
    pub letters: &'a str,
    /// `--max-states` of each hint2c process.
    pub max_states: usize,
    /// `inspect --max-cubes` of each hint2c process printing HOA.
    pub max_cubes: usize,
}

/// The env of `--exclusive` for the propositions of `n` members of `family`:
/// a0 … a(n−1) in one exclusion group, x (the shared families') free.
pub fn exclusive_env(family: &str, n: usize) -> String {
    let names: Vec<String> = (0..n).map(|i| format!("a{i}")).collect();
    let mut labels = names.clone();
    if family.ends_with("-shared") || family == "response" {
        labels.push("x".into());
    }
    serde_json::json!({
        "format": "hint2-env",
        "version": 1,
        "id": format!("exclusive-{n}"),
        "labels": labels,
        "feasible": {"exclusive": [names]},
        "dt": 0.1,
    })
    .to_string()
}

/// The growth curve as CSV (family, n, hint2 ms and states, Spot ms and
/// states), and a Markdown table of the same rows for the docs.
pub(crate) fn run(a: &FamilyArgs<'_>) -> Result<(String, String), Failure> {
    let me = std::env::current_exe()
        .map_err(|e| Failure::usage(format!("cannot find the hint2c executable: {e}")))?;
    let env = match (a.family, a.env) {
        (_, Some(e)) => Some(e.to_path_buf()),
        ("calvin-chain", None) => Some(PathBuf::from("specs/calvin/env.json")),
        _ => None,
    };
    if let Some(e) = &env {
        if !e.is_file() {
            return Err(Failure::usage(format!(
                "--env `{}`: no such file (run from the repository root, or give --env)",
                e.display()
            )));
        }
    }
    if a.exclusive && a.family == "calvin-chain" {
        return Err(Failure::usage(
            "--exclusive: calvin-chain is compiled against the CALVIN env",
        ));
    }
    if a.exclusive && a.family == "response-pairs" {
        return Err(Failure::usage(
            "--exclusive: response-pairs has no one group of exclusive labels",
        ));
    }
    let spot = find_spot();
    let mut csv = String::from("family,n,hint2_ms,hint2_states,spot_ms,spot_states\n");
    let mut md = String::from(
        "| n | hint2 ms | hint2 states | Spot `-D -B` ms | Spot states |\n|---:|---:|---:|---:|---:|\n",
    );
    let mut spot_timed_out = false;
    let mut ours_timed_out = false;
    for n in a.sizes.0..=a.sizes.1 {
        let f = formula(a.family, n).ok_or_else(|| Failure::usage("empty family member"))?;
        // The compile command over the env; without one, the automaton as HOA
        // (what `ltl2tgba -D -B` prints) after the whole pipeline of `inspect`.
        let generated = a.exclusive.then(|| {
            std::env::temp_dir().join(format!("hint2c-bench-{}-{n}.json", std::process::id()))
        });
        if let Some(g) = &generated {
            super::write_atomic(g, exclusive_env(a.family, n).as_bytes())?;
        }
        let args: Vec<String> = match generated.as_ref().or(env.as_ref()) {
            Some(e) => vec![
                "compile".into(),
                "-f".into(),
                f.clone(),
                "--env".into(),
                e.display().to_string(),
                "--letters".into(),
                a.letters.into(),
                "--max-states".into(),
                a.max_states.to_string(),
            ],
            None => vec![
                "inspect".into(),
                "-f".into(),
                f.clone(),
                "--hoa".into(),
                "--max-states".into(),
                a.max_states.to_string(),
                "--max-cubes".into(),
                a.max_cubes.to_string(),
            ],
        };
        let ours = if ours_timed_out {
            Timed::TimedOut
        } else {
            time_process(&me, &args, a.reps, a.timeout)
        };
        if let Some(g) = &generated {
            let _ = std::fs::remove_file(g);
        }
        ours_timed_out = matches!(ours, Timed::TimedOut);
        let theirs = match &spot {
            Some(p) if !spot_timed_out => {
                let t = time_process(
                    p,
                    &["-D".into(), "-B".into(), "-f".into(), f.clone()],
                    a.reps,
                    a.timeout,
                );
                spot_timed_out = matches!(t, Timed::TimedOut);
                Some(t)
            }
            Some(_) => Some(Timed::TimedOut),
            None => None,
        };
        if let Timed::Failed(why) = &ours {
            return Err(Failure::usage(format!("hint2c on `{f}`: {why}")));
        }
        let (om, os) = ours.cell(a.timeout);
        let (sm, ss) = theirs
            .as_ref()
            .map_or((String::new(), String::new()), |t| t.cell(a.timeout));
        csv.push_str(&format!("{},{n},{om},{os},{sm},{ss}\n", a.family));
        let dash = |s: &str| {
            if s.is_empty() {
                "–".to_string()
            } else {
                s.to_string()
            }
        };
        md.push_str(&format!(
            "| {n} | {om} | {} | {} | {} |\n",
            dash(&os),
            dash(&sm),
            dash(&ss)
        ));
    }
    if spot.is_none() {
        md.push_str("\n(`ltl2tgba` is not on the PATH: no Spot column.)\n");
    }
    Ok((csv, md))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_families_are_the_issues_formulas() {
        assert_eq!(formula("gf-and", 3).unwrap(), "G F a0 & G F a1 & G F a2");
        assert_eq!(formula("f-and", 2).unwrap(), "F a0 & F a1");
        assert_eq!(formula("chain", 3).unwrap(), "F(a0 & X F(a1 & X F(a2)))");
        assert_eq!(formula("chain", 1).unwrap(), "F(a0)");
        let c = formula("calvin-chain", 9).unwrap();
        assert!(c.starts_with("F(drawer_open & X F(switch_on & X F(drawer_close"));
        // The eighth step is the first again; nine opening and closing parentheses.
        assert!(c.ends_with("door_right & X F(drawer_open & X F(switch_on)))))))))"));
        assert_eq!(c.matches('(').count(), 9);
        assert_eq!(c.matches(')').count(), 9);
        assert_eq!(
            formula("f-and-shared", 2).unwrap(),
            "F (a0 & x) & F (a1 & x)"
        );
        assert_eq!(
            formula("gf-and-shared", 2).unwrap(),
            "G F (a0 & x) & G F (a1 & x)"
        );
        assert_eq!(
            formula("response", 2).unwrap(),
            "G (x -> F a0) & G (x -> F a1)"
        );
        assert_eq!(
            formula("response-pairs", 2).unwrap(),
            "G (x0 -> F y0) & G (x1 -> F y1)"
        );
        assert_eq!(formula("nope", 3), None);
    }

    #[test]
    fn exclusive_envs_group_the_families_labels() {
        let e: serde_json::Value = serde_json::from_str(&exclusive_env("f-and", 3)).unwrap();
        assert_eq!(e["labels"], serde_json::json!(["a0", "a1", "a2"]));
        assert_eq!(
            e["feasible"]["exclusive"],
            serde_json::json!([["a0", "a1", "a2"]])
        );
        let s: serde_json::Value = serde_json::from_str(&exclusive_env("f-and-shared", 2)).unwrap();
        assert_eq!(s["labels"], serde_json::json!(["a0", "a1", "x"]));
        assert_eq!(
            s["feasible"]["exclusive"],
            serde_json::json!([["a0", "a1"]])
        );
    }

    #[test]
    fn states_come_from_hoa_or_an_artifact() {
        assert_eq!(
            automaton_states("HOA: v1\nStates: 17\nStart: 0\n"),
            Some(17)
        );
        assert_eq!(
            automaton_states(r#"{"format":"hint2-guidance","automaton":{"states":9,"initial":0}}"#),
            Some(9)
        );
        assert_eq!(automaton_states("nothing"), None);
    }

    #[test]
    fn size_ranges_are_checked() {
        assert_eq!(parse_range("2..16"), Ok((2, 16)));
        assert_eq!(parse_range("5"), Ok((5, 5)));
        for bad in ["0..3", "4..2", "1..65", "a..b", "", "3.."] {
            assert!(parse_range(bad).is_err(), "{bad}");
        }
    }
}
