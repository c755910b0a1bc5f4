#![cfg(feature = "train")]
//! The shipped training recipe (issue #18): the presets (`paper` keeps the paper's recipe), the
//! peak-current curriculum, forecast error and crops of a global ocean model in the scenario
//! mixture, the time-optimal teacher as the guide, and configurations written before these
//! settings existed.

mod netcdf_common;

use ocean_nav::controllers::policy::{ObservationBuilder, VehicleFeature};
use ocean_nav::fields::PatternKind;
use ocean_nav::geo::LatLonBox;
use ocean_nav::missions::Outcome;
use ocean_nav::training::episodes::run_guide_episode;
use ocean_nav::training::scenario::{draw_scenario, ForecastMixture, GriddedMixture, Range, ScenarioField};
use ocean_nav::training::trainer::contract_for;
use ocean_nav::training::{GuideConfig, GuideKind, TrainConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn the_paper_preset_keeps_the_paper_recipe_and_the_default_is_the_new_one() {
    let p = TrainConfig::preset("paper").unwrap();
    assert_eq!(p.guide.kind, GuideKind::IlqrMpc);
    assert_eq!((p.num_actions, p.curriculum, p.optimiser.learning_rate, p.rounds), (7, None, 1e-6, 1000));
    assert_eq!(p.scenario.patterns, PatternKind::PAPER.to_vec());
    assert_eq!((p.scenario.peak_speed_mps.lo, p.scenario.peak_speed_mps.hi), (0.3, 0.9));
    assert!(p.scenario.forecast.is_none() && p.scenario.extra_gridded.is_empty());
    assert_eq!(p.vehicle_layout, VehicleFeature::TRAINING_LAYOUT.to_vec());
    let d = TrainConfig::preset("default").unwrap();
    assert_eq!(d.guide.kind, GuideKind::TimeOptimal);
    assert_eq!(d.num_actions, 15);
    assert_eq!(d.scenario.patterns, PatternKind::ALL.to_vec());
    assert_eq!(d.scenario.peak_speed_mps.hi, 1.5);
    assert!(d.curriculum.is_some());
    // The shipped configuration file adds real crops and forecast error to the default.
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    std::env::set_current_dir(&root).unwrap();
    let shipped = TrainConfig::from_file(&root.join("configs/shipped-policy.toml")).unwrap();
    assert!(shipped.scenario.gridded.is_some() && shipped.scenario.extra_gridded.len() == 1);
    assert!(shipped.scenario.forecast.as_ref().is_some_and(|f| f.fraction > 0.0 && !f.kinds.is_empty()));
    // The recipe of the shipped weights: the paper preset at the 2-core budget's rates.
    let legacy = TrainConfig::from_file(&root.join("configs/legacy-policy.toml")).unwrap();
    assert_eq!((legacy.guide.kind, legacy.num_actions, legacy.rounds), (GuideKind::IlqrMpc, 7, 30));
    assert_eq!((legacy.optimiser.learning_rate, legacy.warm_start_learning_rate), (1e-4, 1e-3));
    assert_eq!((legacy.warm_start_episodes, legacy.warm_start_epochs), (80, 6));
    assert!(legacy.scenario.gridded.as_ref().is_some_and(|g| g.fraction == 0.2) && legacy.curriculum.is_none());
}

#[test]
fn the_curriculum_widens_the_peak_current_from_its_start_to_the_full_range() {
    let c = TrainConfig::preset("default").unwrap();
    let cur = c.curriculum.unwrap();
    let full = c.scenario.peak_speed_mps;
    // The warm start's teacher shows the full range; round 1 starts the policy's own episodes easy.
    assert_eq!(c.scenario_for_round(0).peak_speed_mps, full);
    assert_eq!(c.scenario_for_round(1).peak_speed_mps, cur.start_peak_speed_mps);
    assert_eq!(c.scenario_for_round(cur.full_at_round).peak_speed_mps, full);
    assert_eq!(c.scenario_for_round(cur.full_at_round + 7).peak_speed_mps, full);
    let mut last = 0.0;
    for r in 1..=cur.full_at_round {
        let hi = c.scenario_for_round(r).peak_speed_mps.hi;
        assert!(hi >= last && hi <= full.hi + 1e-12, "round {r}: {hi}");
        last = hi;
    }
    // Every drawn artificial scenario's peak lies in its round's range.
    let s = c.scenario_for_round(3);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..20 {
        if let ScenarioField::Analytic(o) = draw_scenario(&s, &mut rng).unwrap().field {
            assert!(o.peak_speed_mps >= s.peak_speed_mps.lo && o.peak_speed_mps <= s.peak_speed_mps.hi);
        }
    }
    let mut bad = c.clone();
    bad.curriculum.as_mut().unwrap().start_peak_speed_mps = Range::new(1.0, 0.5);
    assert!(bad.validated().is_err());
}

#[test]
fn forecast_error_scenarios_are_flown_in_the_truth_while_the_guide_decides_on_the_forecast() {
    let mut c = TrainConfig::preset("tiny").unwrap();
    c.scenario.forecast = Some(ForecastMixture { fraction: 1.0, kinds: vec!["lag:1800".into(), "eddies:0.3:500".into()] });
    let c = c.validated().unwrap();
    let contract = contract_for(&c).unwrap();
    let builder = ObservationBuilder::new(&contract).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut again = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..4 {
        let s = draw_scenario(&c.scenario, &mut rng).unwrap();
        // A pure function of the stream.
        assert_eq!(s, draw_scenario(&c.scenario, &mut again).unwrap());
        let f = s.forecast.expect("every artificial scenario has a forecast at fraction 1");
        assert_eq!(f.issue_time_s, s.mission.start_time_s);
        let (truth, forecast) = s.fields().unwrap();
        let forecast = forecast.unwrap();
        let (x, y) = (s.mission.start.x_m, s.mission.start.y_m);
        let later = s.mission.start_time_s + 900.0;
        let differs = (truth.sample(x, y, later).velocity_mps[0] - forecast.sample(x, y, later).velocity_mps[0]).abs()
            + (truth.sample(x, y, later).velocity_mps[1] - forecast.sample(x, y, later).velocity_mps[1]).abs();
        assert!(differs > 1e-6, "the forecast equals the truth");
        // The guide's episode runs, its observations are of the forecast (rebuilt identically).
        let e = run_guide_episode(&c.guide, &builder, &contract.actions.turn_rates_radps, &s, &c.reward).unwrap();
        assert!(!e.record.steps.is_empty());
        let rebuilt = ocean_nav::training::episodes::rebuild_frames(&e.record, &builder).unwrap();
        assert_eq!(rebuilt.len(), e.frames.len());
        assert!(rebuilt.iter().zip(e.frames.iter()).all(|(a, b)| a == b), "rebuilt observations differ");
    }
    let mut bad = TrainConfig::preset("tiny").unwrap();
    bad.scenario.forecast = Some(ForecastMixture { fraction: 0.5, kinds: vec!["oracle".into()] });
    assert!(bad.clone().validated().is_err());
    bad.scenario.forecast = Some(ForecastMixture { fraction: 1.5, kinds: vec!["lag".into()] });
    assert!(bad.validated().is_err());
}

#[test]
fn crops_of_a_global_model_region_mix_in_beside_the_shelf_file() {
    let mut c = TrainConfig::preset("tiny").unwrap();
    let area = LatLonBox { south_deg: 28.0, north_deg: 42.0, west_deg: 135.0, east_deg: 160.0 };
    let cmems = netcdf_common::ocean_data("cmems_glo_cur_2024-01_1deg_5day.nc");
    let wcofs = netcdf_common::ocean_data("WCOFS_subset.nc");
    c.scenario.gridded = Some(GriddedMixture { path: wcofs.clone(), fraction: 0.3, crop_side_m: 20_000.0, area: None });
    c.scenario.extra_gridded = vec![GriddedMixture { path: cmems.clone(), fraction: 0.4, crop_side_m: 400_000.0, area: Some(area) }];
    let c = c.validated().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (mut shelf, mut global) = (0, 0);
    for _ in 0..20 {
        let s = draw_scenario(&c.scenario, &mut rng).unwrap();
        let field = s.field().unwrap();
        s.mission.validate(field.as_ref()).unwrap();
        if let ScenarioField::Crop(crop) = &s.field {
            if crop.path == cmems {
                assert_eq!(crop.area, Some(area));
                global += 1;
            } else {
                shelf += 1;
            }
        }
    }
    assert!(shelf >= 2 && global >= 3, "{shelf} shelf and {global} global crops of 20");
    // The fractions together may not exceed one.
    let mut bad = c.clone();
    bad.scenario.extra_gridded[0].fraction = 0.8;
    assert!(bad.validated().is_err());
}

#[test]
fn the_time_optimal_teacher_guides_episodes_in_currents_faster_than_the_vehicle() {
    let mut c = TrainConfig::preset("default").unwrap();
    c.scenario.peak_speed_mps = Range::fixed(1.5);
    c.scenario.patterns = vec![PatternKind::Uniform];
    let contract = contract_for(&c).unwrap();
    let builder = ObservationBuilder::new(&contract).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let (mut reached, mut n) = (0, 0);
    for _ in 0..4 {
        let s = draw_scenario(&c.scenario, &mut rng).unwrap();
        let e = run_guide_episode(&c.guide, &builder, &contract.actions.turn_rates_radps, &s, &c.reward).unwrap();
        // Every step has the teacher's command, within the glider's limit.
        assert!(e.record.steps.iter().all(|st| st.guide_turn_rate_radps.is_some_and(|u| u.abs() <= 0.02 + 1e-12)));
        n += 1;
        reached += usize::from(e.record.outcome == Outcome::Reached);
    }
    // Some goals lie upstream (unreachable); the episodes end without an error either way.
    assert_eq!(n, 4);
    println!("time-optimal teacher in a 1.5 m/s uniform current: {reached} of {n} reached");
}

#[test]
fn configurations_written_before_the_teacher_existed_still_read() {
    // A guide section without `kind` is the iLQR-MPC guide of the earlier recipe.
    let g: GuideConfig =
        serde_json::from_str(r#"{"horizon_steps": 60, "replan_every_steps": 5, "max_iterations_per_replan": 5, "sigma_actions": 0.5}"#)
            .unwrap();
    assert_eq!(g.kind, GuideKind::IlqrMpc);
    // A whole configuration as the previous trainer wrote it into checkpoints and model metadata.
    let mut v = serde_json::to_value(TrainConfig::preset("paper").unwrap()).unwrap();
    v["guide"].as_object_mut().unwrap().remove("kind");
    v["guide"].as_object_mut().unwrap().remove("time_optimal_cell_size_m");
    v.as_object_mut().unwrap().remove("curriculum");
    // ... and before the second pass of issue #18 (warm start over all samples, init model,
    // switching penalty).
    v.as_object_mut().unwrap().remove("warm_start_all_samples");
    v.as_object_mut().unwrap().remove("init_model");
    v["loss"].as_object_mut().unwrap().remove("switching_penalty");
    let c: TrainConfig = serde_json::from_value(v).unwrap();
    assert_eq!(c, TrainConfig::preset("paper").unwrap());
}

/// The wide-view recipe (issue #18, item 4): the shipped weights, the vehicle vector grown by the
/// wide-view features (zero weights), the switching penalty, the warm start over all samples.
#[test]
fn the_wide_recipe_starts_from_the_shipped_weights_with_a_grown_vehicle_vector() {
    use ocean_nav::controllers::policy::read_onnx;
    use ocean_nav::training::Trainer;
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    std::env::set_current_dir(&root).unwrap();
    let c = TrainConfig::from_file(&root.join("configs/wide-policy.toml")).unwrap();
    assert_eq!(c.vehicle_layout, VehicleFeature::WIDE_LAYOUT.to_vec());
    assert_eq!((c.guide.kind, c.num_actions), (GuideKind::TimeOptimal, 7));
    assert!(c.loss.switching_penalty > 0.0 && c.warm_start_all_samples);
    let init = c.init_model.clone().unwrap();
    let (old_contract, old) = read_onnx(&std::fs::read(root.join(&init)).unwrap()).unwrap();
    assert_eq!(old_contract.vehicle_layout, VehicleFeature::TRAINING_LAYOUT.to_vec());
    let t = Trainer::new(c).unwrap();
    let w = t.weights().unwrap();
    assert_eq!(w.get("head.fc2.weight"), old.get("head.fc2.weight"));
    assert_eq!(w.get("rcl1.input.weight"), old.get("rcl1.input.weight"));
    // The first vehicle layer: the old columns in place (the new features come last), zeros beside.
    let (a, b) = (w.get("vehicle.fc1.weight").unwrap(), old.get("vehicle.fc1.weight").unwrap());
    assert_eq!((a.shape.clone(), b.shape.clone()), (vec![32, 45], vec![32, 33]));
    for row in 0..32 {
        for time in 0..3 {
            for f in 0..15 {
                let v = a.data[row * 45 + time * 15 + f];
                if f < 11 {
                    assert_eq!(v, b.data[row * 33 + time * 11 + f]);
                } else {
                    assert_eq!(v, 0.0);
                }
            }
        }
    }
    // A missing or unfit init model is refused.
    let mut bad = TrainConfig::from_file(&root.join("configs/wide-policy.toml")).unwrap();
    bad.init_model = Some("models/no-such.onnx".into());
    assert!(Trainer::new(bad.clone()).is_err());
    bad.init_model = Some(init);
    bad.num_actions = 15;
    assert!(Trainer::new(bad).is_err());
}
