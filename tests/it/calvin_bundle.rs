//! The committed calvin-ur5e bundle (`models/calvin-ur5e/`, trained and
//! exported by `scripts/train_calvin.py`): it loads, its ONNX Runtime outputs
//! equal PyTorch's reference outputs stored at export, its world models run on
//! the gradient engine, it refuses Toy Squares artifacts (and the Toy Squares
//! bundle refuses CALVIN artifacts) naming the difference; with the `mujoco`
//! feature, guided rollouts in the MuJoCo scene complete specs the base
//! policy does not, from the same resets.

use std::collections::HashMap;
#[cfg(feature = "mujoco")]
use std::path::Path;
use std::path::PathBuf;

use hint2::artifact::Artifact;
use hint2::bundle::Bundle;
use hint2::engine::Forward;
use hint2::nn::Tensor;

use crate::common::{path_str, root, run};

fn calvin_bundle() -> PathBuf {
    root().join("models/calvin-ur5e")
}

pub(crate) fn compile(spec: &str, env: &str) -> (String, Artifact) {
    let (code, out, err) = run(
        "hint2c",
        &[
            "compile",
            &path_str(&root().join(spec)),
            "--env",
            &path_str(&root().join(env)),
        ],
    );
    assert_eq!(code, 0, "{err}");
    let a = Artifact::from_json(&out).unwrap();
    (out, a)
}

