#![cfg(feature = "train")]
//! End-to-end smoke run of the trainer (tiny preset, a few rounds): fixed seeds give the same
//! model whatever the thread count, a resumed run equals the uninterrupted one, and the exported
//! ONNX model run by ONNX Runtime gives the trainer's forward pass to 1e-5 on random and real
//! inputs. Also: the shipped model's contract and provenance.

mod netcdf_common;

use std::path::{Path, PathBuf};

use candle_core::{Device, Tensor};
use ocean_nav::controllers::policy::{read_onnx, ObservationHistory, Policy, RuntimeOptions};
use ocean_nav::training::scenario::draw_scenario;
use ocean_nav::training::{run, RunPaths, TrainConfig, Trainer};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(Path::parent).expect("target/<profile>").join("training-tests").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

fn ort_options() -> RuntimeOptions {
    let path = std::env::var_os("ORT_DYLIB_PATH").filter(|p| !p.is_empty()).map(PathBuf::from).unwrap_or_else(|| {
        let record = root().join(".venv/onnxruntime-path");
        let text = std::fs::read_to_string(&record).unwrap_or_else(|e| panic!("{}: {e}; run scripts/setup.sh", record.display()));
        PathBuf::from(text.trim())
    });
    RuntimeOptions { library_path: Some(path), ..RuntimeOptions::default() }
}

fn tiny(rounds: usize, threads: usize) -> TrainConfig {
    let mut c = TrainConfig::preset("tiny").unwrap();
    c.rounds = rounds;
    c.threads = threads;
    c.seed = 5;
    c
}

fn same_weights(a: &Trainer, b: &Trainer) -> bool {
    a.weights().unwrap() == b.weights().unwrap()
}

/// The trainer's probabilities `[n, K]` for flat inputs.
fn trainer_probs(t: &Trainer, n: usize, field: &[f32], vehicle: &[f32]) -> Vec<f32> {
    let spec = t.net().spec();
    let f = Tensor::from_slice(field, spec.field_shape(n).as_slice(), &Device::Cpu).unwrap();
    let v = Tensor::from_slice(vehicle, spec.vehicle_shape(n).as_slice(), &Device::Cpu).unwrap();
    t.net().probs(&f, &v).unwrap().flatten_all().unwrap().to_vec1().unwrap()
}

