//! The binaries as a user runs them: exit codes (0 ok, 1 spec rejected, 2 usage
//! or I/O error), span-pointing errors on stderr, `inspect --json`.

use std::path::Path;

use crate::common::{bench_rows, path_str, root, run, tempdir};

/// Malformed formulas: each must exit 1 with a message pointing into the source.
const MALFORMED: &[&str] = &[
    "F (a &",
    "G (a U",
    "a & & b",
    "(a | b",
    "a | b)",
    "F[3,1] a",
    "G[-2,4] a",
    "F a G b",
    "X[1,2] a",
    "F \"unterminated",
    "a U[0,999999] b",
    "! ",
    "F 42",
    "a xor",
    "",
];

#[test]
fn malformed_formulas_exit_1_with_a_span() {
    for f in MALFORMED {
        let (code, stdout, stderr) = run("hint2c", &["inspect", "-f", f]);
        assert_eq!(code, 1, "{f:?}: {stderr}");
        assert!(stdout.is_empty(), "{f:?}: nothing on stdout");
        assert!(stderr.contains("error["), "{f:?}: {stderr}");
        assert!(
            stderr.contains("┌─ <formula>:1:"),
            "{f:?}: a line:column position: {stderr}"
        );
        assert!(
            stderr.contains('^'),
            "{f:?}: a caret under the problem: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{f:?}: {stderr}");
    }
}

#[test]
fn inspect_json_reports_formula_aps_and_classes() {
    let rows = bench_rows();
    for row in rows.iter().step_by(17) {
        let (code, stdout, stderr) = run("hint2c", &["inspect", "-f", &row.formula, "--json"]);
        assert_eq!(code, 0, "{}: {stderr}", row.formula);
        let v: serde_json::Value = serde_json::from_str(&stdout).expect("one JSON object");
        assert_eq!(
            v["syntactic_class"],
            row.synt_class.as_str(),
            "{}",
            row.formula
        );
        assert_eq!(
            v["syntactic_flags"],
            row.synt_flags.as_str(),
            "{}",
            row.formula
        );
        let formula = v["formula"].as_str().unwrap();
        // The printed formula reads back as itself.
        let (code2, stdout2, _) = run("hint2c", &["inspect", "-f", formula, "--json"]);
        assert_eq!(code2, 0);
        let v2: serde_json::Value = serde_json::from_str(&stdout2).unwrap();
        assert_eq!(v2["formula"], v["formula"]);
        assert!(v["aps"].as_array().unwrap().iter().all(|a| a.is_string()));
    }
}

