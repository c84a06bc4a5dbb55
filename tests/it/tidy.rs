//! Architecture rules (ARCHITECTURE.md, "Invariants"): the crate graph keeps
//! the runtime off the compiler and is the one ARCHITECTURE.md draws, and every
//! source file opens with a `//!` line saying what it is for.

use std::path::{Path, PathBuf};

use crate::common::root;

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    if dir.is_file() {
        return vec![dir.to_path_buf()];
    }
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The workspace's internal dependency edges, from `cargo metadata`: each
/// member and the members it depends on (normal dependencies), sorted.
fn crate_graph() -> Vec<(String, Vec<String>)> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(root())
        .output()
        .expect("run cargo metadata");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let members: Vec<String> = v["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_string())
        .collect();
    let mut graph: Vec<(String, Vec<String>)> = v["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let mut deps: Vec<String> = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|d| d["kind"].is_null())
                .map(|d| d["name"].as_str().unwrap().to_string())
                .filter(|n| members.contains(n))
                .collect();
            deps.sort();
            (p["name"].as_str().unwrap().to_string(), deps)
        })
        .collect();
    graph.sort();
    graph
}

/// ARCHITECTURE.md's crate graph: the lines `a -> b, c` of its "Crates"
/// section (`a ->` alone: no internal dependency).
fn drawn_graph() -> Vec<(String, Vec<String>)> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let section = text
        .split("\n## ")
        .find(|s| s.starts_with("Crates"))
        .expect("a Crates section");
    let mut graph: Vec<(String, Vec<String>)> = section
        .lines()
        .filter_map(|l| l.trim().split_once("->"))
        .map(|(a, b)| {
            let mut deps: Vec<String> = b
                .split(',')
                .map(|d| d.trim().to_string())
                .filter(|d| !d.is_empty())
                .collect();
            deps.sort();
            (a.trim().to_string(), deps)
        })
        .collect();
    graph.sort();
    graph
}

/// The compiler/runtime boundary is a crate boundary: the runtime depends on
/// the contract, never on the compiler (nor the other way round), and the
/// graph drawn in ARCHITECTURE.md is the one cargo builds.
#[test]
fn the_crate_graph_keeps_the_runtime_off_the_compiler() {
    let graph = crate_graph();
    let deps = |name: &str| -> &Vec<String> {
        &graph
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no member {name}: {graph:?}"))
            .1
    };
    assert!(deps("hint2-contract").is_empty(), "{graph:?}");
    assert_eq!(deps("hint2-runtime"), &["hint2-contract"]);
    assert_eq!(deps("hint2-compiler"), &["hint2-contract"]);
    assert_eq!(
        drawn_graph(),
        graph,
        "ARCHITECTURE.md's crate graph is stale"
    );
}

#[test]
fn every_source_file_says_what_it_is_for() {
    let mut bad = Vec::new();
    for dir in [
        "src",
        "crates",
        "tests",
        "fuzz/fuzz_targets",
        "examples",
        "python/src",
    ] {
        let d = root().join(dir);
        if !d.exists() {
            continue;
        }
        for f in rust_files(&d) {
            let text = std::fs::read_to_string(&f).unwrap();
            if !text.trim_start().starts_with("//!") {
                bad.push(f.display().to_string());
            }
        }
    }
    assert!(
        bad.is_empty(),
        "files without a `//!` opening line:\n{}",
        bad.join("\n")
    );
}
