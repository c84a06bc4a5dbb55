//! Every spec shipped in `specs/` compiles against its env without warnings, and
//! the paper's specs have the classes the bench (Spot) gives for them.

use hint2::compile;
use hint2::env::Env;

use crate::common::{bench_rows, spec_files};

#[test]
fn every_shipped_spec_compiles_cleanly() {
    let files = spec_files();
    assert!(files.len() >= 9 + 8 + 1 + 3, "{} specs", files.len());
    for (spec, env) in files {
        let text = std::fs::read_to_string(&spec).unwrap();
        assert!(
            text.starts_with("//"),
            "{}: starts with a header comment",
            spec.display()
        );
        let env = Env::from_json(&std::fs::read_to_string(&env).unwrap()).unwrap();
        let r = compile::front(&text, Some(&env))
            .unwrap_or_else(|d| panic!("{}: {:?}", spec.display(), d));
        assert!(
            r.warnings.is_empty(),
            "{}: {:?}",
            spec.display(),
            r.warnings
        );
    }
}

#[test]
fn calvin_specs_have_the_bench_classes() {
    let rows = bench_rows();
    let class_of = |origin: &str| {
        let row = rows.iter().find(|r| r.origin == origin).expect(origin);
        (row.synt_class.clone(), row.synt_flags.clone())
    };
    let env = Env::from_json(
        &std::fs::read_to_string(crate::common::root().join("specs/calvin/env.json")).unwrap(),
    )
    .unwrap();
    for (file, origin) in [
        ("selection", "task:any-of-3"),
        ("unordered", "task:all-of-3"),
        ("conditional", "task:close-after-two"),
        ("chained", "task:seq-4"),
        ("branched", "task:two-orders"),
        ("cyclic", "task:recurring-seq-4"),
        ("region", "task:reach-avoid-unsafe"),
        ("angle", "task:reach-keep-tilt"),
        ("gripper", "task:reach-keep-gripper"),
    ] {
        let path = crate::common::root().join(format!("specs/calvin/{file}.spec"));
        let r = compile::front(&std::fs::read_to_string(path).unwrap(), Some(&env)).unwrap();
        let flags = r.arena.flags(r.formula);
        assert_eq!(
            (flags.class().letter().to_string(), flags.letters()),
            class_of(origin),
            "{file}"
        );
    }
}

#[test]
fn toy_chain_k_uses_k_nested_eventualities() {
    for k in 1..=8 {
        let path = crate::common::root().join(format!("specs/toy-squares/chain-{k}.spec"));
        let text = std::fs::read_to_string(path).unwrap();
        let body: String = text.lines().filter(|l| !l.starts_with("//")).collect();
        assert_eq!(body.matches('F').count(), k, "chain-{k}: {body}");
        let first = body
            .split_whitespace()
            .nth(1)
            .unwrap()
            .trim_start_matches('(');
        assert_eq!(first, "at_blue", "chain-{k} starts at blue");
    }
}