#[test]
fn tiny_training_is_reproducible_resumable_and_exports_an_equivalent_onnx_model() {
    let dir_a = scratch("a");
    let a = run(tiny(2, 2), &RunPaths::in_dir(&dir_a), false, false).unwrap();
    assert_eq!(a.logs().len(), 3, "warm start + 2 rounds");
    assert_eq!(a.logs()[0].phase, "warm_start");
    assert!(a.logs()[0].guide_episodes > 0 && a.logs()[1].policy_episodes > 0);
    let log = std::fs::read_to_string(dir_a.join("train_log.jsonl")).unwrap();
    assert_eq!(log.lines().count(), 3);
    for line in log.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(v["mean_loss"].as_f64().unwrap().is_finite());
    }
    // Each round restarts the guide from a state the policy visited, and the guide is asked at
    // every on-policy step (its command recorded beside the policy's action).
    assert!(a.logs()[1..].iter().all(|l| l.guide_restart_episodes == 1 && l.guide_episodes == 2), "{:?}", a.logs());
    let episodes = std::fs::read_to_string(dir_a.join("checkpoint/episodes.jsonl")).unwrap();
    let mut relabelled = 0;
    for line in episodes.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let steps = v["episode"]["steps"].as_array().unwrap();
        assert!(steps.iter().all(|s| s["guide_turn_rate_radps"].as_f64().is_some_and(f64::is_finite)), "a step without a guide command");
        relabelled += usize::from(v["episode"]["source"] == "policy");
    }
    assert!(relabelled > 0, "no on-policy episode in the replay");
    // Training moved the weights away from the seeded initialisation.
    let fresh = Trainer::new(tiny(2, 2)).unwrap();
    assert!(!same_weights(&a, &fresh));

    // Same seed, one worker thread: the same model.
    let b = run(tiny(2, 1), &RunPaths::in_dir(&scratch("b")), false, false).unwrap();
    assert!(same_weights(&a, &b), "a fixed seed must give the same model");
    // Another seed: another model.
    let mut other = tiny(2, 2);
    other.seed = 6;
    let o = run(other, &RunPaths::in_dir(&scratch("o")), false, false).unwrap();
    assert!(!same_weights(&a, &o));

    // Stop after one round, resume for the second: the same model as the uninterrupted run.
    let dir_c = scratch("c");
    let c1 = run(tiny(1, 2), &RunPaths::in_dir(&dir_c), false, false).unwrap();
    assert_eq!(c1.completed_round(), Some(1));
    drop(c1);
    let c = run(tiny(2, 2), &RunPaths::in_dir(&dir_c), true, false).unwrap();
    assert_eq!(c.completed_round(), Some(2));
    assert_eq!(c.replay_len(), a.replay_len());
    assert!(same_weights(&a, &c), "a resumed run must equal the uninterrupted one");
    assert_eq!(std::fs::read_to_string(dir_c.join("train_log.jsonl")).unwrap().lines().count(), 3);

    // Export, read back, run through ONNX Runtime.
    let model = dir_a.join("tiny.onnx");
    ocean_nav::controllers::policy::write_onnx(&model, &a.weights().unwrap(), a.contract()).unwrap();
    let (contract, weights) = read_onnx(&std::fs::read(&model).unwrap()).unwrap();
    assert_eq!(&contract, a.contract());
    assert_eq!(weights, a.weights().unwrap());
    let policy = Policy::load(&model, &ort_options()).unwrap();
    let spec = a.net().spec().clone();
    let k = spec.num_actions;
    // Random inputs.
    let n = 5;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let field: Vec<f32> = (0..n * spec.field_len()).map(|_| rng.random_range(-1.0f32..1.0)).collect();
    let vehicle: Vec<f32> = (0..n * spec.vehicle_len()).map(|_| rng.random_range(-1.0f32..1.0)).collect();
    let mut ort = vec![0.0f32; n * k];
    policy.run(n, &field, &vehicle, &mut ort).unwrap();
    let ours = trainer_probs(&a, n, &field, &vehicle);
    let worst = ort.iter().zip(&ours).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "random inputs: |ORT − trainer| = {worst:e}");
    // Real inputs: observations along a scenario's first steps, built by the observation builder.
    let scenario = draw_scenario(&a.config().scenario, &mut ChaCha8Rng::seed_from_u64(11)).unwrap();
    let field_model = scenario.field().unwrap();
    let m = scenario.mission;
    let mut history = ObservationHistory::new(a.builder());
    let (mut f_real, mut v_real) = (vec![0.0f32; 4 * spec.field_len()], vec![0.0f32; 4 * spec.vehicle_len()]);
    let glider = m.glider;
    let mut state = m.start;
    for step in 0..4 {
        let t = m.start_time_s + step as f64 * m.dt_s;
        history.observe(a.builder(), field_model.as_ref(), &state, glider.speed_mps, m.goal_in_world_m, t).unwrap();
        let (fl, vl) = (spec.field_len(), spec.vehicle_len());
        history.write_inputs(&mut f_real[step * fl..(step + 1) * fl], &mut v_real[step * vl..(step + 1) * vl]).unwrap();
        state = glider.step(field_model.as_ref(), &state, 0.01, t, m.dt_s).unwrap().next;
    }
    let mut ort = vec![0.0f32; 4 * k];
    policy.run(4, &f_real, &v_real, &mut ort).unwrap();
    let ours = trainer_probs(&a, 4, &f_real, &v_real);
    let worst = ort.iter().zip(&ours).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "real inputs: |ORT − trainer| = {worst:e}");
}

