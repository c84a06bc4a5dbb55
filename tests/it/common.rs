//! Shared helpers: paths to test data, the bench table, running the binaries.

use std::path::{Path, PathBuf};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn data(rel: &str) -> PathBuf {
    root().join("tests/data").join(rel)
}

/// One row of `tests/data/bench/results.csv` (the columns the tests use).
#[derive(Debug, Clone, serde::Deserialize)]
pub struct BenchRow {
    pub index: usize,
    pub origin: String,
    pub formula: String,
    pub formula_paren: String,
    pub synt_class: String,
    pub synt_flags: String,
    pub sem_class: String,
    #[serde(deserialize_with = "zero_one")]
    pub ref_deterministic: bool,
    pub ref_states: usize,
    #[serde(deserialize_with = "zero_one")]
    pub stutter_invariant: bool,
}

/// A `0`/`1` column as a bool.
fn zero_one<'de, D: serde::Deserializer<'de>>(d: D) -> Result<bool, D::Error> {
    let s: String = serde::Deserialize::deserialize(d)?;
    Ok(s == "1")
}

/// The shared bench table (Spot's reference data), through the `csv` crate.
pub fn bench_rows() -> Vec<BenchRow> {
    csv::Reader::from_path(data("bench/results.csv"))
        .expect("bench table")
        .deserialize()
        .map(|r| r.expect("a bench row"))
        .collect()
}

pub fn bin(name: &str) -> PathBuf {
    match name {
        "hint2c" => PathBuf::from(env!("CARGO_BIN_EXE_hint2c")),
        "hint2" => PathBuf::from(env!("CARGO_BIN_EXE_hint2")),
        _ => panic!("no binary {name}"),
    }
}

/// Every `*.spec` file under `specs/`, with the `env.json` of its top folder.
pub fn spec_files() -> Vec<(PathBuf, PathBuf)> {
    let mut out = Vec::new();
    let specs = root().join("specs");
    let mut stack = vec![specs.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).expect("specs dir") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "spec") {
                let rel = p.strip_prefix(&specs).expect("under specs");
                let top = rel.components().next().expect("top folder");
                out.push((p.clone(), specs.join(top).join("env.json")));
            }
        }
    }
    out.sort();
    out
}

/// Runs a binary; returns (exit code, stdout, stderr).
pub fn run(name: &str, args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(bin(name))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("run binary");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

pub fn path_str(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// xorshift64*: a small, fast, reproducible generator for the property tests.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in `0..n` (up to a negligible modulo bias).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The Python that has the test oracles (RTAMT, onnxruntime): `$HINT2_PYTHON`,
/// else the venv that `scripts/test` makes.
pub fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("HINT2_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = root().join("third_party/venv/bin/python");
    assert!(
        venv.exists(),
        "the Python oracles are missing: run scripts/test (it makes third_party/venv \
         with rtamt and onnxruntime), or set HINT2_PYTHON to a Python that has them"
    );
    venv
}

/// Runs an oracle script (relative to the repository) with `args`, feeding
/// `request` on stdin; returns its JSON reply.
pub fn oracle(script: &str, args: &[&str], request: &str) -> serde_json::Value {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new(python())
        .arg(root().join(script))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("start {script}: {e}"));
    child
        .stdin
        .take()
        .unwrap()
        .write_all(request.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{script} failed");
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{script}: bad JSON: {e}"))
}

/// A fresh, empty directory under the target dir for one test.
pub fn tempdir(name: &str) -> PathBuf {
    let d = root().join("target/test-tmp").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `hint2c compile specs/toy-squares/SPEC.spec` against the Toy Squares env
/// into `dir/SPEC.json` (asserting success); the artifact's path.
pub fn compile_toy(spec: &str, dir: &Path) -> PathBuf {
    let art = dir.join(format!("{spec}.json"));
    let (code, _, err) = run(
        "hint2c",
        &[
            "compile",
            &path_str(&root().join(format!("specs/toy-squares/{spec}.spec"))),
            "--env",
            &path_str(&root().join("specs/toy-squares/env.json")),
            "-o",
            &path_str(&art),
        ],
    );
    assert_eq!(code, 0, "compile {spec}: {err}");
    art
}
