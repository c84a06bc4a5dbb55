//! calvin-ur5e: the state layout agrees with `specs/calvin/env.json`, labels
//! fire at CALVIN's thresholds, the dataset format, the CLI's errors; with the
//! `mujoco` feature also the scene, the IK, the controller, the light logic,
//! every expert behaviour from a few seeds, bad assets, `collect` end to end
//! and (with `render`) a frame.

use std::path::PathBuf;

use crate::common::{path_str, root, run};
use hint2::env::{Env, Feasible};
use hint2::sim::calvin::dataset::{Episode, Segment, episode_json, write_atomic};
use hint2::sim::calvin::labels::{
    DOOR, DOOR_DELTA, DRAWER, DRAWER_DELTA, LABELS, LAYOUT, LED, LIGHTBULB, Label, Labeler,
    STATE_DIM, label_sequence,
};
use hint2::sim::calvin::tasks::Behaviour;

/// A fresh, empty scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hint2-calvin-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

fn calvin_env() -> Env {
    let text = std::fs::read_to_string(root().join("specs/calvin/env.json")).expect("env.json");
    Env::from_json(&text).expect("valid env.json")
}

#[test]
fn state_layout_and_labels_match_env_json() {
    let env = calvin_env();
    assert_eq!(env.id.as_deref(), Some("calvin-ur5e"));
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
    // Σ_M: the empty set and the singletons.
    assert!(matches!(env.feasible, Feasible::Exclusive(_)));
    let sets = env.feasible_sets(1000).expect("small Σ_M");
    assert_eq!(sets.len(), LABELS.len() + 1);
    assert!(sets.iter().all(|s| s.count_ones() <= 1));
}

fn floats_after(text: &str, key: &str) -> Vec<f64> {
    let at = text
        .find(key)
        .unwrap_or_else(|| panic!("`{key}` not found"));
    let rest = &text[at + key.len()..];
    let end = rest.find([']', '"']).expect("end of list");
    rest[..end]
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().unwrap_or_else(|_| panic!("number `{t}`")))
        .collect()
}

#[test]
fn region_spec_box_matches_the_scene_marker() {
    let spec = std::fs::read_to_string(root().join("specs/calvin/region.spec")).unwrap();
    let scene = std::fs::read_to_string(root().join("scenes/calvin_ur5e.xml")).unwrap();
    let c = floats_after(&spec, "let c = [");
    let h = floats_after(&spec, "let h = [");
    let marker_at = scene
        .find("<geom name=\"unsafe_region\"")
        .expect("unsafe_region marker");
    let marker = &scene[marker_at..];
    let marker = &marker[..marker.find("/>").expect("end of geom")];
    assert_eq!(floats_after(marker, "pos=\""), c);
    assert_eq!(floats_after(marker, "size=\""), h);
    assert!(
        marker.contains("class=\"marker\""),
        "the marker must not collide: {marker}"
    );
}

fn state(door: f64, drawer: f64, light: bool, led: bool) -> Vec<f64> {
    let mut s = vec![0.0; STATE_DIM];
    s[DOOR] = door;
    s[DRAWER] = drawer;
    s[LIGHTBULB] = f64::from(u8::from(light));
    s[LED] = f64::from(u8::from(led));
    s
}

#[test]
fn labels_fire_at_the_thresholds_and_hold_until_the_next() {
    // The door: 0.15 from its extreme, in both directions.
    let mut l = Labeler::new(&state(0.02, 0.0, false, false));
    assert_eq!(l.current(), None);
    assert_eq!(l.update(&state(0.01, 0.0, false, false)), None);
    assert_eq!(
        l.update(&state(0.01 + DOOR_DELTA - 0.001, 0.0, false, false)),
        None
    );
    assert_eq!(
        l.update(&state(0.01 + DOOR_DELTA, 0.0, false, false)),
        Some(Label::DoorLeft)
    );
    assert_eq!(l.update(&state(0.26, 0.0, false, false)), None);
    assert_eq!(l.current(), Some(Label::DoorLeft), "the label holds");
    assert_eq!(
        l.update(&state(0.26 - DOOR_DELTA, 0.0, false, false)),
        Some(Label::DoorRight)
    );
    // The drawer: 0.12.
    assert_eq!(
        l.update(&state(0.11, DRAWER_DELTA - 0.001, false, false)),
        None
    );
    assert_eq!(
        l.update(&state(0.11, DRAWER_DELTA, false, false)),
        Some(Label::DrawerOpen)
    );
    assert_eq!(l.current_set(), Label::DrawerOpen.bit());
    // Light changes.
    assert_eq!(
        l.update(&state(0.11, 0.12, true, false)),
        Some(Label::SwitchOn)
    );
    assert_eq!(
        l.update(&state(0.11, 0.12, false, false)),
        Some(Label::SwitchOff)
    );
    assert_eq!(
        l.update(&state(0.11, 0.12, false, true)),
        Some(Label::ButtonPressed)
    );
    assert_eq!(
        l.update(&state(0.11, 0.12, false, false)),
        Some(Label::ButtonPressed),
        "every toggle is a press"
    );
    assert_eq!(l.update(&state(0.11, 0.12, false, false)), None);
    assert_eq!(l.current(), Some(Label::ButtonPressed));
}