#[test]
fn inspect_a_spec_with_an_env() {
    let spec = path_str(&root().join("specs/calvin/region.spec"));
    let env = path_str(&root().join("specs/calvin/env.json"));
    let (code, stdout, stderr) = run("hint2c", &["inspect", &spec, "--env", &env, "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["aps"], serde_json::json!(["switch_off", "unsafe_region"]));
    assert_eq!(v["atoms"][0]["kind"], "label");
    assert_eq!(v["atoms"][1]["kind"], "predicate");
    assert_eq!(v["syntactic_class"], "O");
    let (code, stdout, _) = run("hint2c", &["inspect", &spec, "--env", &env]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("low-level   unsafe_region := max("),
        "{stdout}"
    );
}

#[test]
fn usage_and_io_errors_exit_2() {
    let env = path_str(&root().join("specs/calvin/env.json"));
    let cases: &[&[&str]] = &[
        &["inspect"],
        &["inspect", "-f", "a", "some.spec"],
        &["inspect", "/nonexistent/x.spec"],
        &["inspect", "-f", "a", "--env", "/nonexistent/env.json"],
        &["inspect", "-f", "a", "--frobnicate"],
        &["frobnicate"],
        &["inspect", "-f", "F a", "--env", &env, "--json", "--json"],
    ];
    for args in cases {
        let (code, _, stderr) = run("hint2c", args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(!stderr.is_empty(), "{args:?}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    let (code, stdout, _) = run("hint2c", &["--help"]);
    assert_eq!(code, 0);
    assert!(stdout.contains("inspect"));
}

#[test]
fn a_bad_env_file_names_the_field_and_exits_2() {
    let dir = std::env::temp_dir().join(format!("hint2-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("env.json");
    std::fs::write(
        &bad,
        r#"{"format": "hint2-env", "version": 1, "labels": ["a"], "feasible": {"exclusive": [["a", "b"]]}, "dt": 1}"#,
    )
    .unwrap();
    let (code, _, stderr) = run(
        "hint2c",
        &["inspect", "-f", "F a", "--env", &path_str(&bad)],
    );
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("feasible.exclusive[0][1]"), "{stderr}");
    let (code, _, stderr) = run("hint2", &["env", &path_str(&bad)]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("unknown label \"b\""), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn hint2_env_summarizes_an_env() {
    let env = path_str(&root().join("specs/calvin/env.json"));
    let (code, stdout, stderr) = run("hint2", &["env", &env]);
    assert_eq!(code, 0, "{stderr}");
    // Seven mutually exclusive labels: the empty set and seven singletons.
    assert!(stdout.contains("feasible    8 label sets"), "{stdout}");
    assert!(
        stdout.contains("signal      tcp_pos = state[0, 1, 2]"),
        "{stdout}"
    );
}

#[test]
fn warnings_go_to_stderr_and_do_not_fail() {
    let (code, stdout, stderr) = run("hint2c", &["inspect", "-f", "let p = a; F b"]);
    assert_eq!(code, 0);
    assert!(stderr.contains("warning[W0101]"), "{stderr}");
    assert!(stdout.contains("formula     Fb"), "{stdout}");
}

#[test]
fn inspect_hoa_is_the_dba_and_spot_reads_the_same_language() {
    use hint2::automata::{equiv, hoa};
    let rows = bench_rows();
    for row in rows.iter().filter(|r| r.ref_deterministic).step_by(23) {
        let (code, stdout, stderr) = run("hint2c", &["inspect", "-f", &row.formula, "--hoa"]);
        assert_eq!(code, 0, "{}: {stderr}", row.formula);
        for line in [
            "HOA: v1",
            "acc-name: Buchi",
            "Acceptance: 1 Inf(0)",
            "properties: trans-labels explicit-labels state-acc deterministic complete",
        ] {
            assert!(stdout.contains(line), "{}: {line}\n{stdout}", row.formula);
        }
        let ours = hoa::read(&stdout).expect("our HOA reads back");
        let reference = hoa::read(
            &std::fs::read_to_string(crate::common::data(&format!("bench/hoa/{}.hoa", row.index)))
                .unwrap(),
        )
        .unwrap();
        // Rebuild a DBA from our HOA text and compare languages with Spot's.
        let mut r = hint2::compile::front(&row.formula, None).unwrap();
        let t = hint2::compile::automaton(&mut r, Default::default()).unwrap();
        let dba = t.result.unwrap();
        assert_eq!(ours.num_states(), dba.num_states());
        assert!(
            equiv::compare(&dba, &reference).is_none(),
            "{}",
            row.formula
        );
    }
}

#[test]
fn persistence_and_reactivity_are_refused_with_their_class_and_a_witness() {
    for (f, class) in [
        ("FGa", "persistence (P)"),
        ("GFa -> GFb", "reactivity (T)"),
        ("F G (a | X b)", "persistence (P)"),
    ] {
        for extra in [&[][..], &["--hoa"][..], &["--json"][..]] {
            let mut args = vec!["inspect", "-f", f];
            args.extend_from_slice(extra);
            let (code, stdout, stderr) = run("hint2c", &args);
            assert_eq!(code, 1, "{f} {extra:?}: {stderr}");
            assert!(stderr.contains(class), "{f}: {stderr}");
            assert!(stderr.contains("witness: the word"), "{f}: {stderr}");
            if extra == ["--json"] {
                let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
                assert_eq!(v["deterministic"], false);
                assert!(v["refusal"]["cycle"].is_array());
            }
        }
    }
    // `GF a | FG a` is a recurrence although it is syntactically reactivity.
    let (code, stdout, _) = run("hint2c", &["inspect", "-f", "GFa | FGa", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(
        (v["syntactic_class"].as_str(), v["semantic_class"].as_str()),
        (Some("T"), Some("R"))
    );
    assert_eq!(v["deterministic"], true);
    assert!(v["states"].as_u64().unwrap() >= 2);
}

#[test]
fn max_states_is_a_clean_refusal() {
    let f = "Fp1 & Fp2 & Fp3 & Fp4 & Fp5 & Fp6";
    let (code, _, stderr) = run("hint2c", &["inspect", "-f", f, "--max-states", "10"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("more than 10 states"), "{stderr}");
    assert!(stderr.contains("--max-states"), "{stderr}");
    let (code, _, stderr) = run("hint2c", &["inspect", "-f", f, "--max-states", "0"]);
    assert_eq!(code, 2, "{stderr}");
    let (code, stdout, _) = run("hint2c", &["inspect", "-f", f, "--max-states", "100"]);
    assert_eq!(code, 0);
    assert!(stdout.contains("automaton   64 states"), "{stdout}");
}

#[test]
fn dot_and_dumps() {
    let (code, stdout, _) = run("hint2c", &["inspect", "-f", "G(a -> F b)", "--dot"]);
    assert_eq!(code, 0);
    assert!(stdout.starts_with("digraph"), "{stdout}");
    for s in ["rankdir=LR", "I -> 0", "peripheries=2", "label=\"b\""] {
        assert!(stdout.contains(s), "{s}: {stdout}");
    }
    let (code, stdout, _) = run("hint2c", &["inspect", "-f", "G(a -> F b)", "--dump"]);
    assert_eq!(code, 0);
    for s in [
        "== normalized",
        "== tableau",
        "== tgba",
        "== tba",
        "== dpa",
        "== dba",
        "HOA: v1",
    ] {
        assert!(stdout.contains(s), "{s}: {stdout}");
    }
    let (code, _, stderr) = run("hint2c", &["inspect", "-f", "a", "--dot", "--hoa"]);
    assert_eq!(code, 2, "{stderr}");
}

#[test]
fn bench_writes_one_row_per_formula() {
    let dir = std::env::temp_dir().join(format!("hint2-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let table = dir.join("t.csv");
    std::fs::write(
        &table,
        "index,formula,sem_class,ref_states,time_ms,wall_ms\n1,GFa,R,2,0.3,10\n2,\"a U b\",G,3,0.2,9\n3,FGa,P,2,0.5,11\n",
    )
    .unwrap();
    let out = dir.join("out.csv");
    let (code, _, stderr) = run(
        "hint2c",
        &[
            "bench",
            "--table",
            &path_str(&table),
            "-o",
            &path_str(&out),
            "--reps",
            "1",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4, "{text}");
    assert!(lines[1].starts_with("1,GFa,R,R,2,2,"), "{text}");
    assert!(lines[2].starts_with("2,a U b,G,G,3,3,"), "{text}");
    assert!(lines[3].starts_with("3,FGa,P,P,,2,"), "{text}");
    let (code, _, stderr) = run(
        "hint2c",
        &["bench", "--table", &path_str(&dir.join("missing.csv"))],
    );
    assert_eq!(code, 2, "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `hint2c compile`: the artifact on stdout and with `-o` is the same bytes,
/// `-o` leaves no temporary file, and the file loads back.
#[test]
fn compile_writes_the_artifact_atomically() {
    let dir = tempdir("cli-compile");
    let out = dir.join("chained.json");
    let spec = path_str(&root().join("specs/calvin/chained.spec"));
    let env = path_str(&root().join("specs/calvin/env.json"));
    let (code, stdout, stderr) = run("hint2c", &["compile", &spec, "--env", &env]);
    assert_eq!(code, 0, "{stderr}");
    let (code, nothing, stderr) = run(
        "hint2c",
        &["compile", &spec, "--env", &env, "-o", &path_str(&out)],
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(nothing.is_empty());
    let written = std::fs::read_to_string(&out).unwrap();
    assert_eq!(written.trim_end(), stdout.trim_end());
    let a = hint2::artifact::Artifact::from_json(&written).unwrap();
    assert_eq!(a.automaton.states, 5);
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["chained.json"], "only the artifact is left behind");
}

/// A refused spec, a `--strict` refusal and a bad output path leave no file.
#[test]
fn compile_refusals_exit_1_and_write_nothing() {
    let dir = tempdir("cli-refusals");
    let out = dir.join("a.json");
    let o = path_str(&out);
    let (code, _, stderr) = run("hint2c", &["compile", "-f", "F G a", "-o", &o]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("persistence"), "{stderr}");
    let cyclic = path_str(&root().join("specs/calvin/cyclic.spec"));
    let env = path_str(&root().join("specs/calvin/env.json"));
    let (code, _, stderr) = run(
        "hint2c",
        &["compile", &cyclic, "--env", &env, "--strict", "-o", &o],
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("Definition 1"), "{stderr}");
    assert!(!out.exists(), "nothing written on a refusal");
    // Without --strict the same spec compiles, with the warning.
    let (code, _, stderr) = run("hint2c", &["compile", &cyclic, "--env", &env, "-o", &o]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains("warning[") && stderr.contains("recurring cycle"),
        "{stderr}"
    );
    let a = hint2::artifact::Artifact::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(!a.stutter.invariant_hi);
    let (code, _, stderr) = run(
        "hint2c",
        &["compile", "-f", "F a", "-o", "/nonexistent-dir/a.json"],
    );
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("/nonexistent-dir/a.json"), "{stderr}");
}

/// `--gamma` must be a discount in (0, 1]; it is stored, and the potentials
/// follow it.
#[test]
fn compile_gamma_is_validated_and_used() {
    for bad in ["0", "1.5", "-0.3", "nan", "inf", "abc", ""] {
        let flag = format!("--gamma={bad}");
        let (code, _, stderr) = run("hint2c", &["compile", "-f", "F a", &flag]);
        assert_eq!(code, 2, "--gamma {bad:?}: {stderr}");
        assert!(stderr.contains("--gamma"), "{stderr}");
    }
    let spec = path_str(&root().join("specs/toy-squares/chain-2.spec"));
    let env = path_str(&root().join("specs/toy-squares/env.json"));
    let (code, stdout, stderr) = run(
        "hint2c",
        &["compile", &spec, "--env", &env, "--gamma", "0.5"],
    );
    assert_eq!(code, 0, "{stderr}");
    let a = hint2::artifact::Artifact::from_json(&stdout).unwrap();
    assert_eq!(a.gamma, 0.5);
    // chain-2 is two visits away from acceptance at the start.
    assert_eq!(a.potentials[a.automaton.initial as usize], 0.25);
}

/// `hint2c inspect ARTIFACT`: the summary fields, the automaton over Σ_M as
/// HOA (read back: the same transitions), DOT, and bad artifacts exit 2.
#[test]
fn inspect_reads_artifacts() {
    let dir = tempdir("cli-inspect");
    let path = dir.join("a.json");
    let p = path_str(&path);
    let spec = path_str(&root().join("specs/calvin/branched.spec"));
    let env = path_str(&root().join("specs/calvin/env.json"));
    let (code, _, stderr) = run("hint2c", &["compile", &spec, "--env", &env, "-o", &p]);
    assert_eq!(code, 0, "{stderr}");
    let a = hint2::artifact::Artifact::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let (code, stdout, stderr) = run("hint2c", &["inspect", &p, "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["format"], "hint2-guidance");
    assert_eq!(v["version"], 1);
    assert_eq!(v["states"], a.automaton.states);
    assert_eq!(v["accepting"], serde_json::json!(a.automaton.accepting));
    assert_eq!(v["potentials"], serde_json::json!(a.potentials));
    assert_eq!(v["stutter_invariant_env"], true);
    assert_eq!(v["stutter_invariant_classic"], false);
    let (code, hoa_text, stderr) = run("hint2c", &["inspect", &p, "--hoa"]);
    assert_eq!(code, 0, "{stderr}");
    let h = hint2::automata::hoa::read(&hoa_text).expect("our HOA reads back");
    assert_eq!(h.num_states(), a.num_states());
    for q in 0..a.num_states() as u32 {
        assert_eq!(
            h.accepting_state[q as usize],
            a.is_accepting(q),
            "state {q}"
        );
    }
    // Every Σ_M letter leads where the artifact's table says.
    for q in 0..a.num_states() as u32 {
        for (k, set) in a.sigma_m.iter().enumerate() {
            let letter = set.iter().fold(0, |m, &i| m | 1 << i);
            assert_eq!(
                h.succ(q, letter).map(|(d, _)| d),
                Some(a.automaton.delta_hi[q as usize][k]),
                "state {q}, label set {set:?}"
            );
        }
    }
    let (code, dot, _) = run("hint2c", &["inspect", &p, "--dot"]);
    assert_eq!(code, 0);
    assert!(
        dot.starts_with("digraph") && dot.contains("peripheries=2"),
        "{dot}"
    );
    // A truncated artifact and one of another version: exit 2, naming the problem.
    let text = std::fs::read_to_string(&path).unwrap();
    let truncated = dir.join("truncated.json");
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    let (code, _, stderr) = run("hint2c", &["inspect", &path_str(&truncated)]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("invalid JSON"), "{stderr}");
    let v2 = dir.join("v2.json");
    std::fs::write(&v2, text.replacen("\"version\":1", "\"version\":2", 1)).unwrap();
    let (code, _, stderr) = run("hint2c", &["inspect", &path_str(&v2)]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("field `version`"), "{stderr}");
}

/// A closed standard output (`hint2c … | head -0`) ends the command quietly
/// with exit 0, not with an internal-error message.
#[test]
fn closed_stdout_is_not_an_internal_error() {
    use std::process::{Command, Stdio};
    for (bin_name, args) in [
        ("hint2c", vec!["inspect", "-f", "G F (a & X F b)", "--hoa"]),
        ("hint2c", vec!["bench", "--help"]),
    ] {
        let mut child = Command::new(crate::common::bin(bin_name))
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !err.contains("internal error"),
            "{bin_name} {args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{bin_name} {args:?}: {err}");
    }
}

/// Output paths: never an input (by device and inode, also through a link),
/// never a device renamed over, a link keeps being a link.
#[test]
fn outputs_never_replace_inputs_devices_or_links() {
    use std::os::unix::fs::FileTypeExt;
    let d = tempdir("cli-outputs");
    let spec = d.join("s.spec");
    let env = d.join("env.json");
    std::fs::copy(root().join("specs/toy-squares/chain-2.spec"), &spec).unwrap();
    std::fs::copy(root().join("specs/toy-squares/env.json"), &env).unwrap();
    let before = std::fs::read(&spec).unwrap();
    let link = d.join("link.spec");
    std::os::unix::fs::symlink(&spec, &link).unwrap();
    let compile = |out: &Path| {
        run(
            "hint2c",
            &[
                "compile",
                &path_str(&spec),
                "--env",
                &path_str(&env),
                "-o",
                &path_str(out),
            ],
        )
    };
    for out in [&spec, &env, &link, &d.join("./s.spec")] {
        let (code, _, err) = compile(out);
        assert_eq!(code, 2, "{}", out.display());
        assert!(err.contains("is the same file as the input"), "{err}");
    }
    assert_eq!(std::fs::read(&spec).unwrap(), before);
    // A device is written in place, not replaced by a regular file.
    let (code, _, err) = compile(Path::new("/dev/null"));
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    // A link to an artifact stays a link; its target gets the new artifact.
    let art = d.join("a.json");
    std::fs::write(&art, "old").unwrap();
    let art_link = d.join("a-link.json");
    std::os::unix::fs::symlink(&art, &art_link).unwrap();
    let (code, _, err) = compile(&art_link);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::symlink_metadata(&art_link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(&art)
            .unwrap()
            .contains("hint2-guidance")
    );
    // hint2 run: --out onto the artifact or a bundle file is refused.
    let bundle = d.join("bundle");
    std::fs::create_dir_all(&bundle).unwrap();
    for f in std::fs::read_dir(root().join("models/toy-squares")).unwrap() {
        let f = f.unwrap();
        std::fs::copy(f.path(), bundle.join(f.file_name())).unwrap();
    }
    let manifest = std::fs::read(bundle.join("manifest.json")).unwrap();
    let artifact = std::fs::read(&art).unwrap();
    for (flag, out) in [
        ("--out", art.clone()),
        ("--out", bundle.join("manifest.json")),
        ("--plot", bundle.join("policy.onnx")),
    ] {
        let (code, _, err) = run(
            "hint2",
            &[
                "run",
                "--artifact",
                &path_str(&art),
                "--bundle",
                &path_str(&bundle),
                "--episodes",
                "1",
                flag,
                &path_str(&out),
            ],
        );
        assert_eq!(code, 2, "{flag} {}", out.display());
        assert!(
            err.contains(&format!("{flag} `")) && err.contains("is the same file as the input"),
            "{err}"
        );
    }
    assert_eq!(
        std::fs::read(bundle.join("manifest.json")).unwrap(),
        manifest
    );
    assert_eq!(std::fs::read(&art).unwrap(), artifact);
}

/// A full standard output is an error that says so (exit 2), not a panic.
#[test]
fn a_full_stdout_exits_2_naming_the_error() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    for (bin, args) in [
        ("hint2c", vec!["inspect", "-f", "G F a"]),
        ("hint2", vec!["env", "specs/toy-squares/env.json"]),
    ] {
        let out = std::process::Command::new(crate::common::bin(bin))
            .args(&args)
            .current_dir(root())
            .stdout(full.try_clone().unwrap())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bin}: {err}");
        assert!(
            err.contains("No space left on device") && !err.contains("internal error"),
            "{err}"
        );
    }
}

/// Counts out of range are refused with the allowed range, before any work.
#[test]
fn huge_and_zero_counts_are_refused_with_the_range() {
    let bundle = path_str(&root().join("models/toy-squares"));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "run",
                "--artifact",
                "x.json",
                "--bundle",
                &bundle,
                "--episodes",
                "18446744073709551615",
            ],
            "1..=1000000",
        ),
        (
            vec![
                "run",
                "--artifact",
                "x.json",
                "--bundle",
                &bundle,
                "--candidates",
                "0",
            ],
            "1..=4096",
        ),
        (
            vec![
                "run",
                "--artifact",
                "x.json",
                "--bundle",
                &bundle,
                "--max-steps",
                "0",
            ],
            "1..=100000000",
        ),
        (
            vec!["eval", "toy-squares", "--episodes", "0"],
            "1..=1000000",
        ),
        (
            vec!["bench-guide", "--artifact", "x.json", "--decisions", "0"],
            "1..=1000000",
        ),
        (
            vec!["bench-onnx", "x.onnx", "--batch", "1000000000000"],
            "1..=4096",
        ),
        (vec!["bench-onnx", "x.onnx", "--reps", "0"], "1..=1000000"),
        (
            vec![
                "collect",
                "--env",
                "calvin-ur5e",
                "--episodes",
                "0",
                "--out",
                "x",
            ],
            "1..=1000000",
        ),
        (
            vec!["bench-env", "--env", "calvin-ur5e", "--steps", "0"],
            "1..=100000000",
        ),
        (
            vec![
                "train",
                "--env",
                "toy-squares",
                "--out",
                "x",
                "--policy-steps",
                "0",
            ],
            "1..=100000000",
        ),
    ];
    for (args, range) in cases {
        let (code, _, err) = run("hint2", &args);
        assert_eq!(code, 2, "{args:?}");
        assert!(
            err.contains(range) && err.contains("invalid value"),
            "{args:?}: {err}"
        );
    }
}

/// An env of `n` mutually exclusive labels b0 … b(n−1), written to `dir`.
fn exclusive_env(dir: &Path, n: usize) -> String {
    let labels: Vec<String> = (0..n).map(|i| format!("b{i}")).collect();
    let env = serde_json::json!({
        "format": "hint2-env", "version": 1, "labels": labels,
        "feasible": {"exclusive": [labels]}, "dt": 0.1,
    });
    let p = dir.join(format!("exclusive-{n}.json"));
    std::fs::write(&p, env.to_string()).unwrap();
    path_str(&p)
}

/// More propositions than 2^AP can hold (issue 14): with an env whose labels
/// exclude each other, `compile` translates over Σ_M (n + 1 letters) and
/// says so in the artifact; `--letters all` refuses with the 2^AP limit; and
/// `inspect` prints the automaton in every form without a 2^|AP| table.
#[test]
fn many_exclusive_labels_compile_over_the_feasible_letters() {
    let dir = tempdir("cli-feasible");
    let env24 = exclusive_env(&dir, 24);
    let names: Vec<String> = (0..24).map(|i| format!("b{i}")).collect();
    let mut chain = names[23].clone();
    for a in names[..23].iter().rev() {
        chain = format!("{a} & X F({chain})");
    }
    let chain = format!("F({chain})");
    let (code, out, err) = run("hint2c", &["compile", "-f", &chain, "--env", &env24]);
    assert_eq!(code, 0, "{err}");
    let art: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(art["analysis"]["translated_over"], "sigma_m");
    assert_eq!(art["stutter"]["invariant_classic"], serde_json::Value::Null);
    assert_eq!(art["stutter"]["invariant_env"], true);
    assert_eq!(art["automaton"]["states"], 25, "one state per step done");
    let (code, _, err) = run(
        "hint2c",
        &["compile", "-f", &chain, "--env", &env24, "--letters", "all"],
    );
    assert_eq!(code, 1);
    assert!(err.contains("at most 16"), "{err}");
    // Without X the classic verdict needs no automaton.
    let gf = names
        .iter()
        .map(|a| format!("G F {a}"))
        .collect::<Vec<_>>()
        .join(" & ");
    let (code, out, err) = run("hint2c", &["compile", "-f", &gf, "--env", &env24]);
    assert_eq!(code, 0, "{err}");
    let art: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(art["stutter"]["invariant_classic"], true);
    let states = art["automaton"]["states"].as_u64().unwrap();
    let env40 = exclusive_env(&dir, 40);
    let gf40 = (0..40)
        .map(|i| format!("G F b{i}"))
        .collect::<Vec<_>>()
        .join(" & ");
    for form in ["--hoa", "--dot", "--json", "--dump"] {
        let (code, out, err) = run("hint2c", &["inspect", "-f", &gf40, "--env", &env40, form]);
        assert_eq!(code, 0, "{form}: {err}");
        assert!(!out.is_empty(), "{form}");
    }
    let (_, out, _) = run("hint2c", &["inspect", "-f", &gf, "--env", &env24, "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["translated_over"], "sigma_m");
    assert_eq!(v["states"].as_u64(), Some(states));
    assert_eq!(v["semantic_class"], "R");
}

/// Past 16 propositions `inspect --hoa` prints through BDD labels:
/// obligations, conjunctions, deterministic tableaux, the parity route
/// (and its witness when no DBA exists), and the limits of each.
#[test]
fn obligations_over_many_propositions_print_through_symbolic_labels() {
    let names: Vec<String> = (0..24).map(|i| format!("a{i}")).collect();
    let mut chain = names[23].clone();
    for a in names[..23].iter().rev() {
        chain = format!("{a} & X F({chain})");
    }
    let chain = format!("F({chain})");
    let (code, out, err) = run("hint2c", &["inspect", "-f", &chain, "--hoa"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("States: 25\n"), "{out}");
    assert!(out.contains("AP: 24 "), "{out}");
    // Each step state waits on its proposition and moves on with it.
    assert!(out.contains("[!0] 0\n[0] 1\n"), "{out}");
    let (code, out, err) = run("hint2c", &["inspect", "-f", &chain, "--dot"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("digraph"), "{out}");
    // A safety conjunct over the first and last proposition adds the sink.
    let guarded = format!("{chain} & G !(a0 & a23)");
    let (code, out, err) = run("hint2c", &["inspect", "-f", &guarded, "--hoa"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("States: 26\n"), "{out}");
    // A conjunction of G F over as many: the level counter, one state per
    // proposition and the accepting one.
    let gf = names[..20]
        .iter()
        .map(|a| format!("G F {a}"))
        .collect::<Vec<_>>()
        .join(" & ");
    let (code, out, err) = run("hint2c", &["inspect", "-f", &gf, "--hoa"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("States: 21\n"), "{out}");
    // A parity over 40 propositions is a small BDD but 2^39 cubes of HOA:
    // refused before anything is printed.
    let parity = (0..40)
        .map(|i| format!("a{i}"))
        .collect::<Vec<_>>()
        .join(" ^ ");
    let (code, out, err) = run(
        "hint2c",
        &["inspect", "-f", &format!("F({parity})"), "--hoa"],
    );
    assert_eq!(code, 1);
    assert!(out.is_empty(), "{out}");
    assert!(err.contains("cubes to print"), "{err}");
    // Sharing propositions, past 16: the level counter still, one state per
    // G F and the accepting one.
    let shared = names[..19]
        .iter()
        .map(|a| format!("G F ({a} & a23)"))
        .collect::<Vec<_>>()
        .join(" & ");
    let (code, out, err) = run("hint2c", &["inspect", "-f", &shared, "--hoa"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("States: 20\n"), "{out}");
    // Other recurrences go through the product of their operands' DBAs
    // over BDD labels: 19 responses to one a23 need 2^19 tuples, refused at
    // the state limit with nothing printed.
    let response = names[..19]
        .iter()
        .map(|a| format!("G (a23 -> F {a})"))
        .collect::<Vec<_>>()
        .join(" & ");
    let (code, out, err) = run("hint2c", &["inspect", "-f", &response, "--hoa"]);
    assert_eq!(code, 1);
    assert!(out.is_empty(), "{out}");
    assert!(
        err.contains("product of the conjunction's parts would have more than 20000 states"),
        "{err}"
    );
    // An operand over more than 16 propositions: the whole formula's
    // tableau, deterministic after simulation, degeneralized over labels
    // (its language: lasso::symbolic_degeneralization_keeps_the_language).
    let wide = format!("G (a0 -> F ({})) & G F a40", names[1..17].join(" & "));
    let (code, out, err) = run("hint2c", &["inspect", "-f", &wide, "--hoa"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\nAP: 18 "), "{out}");
    assert!(out.contains("deterministic complete"), "{out}");
    // A recurrence whose tableau is not deterministic and that is neither
    // a conjunction nor `G F` of a guarantee: determinized over labels,
    // merged over their atoms (lasso::symbolic_parity_route_keeps_the_language).
    let wide = format!("G (a0 -> F (a1 & X ({})))", names[1..17].join(" & "));
    let (code, out, err) = run("hint2c", &["inspect", "-f", &wide, "--hoa"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("\nAP: 17 ") && out.contains("\nStates: 4\n"),
        "{out}"
    );
    // A persistence formula has none, and says so with a witness.
    let wide = format!("F G ({})", names[1..18].join(" & "));
    let (code, out, err) = run("hint2c", &["inspect", "-f", &wide, "--hoa"]);
    assert_eq!(code, 1, "{out}");
    assert!(
        err.contains("error[E0201]") && err.contains("persistence") && err.contains("witness"),
        "{err}"
    );
    // Past 64 propositions, BDD variables run out, whatever the formula.
    let many: Vec<String> = (0..65).map(|i| format!("b{i}")).collect();
    let wide = format!("G F ({})", many.join(" & "));
    let (code, _, err) = run("hint2c", &["inspect", "-f", &wide, "--hoa"]);
    assert_eq!(code, 1);
    assert!(err.contains("65 atomic propositions; at most 64"), "{err}");
}

/// Within 16 propositions, a conjunction the explicit route refuses (its
/// tableau over 2^16 letters, after its split's product table did not fit)
/// prints as its operands' product over BDD labels: a shift register of
/// seven steps beside fourteen `G F a_i`. The cube limit then refuses the
/// printed automaton, which only that product built.
#[test]
fn refused_conjunctions_within_sixteen_propositions_fall_back_to_the_symbolic_product() {
    let gf = (0..14)
        .map(|i| format!("G F a{i}"))
        .collect::<Vec<_>>()
        .join(" & ");
    let f = format!("G (b -> X X X X X X X c) & {gf}");
    let (code, _, err) = run("hint2c", &["inspect", "-f", &f]);
    assert_eq!(code, 1, "the explicit route refuses it");
    assert!(
        err.contains("a state of the TGBA would have more than"),
        "{err}"
    );
    let (code, out, err) = run("hint2c", &["inspect", "-f", &f, "--hoa"]);
    assert_eq!(code, 0, "{err}");
    let head = &out[..out.len().min(400)];
    assert!(out.starts_with("HOA: v1\n"), "{head}");
    assert!(out.contains("\nAP: 16 "), "{head}");
    assert!(out.contains("deterministic complete"), "{head}");
    assert!(out.trim_end().ends_with("--END--"));
    let edges = out.lines().filter(|l| l.starts_with('[')).count();
    let limit = (edges - 1).to_string();
    let (code, out, err) = run(
        "hint2c",
        &["inspect", "-f", &f, "--hoa", "--max-cubes", &limit],
    );
    assert_eq!(code, 1);
    assert!(out.is_empty());
    assert!(err.contains("cubes to print"), "{err}");
}

/// A conjunction over disjoint propositions prints through the enumerated
/// product, and `--max-cubes` bounds its text: `F a0 & … & F a5` has 3^6 =
/// 729 edges, each one cube; 728 cubes refuse it before anything is
/// printed (the explicit route is not tried: its automaton is the same),
/// 729 print it; the explicit route's automata obey the bound too. Past 16
/// propositions, `G (x_i -> X y_i)` over nine pairs is 2^9 live tuples and a
/// sink.
#[test]
fn conjunctions_over_disjoint_propositions_print_within_max_cubes() {
    let f = (0..6)
        .map(|i| format!("F a{i}"))
        .collect::<Vec<_>>()
        .join(" & ");
    let (code, out, err) = run(
        "hint2c",
        &["inspect", "-f", &f, "--hoa", "--max-cubes", "728"],
    );
    assert_eq!(code, 1, "{out}");
    assert!(out.is_empty(), "{out}");
    assert!(
        err.contains("more than 728 cubes to print") && err.contains("--max-cubes"),
        "{err}"
    );
    let (code, out, err) = run(
        "hint2c",
        &["inspect", "-f", &f, "--hoa", "--max-cubes", "729"],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("States: 64\n"), "{out}");
    assert_eq!(out.lines().filter(|l| l.starts_with('[')).count(), 729);
    let (code, _, err) = run(
        "hint2c",
        &["inspect", "-f", &f, "--hoa", "--max-cubes", "0"],
    );
    assert_eq!(code, 2, "{err}");
    // Past 16 propositions a label counts its BDD paths, known from the
    // parts before any edge is made: the initial state of twenty `F (a | b)`
    // alone prints 3^20 cubes (`a | b` is two paths, `!a & !b` one).
    let ors = (0..20)
        .map(|i| format!("F (a{i} | b{i})"))
        .collect::<Vec<_>>()
        .join(" & ");
    let (code, out, err) = run("hint2c", &["inspect", "-f", &ors, "--hoa"]);
    assert_eq!(code, 1, "{out}");
    assert!(err.contains("(reached 3486784401)"), "{err}");
    // The explicit route's automata obey it too: one cube per edge at least.
    for (limit, code) in [("3", 1), ("4", 0)] {
        let (c, out, err) = run(
            "hint2c",
            &[
                "inspect",
                "-f",
                "G (a -> F b)",
                "--hoa",
                "--max-cubes",
                limit,
            ],
        );
        assert_eq!(c, code, "{out}{err}");
        assert_eq!(out.is_empty(), code == 1, "{out}");
    }
    let pairs = (0..9)
        .map(|i| format!("G (x{i} -> X y{i})"))
        .collect::<Vec<_>>()
        .join(" & ");
    let (code, out, err) = run("hint2c", &["inspect", "-f", &pairs, "--dot"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        out.matches("peripheries=2").count(),
        512,
        "every live tuple accepts"
    );
    // Edges: 2^9 per tuple, one into the sink from the 511 tuples owing a
    // y, and the sink's loop.
    let edges = out
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()) && l.contains(" -> "))
        .count();
    assert_eq!(edges, (1 << 18) + 511 + 1);
}
