//! Architecture rules that the compiler cannot check (ARCHITECTURE.md,
//! "Invariants"): the runtime side imports nothing of the compiler, and every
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

#[test]
fn the_runtime_side_does_not_import_the_compiler() {
    const RUNTIME: &[&str] = &[
        "src/artifact",
        "src/stl",
        "src/sim",
        "src/nn",
        "src/engine",
        "src/npy.rs",
        "src/diffusion",
        "src/bundle",
        "src/runtime",
        "src/train",
        "src/plot.rs",
        "src/rng.rs",
        "src/fsutil.rs",
        "src/cli/runtime.rs",
    ];
    const COMPILER: &[&str] = &[
        "syntax",
        "resolve",
        "automata",
        "ltl",
        "compile",
        "env",
        "diagnostic",
    ];
    let mut bad = Vec::new();
    for dir in RUNTIME {
        for f in rust_files(&root().join(dir)) {
            let text = std::fs::read_to_string(&f).unwrap();
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for m in COMPILER {
                    if code.contains(&format!("crate::{m}"))
                        || code.contains(&format!("hint2::{m}"))
                    {
                        bad.push(format!("{}:{}: {}", f.display(), n + 1, line.trim()));
                    }
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "runtime code imports compiler code:\n{}",
        bad.join("\n")
    );
}

#[test]
fn every_source_file_says_what_it_is_for() {
    let mut bad = Vec::new();
    for dir in ["src", "tests", "fuzz/fuzz_targets", "examples"] {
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
