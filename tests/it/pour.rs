//! ur5e-pour: the state layout agrees with `specs/ur5e-pour/env.json`, the
//! scene's bowls and unsafe disc agree with the labels and the specs, the
//! dataset format; with the `mujoco` feature also the scene, every expert
//! behaviour from several seeds (with its labels switching at their
//! thresholds), bad actions, and `collect` end to end.

use crate::common::root;
use hint2::env::{Env, Feasible};
use hint2::sim::pour::dataset::{Episode, Segment, episode_json};
use hint2::sim::pour::labels::{
    BOWL_RADIUS, BOWLS, BOX_HALF, BOX_HOME, LABELS, LAYOUT, Label, STATE_DIM, UNSAFE_CENTRE,
    UNSAFE_RADIUS,
};
use hint2::sim::pour::tasks::Behaviour;

fn text(path: &str) -> String {
    std::fs::read_to_string(root().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn state_layout_and_labels_match_env_json() {
    let env = Env::from_json(&text("specs/ur5e-pour/env.json")).expect("valid env.json");
    assert_eq!(env.id.as_deref(), Some("ur5e-pour"));
    assert_eq!(env.state_dim, Some(STATE_DIM));
    assert!((env.dt - 1.0 / 30.0).abs() < 1e-3, "dt {}", env.dt);
    assert_eq!(env.labels, LABELS);
    for l in Label::ALL {
        assert_eq!(env.label_index(l.name()), Some(l.index()));
    }
    for (name, start, len) in LAYOUT {
        let sig = env
            .signals
            .get(name)
            .unwrap_or_else(|| panic!("signal {name}"));
        let want: Vec<u32> = (start..start + len).map(|i| i as u32).collect();
        assert_eq!(sig.index, want, "signal {name}");
    }
    assert_eq!(env.signals.len(), LAYOUT.len(), "no other signals");
    assert!(matches!(env.feasible, Feasible::Exclusive(_)));
    let sets = env.feasible_sets(100).expect("small Σ_M");
    assert_eq!(sets.len(), LABELS.len() + 1);
}

/// The numbers of `key="a b c"` in the `<tag name="name" ...>` element of `xml`.
fn attr(xml: &str, tag: &str, name: &str, key: &str) -> Vec<f64> {
    let at = xml
        .find(&format!("<{tag} name=\"{name}\""))
        .unwrap_or_else(|| panic!("element {tag} {name}"));
    let el = &xml[at..];
    let el = &el[..el.find('>').unwrap()];
    let k = el
        .find(&format!(" {key}=\""))
        .unwrap_or_else(|| panic!("{name} has no {key}: {el}"));
    let v = &el[k + key.len() + 3..];
    v[..v.find('"').unwrap()]
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect()
}

#[test]
fn scene_geometry_matches_the_labels_and_the_specs() {
    let xml = text("scenes/ur5e_pour.xml");
    for (k, name) in ["bowl_left", "bowl_right"].into_iter().enumerate() {
        let p = attr(&xml, "body", name, "pos");
        assert_eq!(&p[..2], &BOWLS[k], "{name}");
        let base = attr(&xml, "geom", &format!("{name}_base"), "size");
        assert_eq!(base[0], BOWL_RADIUS, "{name}");
    }
    assert_eq!(attr(&xml, "geom", "box", "size"), BOX_HALF.to_vec());
    assert_eq!(attr(&xml, "body", "box", "pos"), BOX_HOME.to_vec());
    let disc = attr(&xml, "geom", "unsafe_region", "pos");
    assert_eq!(&disc[..2], &UNSAFE_CENTRE);
    assert_eq!(
        attr(&xml, "geom", "unsafe_region", "size")[0],
        UNSAFE_RADIUS
    );
    let region = text("specs/ur5e-pour/region.spec");
    let want = format!(
        "norm([tcp_pos[0] - {:.2}, tcp_pos[1] - {:.2}]) < {:.2}",
        UNSAFE_CENTRE[0], UNSAFE_CENTRE[1], UNSAFE_RADIUS
    );
    assert!(region.contains(&want), "region.spec must say {want}");
    assert!(
        xml[xml.find("name=\"unsafe_region\"").unwrap()..]
            .starts_with("name=\"unsafe_region\" class=\"marker\""),
        "the marker must not collide"
    );
}

#[test]
fn episode_json_has_the_documented_shape() {
    let s = [0.5; STATE_DIM];
    let ep = Episode {
        states: vec![s, s],
        actions: vec![[0.0; 7]],
        labels: vec![0, Label::BoxGrabbed.bit()],
        segments: vec![Segment {
            behaviour: Behaviour::Grab,
            start: 0,
            end: 1,
            success: true,
        }],
    };
    let v: serde_json::Value = serde_json::from_str(&episode_json(&ep, 3, 17)).unwrap();
    assert_eq!(v["format"], "hint2-pour-episode");
    assert_eq!(v["env"], "ur5e-pour");
    assert_eq!(v["state_dim"], STATE_DIM);
    assert_eq!(v["labels"], serde_json::json!(LABELS));
    assert_eq!(v["label_sets"], serde_json::json!([0, 1]));
    assert_eq!(v["segments"][0]["behaviour"], "grab");
    assert_eq!(v["segments"][0]["label"], "box_grabbed");
    assert_eq!(v["states"].as_array().unwrap().len(), 2);
}

#[cfg(feature = "mujoco")]
mod sim {
    use std::sync::OnceLock;

    use super::*;
    use crate::common::{path_str, run};
    use hint2::sim::pour::env::{PourEnv, Rng};
    use hint2::sim::pour::expert::{Recorder, Style, random_reachable_init};
    use hint2::sim::pour::labels::{
        BOX_TILT, POUR_TILT_DEG, TABLE_Z, grabbed, label_sequence, pouring, spout,
    };
    use hint2::sim::pour::scene::PourScene;

    fn scene() -> &'static PourScene {
        static SCENE: OnceLock<PourScene> = OnceLock::new();
        SCENE.get_or_init(|| match PourScene::load_default() {
            Ok(s) => s,
            Err(e) => panic!("the scene must load (run scripts/setup-mujoco.sh): {e}"),
        })
    }

    #[test]
    fn the_scene_loads_with_the_box_at_rest() {
        let mut env = PourEnv::new(scene()).unwrap();
        let s = env.state();
        let d = (0..3)
            .map(|k| (s[17 + k] - BOX_HOME[k]).abs())
            .fold(0.0, f64::max);
        assert!(d < 0.005, "the box rests at home: {:?}", &s[17..20]);
        assert!(s[BOX_TILT] < 1.0);
        assert!(s[10] > 0.075, "the gripper starts open: {}", s[10]);
        // Standing still for a second leaves the box where it is.
        for _ in 0..30 {
            env.step(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
        }
        let t = env.state();
        assert!((t[19] - s[19]).abs() < 1e-3 && t[BOX_TILT] < 1.0);
    }

    /// A demonstration from `seed`: grab, then `pour`, then place back;
    /// every segment must succeed.
    fn demo(pour: Behaviour, seed: u64) -> Episode {
        let mut env = PourEnv::new(scene()).unwrap();
        let mut rng = Rng::new(seed);
        random_reachable_init(&mut env, &mut rng).unwrap();
        let mut rec = Recorder::new(&env);
        for b in [Behaviour::Grab, pour, Behaviour::PlaceBack] {
            assert!(b.feasible(&env.state()), "{} from seed {seed}", b.name());
            let seg = rec.run(&mut env, b, Style::default(), &mut rng).unwrap();
            assert!(
                seg.success,
                "{} from seed {seed}: {:?}",
                b.name(),
                env.state()
            );
        }
        rec.episode
    }

    /// The recorded labels are the labeler's on the states; every event
    /// happens where its condition starts to hold (thresholds: box lifted
    /// with the gripper closed; tilt past the pouring angle with the spout
    /// inside the bowl's circle); the pours come in `order`.
    fn check(ep: &Episode, order: &[Label]) {
        let states: Vec<Vec<f64>> = ep.states.iter().map(|s| s.to_vec()).collect();
        assert_eq!(label_sequence(&states), ep.labels);
        let mut events = Vec::new();
        for t in 1..states.len() {
            if ep.labels[t] != ep.labels[t - 1] {
                let (s, prev) = (&states[t], &states[t - 1]);
                let l = Label::ALL
                    .into_iter()
                    .find(|l| l.bit() == ep.labels[t])
                    .unwrap();
                match l {
                    Label::BoxGrabbed => assert!(grabbed(s) && !grabbed(prev)),
                    Label::PourLeft | Label::PourRight => {
                        assert!(s[BOX_TILT] >= POUR_TILT_DEG, "tilt {}", s[BOX_TILT]);
                        let k = usize::from(l == Label::PourRight);
                        let p = spout(s);
                        assert!((p[0] - BOWLS[k][0]).hypot(p[1] - BOWLS[k][1]) < BOWL_RADIUS);
                        assert!(p[2] > TABLE_Z);
                        assert_eq!(pouring(s), Some(l));
                        assert_ne!(pouring(prev), Some(l));
                    }
                }
                events.push(l);
            }
        }
        let pours: Vec<Label> = events
            .iter()
            .copied()
            .filter(|l| *l != Label::BoxGrabbed)
            .collect();
        assert_eq!(events.first(), Some(&Label::BoxGrabbed));
        assert_eq!(pours, order);
        for a in &ep.actions {
            assert!(a.iter().all(|x| (-1.0..=1.0).contains(x)), "{a:?}");
        }
    }

    #[test]
    fn expert_pours_left_and_right_from_several_seeds() {
        for seed in [1, 2, 3] {
            check(&demo(Behaviour::PourLeft, seed), &[Label::PourLeft]);
            check(&demo(Behaviour::PourRight, seed + 10), &[Label::PourRight]);
        }
    }

    #[test]
    fn expert_pours_both_bowls() {
        for seed in [4, 5] {
            let ep = demo(Behaviour::PourBoth, seed);
            let pours: Vec<u64> = {
                let mut l: Vec<u64> = ep.labels.clone();
                l.dedup();
                l.into_iter().filter(|&b| b > 1).collect()
            };
            assert_eq!(pours.len(), 2, "two pours: {pours:?}");
            assert_ne!(pours[0], pours[1]);
        }
    }

    /// Replays an episode's recorded actions from the same reset; the largest
    /// difference of a replayed state from the recorded one.
    fn replay_gap(ep: &Episode, seed: u64) -> f64 {
        let mut env = PourEnv::new(scene()).unwrap();
        let mut rng = Rng::new(seed);
        random_reachable_init(&mut env, &mut rng).unwrap();
        let mut gap = 0.0f64;
        for (a, s) in ep.actions.iter().zip(&ep.states[1..]) {
            env.step(a).unwrap();
            let t = env.state();
            gap = gap.max(
                t.iter()
                    .zip(s.iter())
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max),
            );
        }
        gap
    }

    #[test]
    fn dart_records_the_experts_actions_not_the_perturbed_ones() {
        // Without DART the recorded actions are the executed ones: replayed
        // from the same reset they give the same states. With it, the expert
        // still grabs the box, but what ran was perturbed, so the replay of
        // the recorded (expert's) actions drifts from the recorded states.
        for seed in [21, 22] {
            let mut gaps = Vec::new();
            for dart in [0.0, 0.3] {
                let mut env = PourEnv::new(scene()).unwrap();
                let mut rng = Rng::new(seed);
                random_reachable_init(&mut env, &mut rng).unwrap();
                let mut rec = Recorder::new(&env);
                let style = Style {
                    dart,
                    ..Style::default()
                };
                let seg = rec.run(&mut env, Behaviour::Grab, style, &mut rng).unwrap();
                assert!(seg.success, "grab with dart {dart} from seed {seed}");
                gaps.push(replay_gap(&rec.episode, seed));
            }
            assert!(
                gaps[0] < 1e-9,
                "seed {seed}: replay without DART drifts by {}",
                gaps[0]
            );
            assert!(
                gaps[1] > 1e-3,
                "seed {seed}: replay with DART drifts only {}",
                gaps[1]
            );
        }
    }

    #[test]
    fn a_bad_action_is_an_error_that_leaves_the_simulation_alone() {
        let mut env = PourEnv::new(scene()).unwrap();
        let before = env.state();
        let e = env
            .step(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0, 1.0])
            .unwrap_err();
        assert!(e.to_string().contains("action[1]"), "{e}");
        let e = env.step(&[0.0; 6]).unwrap_err();
        assert!(e.to_string().contains("7 entries"), "{e}");
        assert_eq!(env.state(), before);
        assert_eq!(env.steps(), 0);
    }

    #[test]
    fn collect_writes_demonstrations_and_refuses_bad_flags() {
        let out = crate::common::tempdir("pour-collect");
        let (code, stdout, stderr) = run(
            "hint2",
            &[
                "collect",
                "--env",
                "ur5e-pour",
                "--episodes",
                "1",
                "--behaviours",
                "3",
                "--seed",
                "9",
                "--out",
                &path_str(&out),
            ],
        );
        assert_eq!(code, 0, "{stderr}");
        assert!(stdout.contains("place_back"), "{stdout}");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["format"], "hint2-pour-dataset");
        assert_eq!(summary["all"]["attempts"], 3);
        let ep: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("episode_00000.json")).unwrap())
                .unwrap();
        let segs = ep["segments"].as_array().unwrap();
        assert_eq!(segs[0]["behaviour"], "grab");
        assert_eq!(segs[2]["behaviour"], "place_back");
        assert_eq!(
            ep["states"].as_array().unwrap().len(),
            ep["actions"].as_array().unwrap().len() + 1
        );
        let (code, _, stderr) = run(
            "hint2",
            &[
                "collect",
                "--env",
                "ur5e-pour",
                "--episodes",
                "1",
                "--render",
                &path_str(&out.join("frames")),
                "--out",
                &path_str(&out),
            ],
        );
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains("--render"), "{stderr}");
        let _ = std::fs::remove_dir_all(&out);
    }
}
