//! Starting a run from a trained model (`init_model`): its weights, carried over to the
//! configuration's contract when that only grows the vehicle vector.
//!
//! Issue #18's observation growth adds vehicle features; retraining the whole network from
//! random weights on this 2-core budget did not reach the model it would replace. So a run may
//! start from that model instead: every weight is copied, and the first vehicle layer gains a
//! zero column for each new feature (at each of the T times), so the network starts out
//! computing exactly what the old model computed, and training decides what the new entries
//! are worth. Everything else (patch, history, channels, layer widths, K, the normalisation and
//! the vehicle) must match, or the start is refused with a message saying what differs.

use std::collections::BTreeMap;
use std::path::Path;

use crate::controllers::policy::{read_onnx, ParamTensor, PolicyContract, PolicyWeights};
use crate::error::{Error, Result};

/// Reads the ONNX model at `path` and carries its weights over to `target` (see the module).
pub fn weights_from_model(path: &Path, target: &PolicyContract) -> Result<PolicyWeights> {
    let bytes = std::fs::read(path).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() })?;
    let (source, weights) = read_onnx(&bytes)?;
    carry_over(&source, &weights, target).map_err(|e| match e {
        Error::ModelContract(m) => Error::ModelContract(format!("init_model {}: {m}", path.display())),
        other => other,
    })
}

/// The weights of a model with contract `source` carried over to contract `target`.
pub fn carry_over(source: &PolicyContract, weights: &PolicyWeights, target: &PolicyContract) -> Result<PolicyWeights> {
    let bad = |m: String| Err(Error::ModelContract(m));
    let (s, t) = (&source.network, &target.network);
    let same = s.patch_size == t.patch_size
        && s.history_length == t.history_length
        && s.field_channels == t.field_channels
        && s.rcl_channels == t.rcl_channels
        && s.kernel_size == t.kernel_size
        && s.vehicle_hidden == t.vehicle_hidden
        && s.head_hidden == t.head_hidden
        && s.num_actions == t.num_actions;
    if !same {
        return bad(format!("its network {s:?} differs from the configuration's {t:?} in more than the vehicle features"));
    }
    if source.actions.turn_rates_radps != target.actions.turn_rates_radps {
        return bad("its turn rates differ from the configuration's".into());
    }
    if source.normalisation != target.normalisation
        || source.speed_mps != target.speed_mps
        || source.dt_s != target.dt_s
        || source.cell_size_m != target.cell_size_m
        || source.cell_size_source != target.cell_size_source
        || source.map_encoding != target.map_encoding
    {
        return bad("its normalisation, vehicle, control interval or cell size differ from the configuration's".into());
    }
    if let Some(f) = source.vehicle_layout.iter().find(|f| !target.vehicle_layout.contains(f)) {
        return bad(format!("its vehicle feature `{}` is not in the configuration's layout", f.name()));
    }
    let (v_old, v_new, history) = (source.vehicle_layout.len(), target.vehicle_layout.len(), s.history_length);
    let mut tensors = BTreeMap::new();
    for (name, tensor) in weights.iter() {
        if name != "vehicle.fc1.weight" {
            tensors.insert(name, tensor.clone());
            continue;
        }
        // [h, T·V] (input index t·V + f): old columns moved to their feature's new place, new ones zero.
        let h = tensor.shape[0];
        let mut data = vec![0.0f32; h * history * v_new];
        for row in 0..h {
            for time in 0..history {
                for (f_old, feature) in source.vehicle_layout.iter().enumerate() {
                    let f_new = target.vehicle_layout.iter().position(|g| g == feature).unwrap_or(0);
                    data[row * history * v_new + time * v_new + f_new] = tensor.data[row * history * v_old + time * v_old + f_old];
                }
            }
        }
        tensors.insert(name, ParamTensor { shape: vec![h, history * v_new], data });
    }
    PolicyWeights::new(t.clone(), tensors)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::policy::{ObservationBuilder, VehicleFeature};
    use crate::fields::{AnalyticField, AnalyticOptions, Obstacles, PatternKind};
    use crate::vehicle::{Glider, GliderState};
    use ndarray::{Array3, Array5};

    #[test]
    fn grown_vehicle_vector_starts_as_the_old_model() {
        let base = PolicyContract::new(&Glider::default(), 20.0, 100.0).with_patch_size(16);
        let old = base.clone().with_vehicle_layout(VehicleFeature::TRAINING_LAYOUT.to_vec());
        let new = base.clone().with_vehicle_layout(VehicleFeature::WIDE_LAYOUT.to_vec());
        let w_old = PolicyWeights::random(&old.network, 7).unwrap();
        let w_new = carry_over(&old, &w_old, &new).unwrap();
        let field = AnalyticField::new(AnalyticOptions::new(PatternKind::Vortex), Obstacles::none()).unwrap();
        let inputs = |c: &PolicyContract| {
            let b = ObservationBuilder::new(c).unwrap();
            let (p, v) = (c.patch_size, c.vehicle_layout.len());
            let mut f = Array5::<f32>::zeros((1, 3, 3, p, p));
            let mut veh = Array3::<f32>::zeros((1, 3, v));
            for t in 0..3 {
                let o = b
                    .build(&field, &GliderState::new(1500.0 + 100.0 * t as f64, 2000.0, 0.4), 1.0, [3500.0, 4000.0], 60.0 * t as f64)
                    .unwrap();
                for (i, x) in o.field.iter().enumerate() {
                    f[[0, t, i / (p * p), (i / p) % p, i % p]] = *x;
                }
                for (i, x) in o.vehicle.iter().enumerate() {
                    veh[[0, t, i]] = *x;
                }
            }
            (f, veh)
        };
        let (f1, v1) = inputs(&old);
        let (f2, v2) = inputs(&new);
        assert!(v2.iter().any(|x| *x != 0.0));
        let a = w_old.forward(f1.view(), v1.view()).unwrap();
        let b = w_new.forward(f2.view(), v2.view()).unwrap();
        for (x, y) in a.logits.iter().zip(b.logits.iter()) {
            assert!((x - y).abs() < 1e-5, "{x} vs {y}");
        }
        // What cannot be carried over is refused.
        assert!(carry_over(&new, &w_new, &old).is_err(), "a feature the target lacks");
        let k5 = base.clone().with_vehicle_layout(VehicleFeature::WIDE_LAYOUT.to_vec()).with_num_actions(5);
        assert!(carry_over(&old, &w_old, &k5).is_err(), "another K");
    }
}