#[test]
fn config_files_and_presets_are_checked() {
    let dir = scratch("config");
    let toml = dir.join("c.toml");
    std::fs::write(&toml, "preset = \"tiny\"\nrounds = 7\n[scenario]\nsteps = 30\n").unwrap();
    let c = TrainConfig::from_file(&toml).unwrap();
    assert_eq!((c.preset.as_str(), c.rounds, c.scenario.steps, c.patch_size), ("tiny", 7, 30, 16));
    let json = dir.join("c.json");
    std::fs::write(&json, r#"{"preset": "paper", "seed": 9}"#).unwrap();
    let p = TrainConfig::from_file(&json).unwrap();
    assert_eq!((p.optimiser.learning_rate, p.batch_size, p.patch_size, p.reward.alpha, p.seed), (1e-6, 500, 48, 0.9, 9));
    assert_eq!((p.replay_capacity, p.scenario.steps), (10_000, 300));
    std::fs::write(&json, r#"{"preset": "tiny", "no_such_setting": 1}"#).unwrap();
    assert!(TrainConfig::from_file(&json).is_err());
    std::fs::write(&json, r#"{"preset": "tiny", "batch_size": 0}"#).unwrap();
    assert!(TrainConfig::from_file(&json).is_err());
    assert!(TrainConfig::from_file(&dir.join("missing.toml")).is_err());
    assert!(TrainConfig::preset("huge").is_err());
    let mut c = TrainConfig::preset("default").unwrap();
    c.set_patterns(&["vortex".into(), "waving".into()]).unwrap();
    assert_eq!(c.scenario.patterns.len(), 2);
    assert!(c.set_patterns(&["tides".into()]).is_err());
}

#[test]
fn crops_of_a_real_ocean_model_file_mix_into_training() {
    use ocean_nav::training::scenario::{GriddedMixture, ScenarioField};
    let wcofs = netcdf_common::ocean_data("WCOFS_subset.nc");
    let mut c = tiny(1, 2);
    c.scenario.gridded = Some(GriddedMixture { path: wcofs.clone(), fraction: 0.5, crop_side_m: 20_000.0, area: None });
    let c = c.validated().unwrap();
    // About half of the scenarios are crops: inside the file, 20 km square, missions in water
    // and within the file's 3 h of data.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut crops = 0;
    for _ in 0..20 {
        let s = draw_scenario(&c.scenario, &mut rng).unwrap();
        let field = s.field().unwrap();
        s.mission.validate(field.as_ref()).unwrap();
        if let ScenarioField::Crop(crop) = &s.field {
            crops += 1;
            assert!(((crop.x_max_m - crop.x_min_m) - 20_000.0).abs() < 1e-6 && ((crop.y_max_m - crop.y_min_m) - 20_000.0).abs() < 1e-6);
            let e = field.extent();
            assert!(s.mission.start_time_s >= e.t_min_s && s.mission.start_time_s + s.mission.time_limit_s <= e.t_max_s + 1e-6);
        }
    }
    assert!((4..=16).contains(&crops), "{crops} crops of 20");
    // A short run over the mixture trains and checkpoints (the crops' episodes included).
    let dir = scratch("gridded");
    let t = run(c, &RunPaths::in_dir(&dir), false, false).unwrap();
    assert_eq!(t.logs().len(), 2);
    let episodes = std::fs::read_to_string(dir.join("checkpoint/episodes.jsonl")).unwrap();
    assert!(episodes.contains("\"crop\""), "no crop episode in the replay");
    let resumed = Trainer::load_checkpoint(&dir.join("checkpoint")).unwrap();
    assert_eq!(resumed.replay_len(), t.replay_len());
    // A file that cannot be read is refused when the configuration is checked.
    let mut bad = tiny(1, 1);
    bad.scenario.gridded = Some(GriddedMixture { path: root().join("missing.nc"), fraction: 0.5, crop_side_m: 20_000.0, area: None });
    assert!(bad.validated().is_err());
}