#[test]
fn label_sequences_hold_one_label_at_a_time() {
    let states: Vec<Vec<f64>> = [0.0, 0.05, 0.13, 0.16, 0.1, 0.03, 0.0]
        .iter()
        .map(|&d| state(0.0, d, false, false))
        .collect();
    let seq = label_sequence(&states);
    let open = Label::DrawerOpen.bit();
    let close = Label::DrawerClose.bit();
    assert_eq!(seq, [0, 0, open, open, open, close, close]);
    assert!(label_sequence(&[]).is_empty());
}

#[test]
fn oracle_needs_the_label_event_and_the_end_condition() {
    let start = state(0.0, 0.01, false, false);
    let end = state(0.0, 0.15, false, false);
    assert!(Behaviour::DrawerOpen.feasible(&start));
    assert!(!Behaviour::DrawerClose.feasible(&start));
    assert!(Behaviour::DrawerOpen.succeeded(&start, &end, &[Label::DrawerOpen]));
    assert!(!Behaviour::DrawerOpen.succeeded(&start, &end, &[]));
    assert!(!Behaviour::DrawerOpen.succeeded(&start, &start, &[Label::DrawerOpen]));
    let on = state(0.0, 0.0, false, true);
    let off = state(0.0, 0.0, false, false);
    assert!(Behaviour::ButtonOn.succeeded(&off, &on, &[Label::ButtonPressed]));
    assert!(!Behaviour::ButtonOff.succeeded(&off, &on, &[Label::ButtonPressed]));
    for b in Behaviour::ALL {
        assert_eq!(Behaviour::from_name(b.name()), Some(b));
    }
    assert_eq!(Behaviour::from_name("fly"), None);
}

#[test]
fn episode_json_has_the_documented_shape() {
    let mut ep = Episode::default();
    let mut s = [0.0; STATE_DIM];
    ep.states.push(s);
    s[DRAWER] = 0.13;
    ep.states.push(s);
    ep.actions.push([0.5, 0.0, -0.25, 0.0, 0.0, 0.1, -1.0]);
    ep.labels = vec![0, Label::DrawerOpen.bit()];
    ep.segments.push(Segment {
        behaviour: Behaviour::DrawerOpen,
        start: 0,
        end: 1,
        success: true,
    });
    let v: serde_json::Value = serde_json::from_str(&episode_json(&ep, 3, 42)).unwrap();
    assert_eq!(v["format"], "hint2-calvin-episode");
    assert_eq!(v["version"], 1);
    assert_eq!(v["episode"], 3);
    assert_eq!(v["seed"], 42);
    assert_eq!(v["state_dim"], STATE_DIM);
    assert_eq!(v["labels"], serde_json::json!(LABELS));
    assert_eq!(v["states"].as_array().unwrap().len(), 2);
    assert_eq!(v["states"][1][DRAWER].as_f64().unwrap() as f32, 0.13f32);
    assert_eq!(v["actions"][0][6], -1.0);
    assert_eq!(v["label_sets"], serde_json::json!([0, 8]));
    assert_eq!(v["segments"][0]["behaviour"], "drawer_open");
    assert_eq!(v["segments"][0]["label"], "drawer_open");
    assert_eq!(v["segments"][0]["success"], true);
}

#[test]
fn atomic_writes_leave_no_temporary_file_and_report_errors() {
    let dir = scratch("atomic");
    let p = dir.join("x.json");
    write_atomic(&p, "{}\n").unwrap();
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "{}\n");
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    let e = write_atomic(&dir.join("missing/x.json"), "{}").unwrap_err();
    assert!(e.contains("cannot write") && e.contains("missing"), "{e}");
}

