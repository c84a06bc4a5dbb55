//! The committed ur5e-pour bundle (`models/ur5e-pour/`, trained and exported
//! by `scripts/train_calvin.py` from `hint2 collect --env ur5e-pour`
//! demonstrations): it loads, its ONNX Runtime outputs equal PyTorch's at
//! export, it takes the five pouring artifacts and refuses calvin-ur5e's;
//! with the `mujoco` feature, hint2 pours left more often than the base
//! policy from the same resets, bad run flags are refused before any
//! episode, and `hint2 eval ur5e-pour` runs its specs.

use std::path::PathBuf;

use hint2::bundle::Bundle;

use crate::calvin_bundle::{assert_reference_outputs, compile};
use crate::common::root;

fn pour_bundle() -> PathBuf {
    root().join("models/ur5e-pour")
}

const SPECS: [&str; 5] = ["pour-left", "pour-right", "region", "angle", "cyclic"];

#[test]
fn the_committed_bundle_equals_its_pytorch_reference_outputs() {
    let b = Bundle::load(&pour_bundle()).unwrap();
    let m = &b.manifest;
    assert_eq!(m.env_id, "ur5e-pour");
    assert_eq!((m.state_dim, m.action_dim), (24, 7));
    assert_eq!((m.obs_horizon, m.pred_horizon, m.exec_horizon), (2, 16, 8));
    assert_eq!(m.labels, ["box_grabbed", "pour_left", "pour_right"]);
    assert_reference_outputs(&b, "tests/data/ur5e-pour-io.npz");
}

#[test]
fn the_bundle_takes_the_pouring_artifacts_and_refuses_calvins() {
    let b = Bundle::load(&pour_bundle()).unwrap();
    for s in SPECS {
        let (_, art) = compile(
            &format!("specs/ur5e-pour/{s}.spec"),
            "specs/ur5e-pour/env.json",
        );
        b.check_artifact(&art)
            .unwrap_or_else(|e| panic!("{s}: {e}"));
    }
    let (_, calvin) = compile("specs/calvin/chained.spec", "specs/calvin/env.json");
    let e = b.check_artifact(&calvin).unwrap_err().to_string();
    assert!(
        e.contains("the artifact is for env `calvin-ur5e`, the bundle for `ur5e-pour`"),
        "{e}"
    );
}

/// Shard files carry the actions of the episodes a film strip shows; JSON
/// must give every f64 back exactly (serde_json's `float_roundtrip`), or a
/// replay of a contact-rich episode drifts from the recorded one.
#[test]
fn shard_actions_read_back_bit_for_bit() {
    let mut rng = hint2::rng::Rng::new(7);
    let xs: Vec<f64> = (0..20_000).map(|_| rng.range(-1.0, 1.0)).collect();
    let back: Vec<f64> = serde_json::from_str(&serde_json::to_string(&xs).unwrap()).unwrap();
    let off = xs
        .iter()
        .zip(&back)
        .filter(|(a, b)| a.to_bits() != b.to_bits())
        .count();
    assert_eq!(off, 0, "{off} of {} values changed", xs.len());
}

#[cfg(feature = "mujoco")]
mod rollouts {
    use super::*;
    use crate::calvin_bundle::rollouts::{count, rollouts};
    use crate::calvin_bundle::{artifact_file, eval_into, eval_rows, run_one_episode};
    use hint2::runtime::Guide;
    use hint2::runtime::episode::Outcome;
    use hint2::sim::pour::labels::{Label, label_sequence};

    /// From the same resets, hint2 completes `F pour_left` more often than
    /// the base policy, and every satisfied episode's states (labels
    /// recomputed from them alone) contain a pour into the left bowl.
    #[test]
    fn hint2_pours_left_more_often_than_the_base_policy() {
        let (_, art) = compile("specs/ur5e-pour/pour-left.spec", "specs/ur5e-pour/env.json");
        let b = pour_bundle();
        let guided = rollouts(&b, &art, Guide::Hint2, 700, 4, &[]);
        let base = rollouts(&b, &art, Guide::None, 700, 4, &[]);
        let (g, n) = (count(&guided), count(&base));
        assert!(g > n, "hint2 {g}/4 against the base policy's {n}/4");
        for e in guided.iter().filter(|e| e.outcome == Outcome::Satisfied) {
            let seq = label_sequence(&e.states);
            assert!(seq.contains(&Label::PourLeft.bit()), "a left pour");
        }
    }

    /// ur5e-pour has no start conditions and no goals: `--feasible` and the
    /// goal guides are refused before any episode runs (exit 2).
    #[test]
    fn pour_run_flags_are_checked_before_any_episode() {
        let (dir, art) = artifact_file(
            "pour-flags",
            "specs/ur5e-pour/pour-left.spec",
            "specs/ur5e-pour/env.json",
        );
        let with = |extra: &[&str]| run_one_episode(&art, &pour_bundle(), extra);
        let (code, _, err) = with(&["--feasible", "box_grabbed"]);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("ur5e-pour resets have no start conditions"),
            "{err}"
        );
        let (code, _, err) = with(&["--guide", "itps", "--goal", "pour_left"]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("not a behaviour of ur5e-pour"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The film strips of a sharded run are replayed from the shard files'
    /// actions after the merge: those must read back bit for bit (a rounding
    /// in the last digit of one action made the contact-rich replay diverge).
    #[cfg(feature = "render")]
    #[test]
    fn merged_shards_replay_their_film_strips() {
        let dir = crate::common::tempdir("pour-shard-strips");
        let shards = dir.join("shards");
        std::fs::create_dir_all(&shards).unwrap();
        let shards = crate::common::path_str(&shards);
        let (code, _, err) = crate::common::run(
            "hint2",
            &[
                "eval",
                "ur5e-pour",
                "--episodes",
                "1",
                "--specs",
                "pour_left",
                "--guides",
                "none",
                "--shard",
                "1/1",
                "--shard-dir",
                &shards,
            ],
        );
        assert_eq!(code, 0, "{err}");
        let (code, _, err) = eval_into(&dir, &["eval", "merge", &shards]);
        assert_eq!(code, 0, "{err}");
        assert!(dir.join("strips/ur5e-pour-pour_left.png").exists(), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// `hint2 eval ur5e-pour` compiles its specs against the pouring env and
    /// runs a row per (spec, guide) with the env's step limits (450 steps per
    /// unit of automaton distance, twice for the recurrence spec).
    #[test]
    fn eval_runs_the_pouring_experiment() {
        let dir = crate::common::tempdir("pour-eval");
        let (code, _, err) = eval_into(
            &dir,
            &[
                "eval",
                "ur5e-pour",
                "--episodes",
                "1",
                "--specs",
                "pour_left,cyclic",
                "--guides",
                "none",
            ],
        );
        assert_eq!(code, 0, "{err}");
        assert_eq!(
            dir.join("strips/ur5e-pour-pour_left.png").exists(),
            cfg!(feature = "render"),
            "{err}"
        );
        assert_eq!(
            eval_rows(&dir),
            [
                ("pour_left".to_string(), 1, 450),
                ("cyclic".to_string(), 2, 1800)
            ]
        );
    }
}