/// A fresh scratch folder holding the artifact of `spec` compiled against `env`.
pub(crate) fn artifact_file(tag: &str, spec: &str, env: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("hint2-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (text, _) = compile(spec, env);
    let art = dir.join("artifact.json");
    std::fs::write(&art, text).unwrap();
    (dir, art)
}

#[test]
fn the_committed_bundle_equals_its_pytorch_reference_outputs() {
    let b = Bundle::load(&calvin_bundle()).unwrap();
    let m = &b.manifest;
    assert_eq!(m.env_id, "calvin-ur5e");
    assert_eq!((m.state_dim, m.action_dim), (23, 7));
    assert_eq!((m.obs_horizon, m.pred_horizon, m.exec_horizon), (2, 16, 8));
    assert_eq!(m.hi_chunk, 8);
    assert_reference_outputs(&b, "tests/data/calvin-ur5e-io.npz");
}

/// Every model of `b` gives the outputs PyTorch gave at export
/// (`scripts/train_calvin.py export`'s `reference-io.npz`, committed as
/// `npz`), within 1e-5 relative; both world models load on the gradient
/// engine (the guidance needs ∇ log J and the safety gradient).
pub(crate) fn assert_reference_outputs(b: &Bundle, npz: &str) {
    let bytes = std::fs::read(root().join(npz)).unwrap();
    let io: HashMap<String, Tensor> = hint2::npy::read_npz(&bytes).unwrap().into_iter().collect();
    for (which, model) in [("policy", &b.policy), ("hi", &b.hi), ("lo", &b.lo)] {
        let ins: Vec<Tensor> = model
            .input_names
            .iter()
            .map(|n| io[&format!("{which}.input.{n}")].clone())
            .collect();
        let out = model.forward(ins).unwrap();
        let want = &io[&format!("{which}.output.{}", model.output_names[0])];
        assert_eq!(out[0].shape, want.shape, "{which}");
        let worst = out[0]
            .data
            .iter()
            .zip(&want.data)
            .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
            .fold(0f32, f32::max);
        assert!(
            worst < 1e-5,
            "{which}: ONNX Runtime differs from PyTorch by {worst}"
        );
    }
    assert!(b.hi.graph().is_ok(), "{:?}", b.hi.graph().err());
    assert!(b.lo.graph().is_ok(), "{:?}", b.lo.graph().err());
}

#[test]
fn toy_and_calvin_artifacts_and_bundles_do_not_mix() {
    let calvin = Bundle::load(&calvin_bundle()).unwrap();
    let toy = Bundle::load(&root().join("models/toy-squares")).unwrap();
    let (_, toy_art) = compile(
        "specs/toy-squares/chain-2.spec",
        "specs/toy-squares/env.json",
    );
    let (calvin_text, calvin_art) = compile("specs/calvin/chained.spec", "specs/calvin/env.json");
    let e = calvin.check_artifact(&toy_art).unwrap_err().to_string();
    assert!(
        e.contains("the artifact is for env `toy-squares`, the bundle for `calvin-ur5e`"),
        "{e}"
    );
    let e = toy.check_artifact(&calvin_art).unwrap_err().to_string();
    assert!(
        e.contains("the artifact is for env `calvin-ur5e`, the bundle for `toy-squares`"),
        "{e}"
    );
    // Through the CLI: exit 2, nothing run.
    let dir = std::env::temp_dir().join(format!("hint2-calvin-mix-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let art = dir.join("chained.json");
    std::fs::write(&art, calvin_text).unwrap();
    let (code, _, err) = run(
        "hint2",
        &[
            "run",
            "--artifact",
            &path_str(&art),
            "--bundle",
            &path_str(&root().join("models/toy-squares")),
        ],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("is for env `calvin-ur5e`, the bundle for `toy-squares`"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Toy Squares has no start conditions and no MuJoCo frames: `--feasible`
/// and `--render` are refused there (exit 2, before any episode).
#[test]
fn toy_squares_refuses_the_calvin_reset_and_render_flags() {
    let (dir, art) = artifact_file(
        "toy-flags",
        "specs/toy-squares/chain-2.spec",
        "specs/toy-squares/env.json",
    );
    let toy = path_str(&root().join("models/toy-squares"));
    let a = path_str(&art);
    let (code, _, err) = run(
        "hint2",
        &[
            "run",
            "--artifact",
            &a,
            "--bundle",
            &toy,
            "--feasible",
            "at_red",
        ],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("toy-squares resets have no start conditions"),
        "{err}"
    );
    let frames = dir.join("frames");
    let (code, _, err) = run(
        "hint2",
        &[
            "run",
            "--artifact",
            &a,
            "--bundle",
            &toy,
            "--render",
            &path_str(&frames),
        ],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("render"), "{err}");
    assert!(!frames.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(feature = "mujoco")]
pub(crate) mod rollouts {
    use super::*;
    use hint2::runtime::episode::{self, Outcome};
    use hint2::runtime::{ControlOptions, Guide};
    use hint2::sim::World;
    use hint2::sim::calvin::labels::label_sequence;

    /// Episodes of the bundle at `bundle` (in the simulator of its env)
    /// from seeds `seed..seed + n` (the same resets for every guide), from
    /// resets where a behaviour for each of `feasible` can be done first.
    pub(crate) fn rollouts(
        bundle: &Path,
        art: &Artifact,
        guide: Guide,
        seed: u64,
        n: u64,
        feasible: &[&str],
    ) -> Vec<episode::Episode> {
        let b = Bundle::load(bundle).unwrap();
        b.check_artifact(art).unwrap();
        let world = World::new(&b.manifest.env_id).unwrap();
        let feasible: Vec<String> = feasible.iter().map(|s| s.to_string()).collect();
        let max = hint2::cli::runtime::auto_max_steps(art, world.steps_per_distance());
        let opts = ControlOptions::new(guide, &b);
        (seed..seed + n)
            .map(|s| {
                let setup = hint2::sim::EpisodeSetup {
                    seed: s,
                    max_steps: max,
                    feasible: &feasible,
                    goal: None,
                };
                world.run_episode(&b, art, &opts, &setup).unwrap().0
            })
            .collect()
    }

    /// How many of `eps` satisfied their spec.
    pub(crate) fn count(eps: &[episode::Episode]) -> usize {
        eps.iter()
            .filter(|e| e.outcome == Outcome::Satisfied)
            .count()
    }

    /// From resets with the drawer closed, hint2 opens it more often than
    /// the base policy on the same resets, and each satisfied episode's
    /// states (labels recomputed from them alone) end with the drawer opened.
    #[test]
    fn hint2_opens_the_drawer_more_often_than_the_base_policy() {
        let (_, art) = compile(
            "specs/calvin/single/drawer_open.spec",
            "specs/calvin/env.json",
        );
        let b = calvin_bundle();
        let guided = rollouts(&b, &art, Guide::Hint2, 500, 4, &["drawer_open"]);
        let base = rollouts(&b, &art, Guide::None, 500, 4, &["drawer_open"]);
        let (g, n) = (count(&guided), count(&base));
        assert!(g > n, "hint2 {g}/4 against the base policy's {n}/4");
        for e in guided.iter().filter(|e| e.outcome == Outcome::Satisfied) {
            let mut seq = label_sequence(&e.states);
            seq.dedup();
            assert_eq!(seq.last(), Some(&(1u64 << 3)), "ends with drawer_open");
            assert!(e.states[0][18] < 0.05, "the drawer started closed");
        }
    }

    /// `--feasible` names unknown labels, and the MuJoCo-only and
    /// Toy-Squares-only output flags are refused on the other env, before
    /// any episode runs (exit 2).
    #[test]
    fn calvin_run_flags_are_checked_before_any_episode() {
        let (dir, art) = artifact_file(
            "calvin-flags",
            "specs/calvin/single/drawer_open.spec",
            "specs/calvin/env.json",
        );
        let with = |extra: &[&str]| run_one_episode(&art, &calvin_bundle(), extra);
        let (code, _, err) = with(&["--feasible", "drawer_opne"]);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("--feasible `drawer_opne`: not a label or behaviour of calvin-ur5e"),
            "{err}"
        );
        let plot = dir.join("p.png");
        let (code, _, err) = with(&["--plot", &path_str(&plot)]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("--plot draws the Toy Squares map"), "{err}");
        assert!(!plot.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `hint2 run` of one episode of `art` on `bundle`, with `extra` flags.
#[cfg(feature = "mujoco")]
pub(crate) fn run_one_episode(art: &Path, bundle: &Path, extra: &[&str]) -> (i32, String, String) {
    let (a, b) = (path_str(art), path_str(bundle));
    let mut v = vec!["run", "--artifact", &a, "--bundle", &b, "--episodes", "1"];
    v.extend_from_slice(extra);
    run("hint2", &v)
}

/// `hint2 ARGS` (`eval` or `eval merge`) writing its outputs into `dir`:
/// `r.json`, `r.md`, `r.svg` and the film strips under `strips/`.
#[cfg(feature = "mujoco")]
pub(crate) fn eval_into(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let outs: Vec<String> = ["r.json", "r.md", "r.svg", "strips"]
        .iter()
        .map(|f| path_str(&dir.join(f)))
        .collect();
    let mut v = args.to_vec();
    for (flag, path) in ["--out", "--table", "--figure", "--strips"]
        .iter()
        .zip(&outs)
    {
        v.extend_from_slice(&[flag, path]);
    }
    run("hint2", &v)
}

/// Per row of `dir/r.json` (from [`eval_into`]): the spec, its automaton
/// distance and its step limit.
#[cfg(feature = "mujoco")]
pub(crate) fn eval_rows(dir: &Path) -> Vec<(String, u64, u64)> {
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("r.json")).unwrap()).unwrap();
    r["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| {
            (
                x["spec"].as_str().unwrap().to_string(),
                x["distance"].as_u64().unwrap(),
                x["max_steps"].as_u64().unwrap(),
            )
        })
        .collect()
}

/// `hint2 eval calvin-ur5e` is the same loop as Toy Squares': its specs
/// compiled in-process against the CALVIN env, each reset where its behaviours
/// are feasible, a row per (spec, guide).
#[cfg(feature = "mujoco")]
#[test]
fn eval_runs_the_calvin_experiment() {
    let dir = crate::common::tempdir("calvin-eval");
    let (code, out, err) = eval_into(
        &dir,
        &[
            "eval",
            "calvin-ur5e",
            "--episodes",
            "1",
            "--specs",
            "chained,region",
            "--guides",
            "none",
        ],
    );
    assert_eq!(code, 0, "{err}");
    // A film strip of episode 0 (here of none alone) where the build renders.
    assert_eq!(
        dir.join("strips/calvin-ur5e-chained.png").exists(),
        cfg!(feature = "render"),
        "{err}"
    );
    assert_eq!(
        eval_rows(&dir),
        [
            ("chained".to_string(), 4, 1440),
            ("region".to_string(), 1, 360)
        ]
    );
    assert!(out.contains("| chained | 4 | 1440 |"), "{out}");
}