#[test]
fn unknown_env_ids_are_usage_errors() {
    let out = scratch("unknown-env");
    for args in [
        vec![
            "collect",
            "--env",
            "calvin",
            "--episodes",
            "1",
            "--out",
            &path_str(&out),
        ],
        vec!["bench-env", "--env", "toy-squares"],
    ] {
        let (code, _, stderr) = run("hint2", &args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(
            stderr.contains("unknown env") && stderr.contains("calvin-ur5e"),
            "{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let (code, _, stderr) = run(
        "hint2",
        &[
            "collect",
            "--env",
            "calvin-ur5e",
            "--episodes",
            "1",
            "--out",
            &path_str(&out),
            "--noise=-1",
        ],
    );
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--noise"), "{stderr}");
    // DART demonstrations are ur5e-pour's expert's; a bad --dart names the flag.
    for (dart, what) in [("0.2", "only ur5e-pour"), ("nan", "between 0 and 1")] {
        let (code, _, stderr) = run(
            "hint2",
            &[
                "collect",
                "--env",
                "calvin-ur5e",
                "--episodes",
                "1",
                "--out",
                &path_str(&out),
                "--dart",
                dart,
            ],
        );
        assert_eq!(code, 2, "{stderr}");
        assert!(
            stderr.contains("--dart") && stderr.contains(what),
            "{stderr}"
        );
    }
}

#[cfg(not(feature = "mujoco"))]
#[test]
fn without_the_mujoco_feature_sim_commands_say_how_to_get_it() {
    let out = scratch("no-mujoco");
    for args in [
        vec![
            "collect",
            "--env",
            "calvin-ur5e",
            "--episodes",
            "1",
            "--out",
            &path_str(&out),
        ],
        vec!["bench-env", "--env", "calvin-ur5e"],
    ] {
        let (code, _, stderr) = run("hint2", &args);
        assert_eq!(code, 2, "{stderr}");
        assert!(
            stderr.contains("built without MuJoCo support; run scripts/setup-mujoco.sh and build with --features mujoco"),
            "{stderr}"
        );
    }
}

#[cfg(feature = "mujoco")]
mod sim {
    //! Tests on the MuJoCo model, loaded once for the test binary.

    use std::sync::OnceLock;

    use super::*;
    use hint2::sim::calvin::control::{self, Ik, Pose, WORKSPACE};
    use hint2::sim::calvin::env::{CalvinEnv, DOWN, HOME_Q, InitState, NEUTRAL_TCP, Rng};
    use hint2::sim::calvin::expert::{Recorder, Style, random_reachable_init};
    use hint2::sim::calvin::labels::{BUTTON, GRIPPER_WIDTH, SWITCH, TCP_POS, TCP_TILT};
    use hint2::sim::calvin::scene::{Assets, Scene};

    fn scene() -> &'static Scene {
        static SCENE: OnceLock<Scene> = OnceLock::new();
        SCENE.get_or_init(|| match Scene::load_default() {
            Ok(s) => s,
            Err(e) => panic!("the scene must load (run scripts/setup-mujoco.sh): {e}"),
        })
    }

    fn dist(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt()
    }

    #[test]
    fn the_scene_loads_with_robot_gripper_and_objects() {
        let s = scene();
        let m = &s.model;
        assert_eq!(m.ffi().nu, 7, "six arm servos and the gripper");
        assert_eq!(m.ffi().nmocap, 2, "the two lit shells");
        let env = CalvinEnv::new(s).unwrap();
        let st = env.state();
        assert!(
            dist(&st[TCP_POS..TCP_POS + 3], &NEUTRAL_TCP) < 0.005,
            "{st:?}"
        );
        assert!(st[TCP_TILT] < 1.0, "pointing down: {}", st[TCP_TILT]);
        assert!(
            (0.08..0.09).contains(&st[GRIPPER_WIDTH]),
            "open: {}",
            st[GRIPPER_WIDTH]
        );
        for idx in [DOOR, DRAWER, SWITCH, LIGHTBULB, LED] {
            assert_eq!(st[idx], 0.0, "index {idx}");
        }
        assert!(
            st[BUTTON].abs() < 1e-3,
            "the button rests up: {}",
            st[BUTTON]
        );
    }

    #[test]
    fn ik_reaches_targets_within_tolerance() {
        let s = scene();
        let mut ik = Ik::new(s);
        let mut rng = Rng::new(11);
        let mut targets = vec![
            [0.15, 0.272, 0.735],
            [-0.12, 0.272, 0.735],
            [0.28, -0.215, 0.51],
            [-0.40, 0.15, 0.672],
            [0.12, 0.12, 0.64],
        ];
        for _ in 0..8 {
            targets.push([
                rng.range(-0.3, 0.3),
                rng.range(-0.1, 0.25),
                rng.range(0.65, 0.95),
            ]);
        }
        for p in targets {
            let yaw = rng.range(-0.4, 0.4);
            let target = Pose {
                pos: p,
                rot: control::mat_mul(&control::rot_exp(&[0.0, 0.0, yaw]), &DOWN),
            };
            let r = ik.solve(&target, &HOME_Q, 300);
            assert!(r.pos_err < 1e-3 && r.rot_err < 1e-2, "{p:?}: {r:?}");
            let fk = ik.fk(&r.q);
            assert!(dist(&fk.pos, &p) < 1e-3, "{p:?} vs {:?}", fk.pos);
            for (k, &(lo, hi)) in ik.limits().iter().enumerate() {
                assert!((lo..=hi).contains(&r.q[k]), "joint {k}: {}", r.q[k]);
            }
        }
    }

    #[test]
    fn relative_actions_move_and_turn_the_tcp() {
        let mut env = CalvinEnv::new(scene()).unwrap();
        let p0 = env.tcp().pos;
        for _ in 0..3 {
            env.step(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
            let lead = control::norm(&control::sub(&env.reference().pos, &env.tcp().pos));
            assert!(lead <= control::MAX_LEAD + 1e-9, "{lead}");
        }
        // The reference moved 3 × 0.02 m; let the arm catch up.
        for _ in 0..30 {
            env.step(&[0.0; 7]).unwrap();
        }
        let p1 = env.tcp().pos;
        assert!((p1[0] - p0[0] - 0.06).abs() < 0.003, "{p0:?} -> {p1:?}");
        assert!((p1[1] - p0[1]).abs() < 0.005 && (p1[2] - p0[2]).abs() < 0.005);
        // +z rotation: 4 × 0.05 rad of yaw about the desk's z axis.
        let r0 = env.tcp().rot;
        for _ in 0..4 {
            env.step(&[0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0]).unwrap();
        }
        for _ in 0..30 {
            env.step(&[0.0; 7]).unwrap();
        }
        let turn = control::rot_error(&env.tcp().rot, &r0);
        assert!((turn[2] - 0.2).abs() < 0.01, "{turn:?}");
        assert!(turn[0].abs() < 0.01 && turn[1].abs() < 0.01, "{turn:?}");
        // Closing the gripper narrows it.
        for _ in 0..20 {
            env.step(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap();
        }
        assert!(
            env.state()[GRIPPER_WIDTH] < 0.01,
            "{}",
            env.state()[GRIPPER_WIDTH]
        );
    }

    #[test]
    fn the_controller_keeps_workspace_and_joint_limits() {
        let mut env = CalvinEnv::new(scene()).unwrap();
        let limits = Ik::new(scene()).limits();
        for _ in 0..60 {
            env.step(&[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
            let r = env.reference().pos;
            for k in 0..3 {
                assert!(WORKSPACE[k][0] <= r[k] && r[k] <= WORKSPACE[k][1], "{r:?}");
            }
            let q = env.joint_targets();
            for k in 0..6 {
                assert!(
                    limits[k].0 <= q[k] && q[k] <= limits[k].1,
                    "joint {k}: {q:?}"
                );
            }
        }
        assert!((env.reference().pos[2] - WORKSPACE[2][1]).abs() < 1e-9);
        // Out-of-range numbers are clipped, malformed actions refused.
        env.step(&[50.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
        let e = env
            .step(&[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
            .unwrap_err();
        assert!(e.to_string().contains("action[0]"), "{e}");
        let e = env.step(&[0.0; 6]).unwrap_err();
        assert!(e.to_string().contains("7 entries"), "{e}");
    }

    #[test]
    fn lights_follow_switch_and_button() {
        let mut env = CalvinEnv::new(scene()).unwrap();
        let mut init = InitState::neutral();
        init.switch = 0.05;
        init.led = true;
        env.reset(&init).unwrap();
        assert_eq!((env.state()[LIGHTBULB], env.state()[LED]), (1.0, 1.0));
        init.switch = 0.04;
        env.reset(&init).unwrap();
        assert_eq!(env.state()[LIGHTBULB], 0.0);
        init.drawer = 0.2;
        let e = env.reset(&init).unwrap_err();
        assert!(e.to_string().contains("drawer"), "{e}");
        init.drawer = 0.0;
        init.tcp.pos = [2.0, 0.0, 0.8];
        let e = env.reset(&init).unwrap_err();
        assert!(e.to_string().contains("out of reach"), "{e}");
    }

    /// Runs `b` from a random feasible state of `seed`; returns the episode.
    fn attempt(b: Behaviour, seed: u64) -> Episode {
        let mut env = CalvinEnv::new(scene()).unwrap();
        let mut rng = Rng::new(seed);
        loop {
            random_reachable_init(&mut env, &mut rng).unwrap();
            if b.feasible(&env.state()) {
                break;
            }
        }
        let mut rec = Recorder::new(&env);
        let seg = rec.run(&mut env, b, Style::default(), &mut rng).unwrap();
        let ep = rec.episode;
        assert!(
            seg.success,
            "{} from seed {seed}: end state {:?}",
            b.name(),
            ep.states.last()
        );
        ep
    }

    /// The label sets recorded are those the labeler computes from the states,
    /// and the behaviour's label holds at the end.
    fn check_labels(b: Behaviour, ep: &Episode) {
        let states: Vec<Vec<f64>> = ep.states.iter().map(|s| s.to_vec()).collect();
        assert_eq!(label_sequence(&states), ep.labels);
        assert_eq!(
            ep.labels.last().copied(),
            Some(b.label().bit()),
            "{}",
            b.name()
        );
        assert_eq!(ep.states.len(), ep.actions.len() + 1);
        for a in &ep.actions {
            assert!(a.iter().all(|x| (-1.0..=1.0).contains(x)), "{a:?}");
        }
    }

    fn behaviour_from_seeds(b: Behaviour, seeds: &[u64]) {
        for &seed in seeds {
            let ep = attempt(b, seed);
            check_labels(b, &ep);
        }
    }

    #[test]
    fn expert_buttons() {
        behaviour_from_seeds(Behaviour::ButtonOn, &[1, 2]);
        behaviour_from_seeds(Behaviour::ButtonOff, &[3, 4]);
    }

    #[test]
    fn expert_switch() {
        behaviour_from_seeds(Behaviour::SwitchOn, &[1, 2]);
        behaviour_from_seeds(Behaviour::SwitchOff, &[3, 4]);
    }

    #[test]
    fn expert_drawer_and_its_label_threshold() {
        for (b, seed) in [
            (Behaviour::DrawerOpen, 1),
            (Behaviour::DrawerOpen, 2),
            (Behaviour::DrawerClose, 3),
            (Behaviour::DrawerClose, 4),
        ] {
            let ep = attempt(b, seed);
            check_labels(b, &ep);
            // The label appears at the first state 0.12 m past the extreme so far.
            let sign = if b == Behaviour::DrawerOpen {
                1.0
            } else {
                -1.0
            };
            let x: Vec<f64> = ep.states.iter().map(|s| sign * s[DRAWER]).collect();
            let mut lowest = x[0];
            let first = (0..x.len())
                .find(|&t| {
                    lowest = lowest.min(x[t]);
                    x[t] - lowest >= DRAWER_DELTA - 1e-9
                })
                .expect("the drawer moved 0.12 m");
            assert_eq!(ep.labels[first], b.label().bit());
            assert_eq!(ep.labels[first - 1], 0, "not before the threshold");
        }
    }

    #[test]
    fn expert_door() {
        behaviour_from_seeds(Behaviour::DoorLeft, &[1, 2]);
        behaviour_from_seeds(Behaviour::DoorRight, &[3, 4]);
    }

    #[test]
    fn bad_assets_and_scene_files_are_clear_errors() {
        let dir = scratch("assets");
        let good = Assets::default_assets();
        let mut a = good.clone();
        a.gripper = dir.join("nope/2f85.xml");
        let e = Scene::load(&a).unwrap_err().to_string();
        assert!(
            e.contains("missing asset") && e.contains("setup-mujoco.sh"),
            "{e}"
        );
        let mut a = good.clone();
        a.scene = dir.join("absent.xml");
        let e = Scene::load(&a).unwrap_err().to_string();
        assert!(e.contains("not found") && e.contains("absent.xml"), "{e}");
        let corrupt = dir.join("corrupt.xml");
        std::fs::write(&corrupt, "<mujoco><worldbody><body></mujoco").unwrap();
        let mut a = good.clone();
        a.scene = corrupt;
        let e = Scene::load(&a).unwrap_err().to_string();
        assert!(
            e.contains("cannot load scene") && e.contains("corrupt.xml"),
            "{e}"
        );
        let bare = dir.join("bare.xml");
        std::fs::write(
            &bare,
            "<mujoco><worldbody><geom size=\"1 1 0.1\" type=\"plane\"/></worldbody></mujoco>",
        )
        .unwrap();
        let mut a = good;
        a.scene = bare;
        let e = Scene::load(&a).unwrap_err().to_string();
        assert!(e.contains("ur5e/attachment_site"), "{e}");
    }

    #[test]
    fn collect_writes_a_consistent_dataset() {
        let out = scratch("collect");
        let (code, stdout, stderr) = run(
            "hint2",
            &[
                "collect",
                "--env",
                "calvin-ur5e",
                "--episodes",
                "1",
                "--behaviours",
                "2",
                "--seed",
                "7",
                "--out",
                &path_str(&out),
            ],
        );
        assert_eq!(code, 0, "{stderr}");
        assert!(
            stdout.contains("behaviour") && stdout.contains("drawer_open"),
            "{stdout}"
        );
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["format"], "hint2-calvin-dataset");
        assert_eq!(summary["all"]["attempts"], 2);
        let ep: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("episode_00000.json")).unwrap())
                .unwrap();
        let states = ep["states"].as_array().unwrap();
        let actions = ep["actions"].as_array().unwrap();
        assert_eq!(states.len(), actions.len() + 1);
        assert_eq!(ep["label_sets"].as_array().unwrap().len(), states.len());
        let segs = ep["segments"].as_array().unwrap();
        assert_eq!(segs.len(), 2);
        assert_eq!(segs[0]["start"], 0);
        assert_eq!(segs[0]["end"], segs[1]["start"]);
        assert_eq!(segs[1]["end"].as_u64().unwrap() as usize, actions.len());
        let n_ok = segs.iter().filter(|s| s["success"] == true).count();
        assert_eq!(summary["all"]["successes"], n_ok);
        // A file where the output folder should be.
        let file = out.join("summary.json");
        let (code, _, stderr) = run(
            "hint2",
            &[
                "collect",
                "--env",
                "calvin-ur5e",
                "--episodes",
                "1",
                "--out",
                &path_str(&file),
            ],
        );
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains("not a folder"), "{stderr}");
    }

    #[cfg(not(feature = "render"))]
    #[test]
    fn render_without_the_render_feature_is_a_usage_error() {
        let out = scratch("no-render");
        let (code, _, stderr) = run(
            "hint2",
            &[
                "collect",
                "--env",
                "calvin-ur5e",
                "--episodes",
                "1",
                "--out",
                &path_str(&out),
                "--render",
                &path_str(&out.join("f")),
            ],
        );
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains("--features render"), "{stderr}");
    }

    /// Start conditions: a behaviour's name resets where that behaviour can
    /// be done (button_on: the LED off; button_off: on), `tcp_tilt_20deg`
    /// starts with the tool tilted 20° (± 5°, the predicate of angle.spec);
    /// the same seed gives the same start.
    #[test]
    fn start_conditions_hold_at_their_resets() {
        use hint2::runtime::episode::Plant;
        use hint2::sim::calvin::plant::{CalvinPlant, StartCondition};
        let cond = |n: &str| StartCondition::from_name(n).unwrap();
        for seed in 0..6 {
            for (name, check) in [
                (
                    "button_on",
                    (|s: &[f64]| s[LED] < 0.5) as fn(&[f64]) -> bool,
                ),
                ("button_off", |s| s[LED] > 0.5),
                ("drawer_open", |s| s[DRAWER] < 0.04),
                ("tcp_tilt_20deg", |s| (s[TCP_TILT] - 20.0).abs() < 5.0),
                ("gripper_open", |s| s[GRIPPER_WIDTH] > 0.06),
            ] {
                let p = CalvinPlant::reset_feasible(scene(), &mut Rng::new(seed), &[cond(name)])
                    .unwrap();
                assert!(check(&p.state()), "{name}, seed {seed}: {:?}", p.state());
                let again =
                    CalvinPlant::reset_feasible(scene(), &mut Rng::new(seed), &[cond(name)])
                        .unwrap();
                assert_eq!(p.state(), again.state(), "{name}, seed {seed}");
            }
        }
        // Play resets tilt the tool by at most about 10°.
        let p = CalvinPlant::reset(scene(), &mut Rng::new(3)).unwrap();
        assert!(p.state()[TCP_TILT] < 12.0);
        let world = hint2::sim::World::new("calvin-ur5e").unwrap();
        let e = world
            .check_feasible(&["button_onn".to_string()])
            .unwrap_err();
        assert!(e.contains("the behaviours: button_on, button_off"), "{e}");
    }

    /// The dynaguide goals file (specs/calvin/goals.json) holds, for each
    /// behaviour, final states of demonstrations that did it (the oracle's
    /// end condition holds in each), and `hint2 goals` regenerates its first
    /// states from the same seed; the itps goal is the expert's grasp point
    /// of the object as it is at the start.
    #[test]
    fn goal_states_come_from_successful_demonstrations() {
        use hint2::runtime::goal::GoalFile;
        let path = root().join("specs/calvin/goals.json");
        let f = GoalFile::load(&path, "calvin-ur5e", STATE_DIM).unwrap();
        assert_eq!(f.behaviours.len(), 8);
        for b in Behaviour::ALL {
            let states = f.states(b.name()).unwrap();
            assert!(states.len() >= 8, "{}", b.name());
            for s in states {
                let ok = match b {
                    Behaviour::ButtonOn => s[LED] > 0.5,
                    Behaviour::ButtonOff => s[LED] < 0.5,
                    Behaviour::SwitchOn => s[LIGHTBULB] > 0.5,
                    Behaviour::SwitchOff => s[LIGHTBULB] < 0.5,
                    Behaviour::DrawerOpen => s[DRAWER] >= DRAWER_DELTA,
                    Behaviour::DrawerClose => s[DRAWER] <= 0.16 - DRAWER_DELTA,
                    Behaviour::DoorLeft => s[DOOR] >= DOOR_DELTA,
                    Behaviour::DoorRight => s[DOOR] <= 0.27 - DOOR_DELTA,
                };
                assert!(ok, "{}: {s:?}", b.name());
            }
        }
        let dir = scratch("goals");
        let out = dir.join("g.json");
        let (code, _, err) = run(
            "hint2",
            &[
                "goals",
                "--env",
                "calvin-ur5e",
                "--per-behaviour",
                "2",
                "--out",
                &path_str(&out),
            ],
        );
        assert_eq!(code, 0, "{err}");
        let g = GoalFile::load(&out, "calvin-ur5e", STATE_DIM).unwrap();
        for b in Behaviour::ALL {
            assert_eq!(
                g.states(b.name()).unwrap(),
                &f.states(b.name()).unwrap()[..2],
                "{}",
                b.name()
            );
        }
        let world = hint2::sim::World::new("calvin-ur5e").unwrap();
        let mut s = vec![0.0; STATE_DIM];
        s[DOOR] = 0.05;
        let goal = world.goal("door_left", &s, &[]).unwrap();
        let p = goal.point.unwrap();
        assert_eq!(p.at, [0, 1, 2]);
        assert!(dist(&p.xyz, &[0.10, 0.272, 0.735]) < 1e-9, "{:?}", p.xyz);
        let e = world.goal("door_up", &s, &[]).unwrap_err();
        assert!(e.contains("the goals are: button_on"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[cfg(feature = "render")]
    #[test]
    fn a_frame_renders_to_png() {
        use hint2::sim::calvin::render::Frames;
        let mut frames = match Frames::new(scene()) {
            Ok(f) => f,
            Err(e) => {
                eprintln!("skipping: no offscreen GL here: {e}");
                return;
            }
        };
        let mut env = CalvinEnv::new(scene()).unwrap();
        let dir = scratch("frame");
        let p = dir.join("f.png");
        frames.write(&mut env, &p).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert!(bytes.len() > 10_000, "{} bytes", bytes.len());
    }
}
