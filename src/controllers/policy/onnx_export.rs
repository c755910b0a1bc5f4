//! The ONNX exporter: writes a policy ([`PolicyWeights`] + [`PolicyContract`]) as an ONNX model
//! (IR version 8, opset 17) that ONNX Runtime runs and `onnx.checker.check_model(...,
//! full_check=True)` accepts.
//!
//! The protobuf types come from the ONNX project's own schema (`proto/onnx.proto`, vendored from
//! the PyPI `onnx` package) compiled by prost-build at build time; no message is written by hand.
//!
//! Graph (names as in [`super::network`]): inputs `field` f32 `[N, T, 3, P, P]` and `vehicle` f32
//! `[N, T, V]` (N symbolic); for each time step `t`, `Gather(field, t, axis = 1)`; each RCL as
//! `Conv(x_t; W_in, b) [+ Conv(h_{t−1}; W_fb)] → Relu → MaxPool(2, 2)`; `Flatten` of the last
//! layer's last pooled map; `Flatten(vehicle) → Gemm → Relu → Gemm → Relu`; `Concat → Gemm →
//! Relu → Gemm` = `logits` `[N, K]`, `Softmax(axis = 1)` = `probs` `[N, K]`. The contract JSON is
//! stored under `metadata_props["ocean_nav.policy"]`.

use std::path::Path;

use prost::Message;

use crate::error::{Error, Result};

use super::contract::{PolicyContract, CONTRACT_KEY, INPUT_FIELD, INPUT_VEHICLE, OUTPUT_LOGITS, OUTPUT_PROBS};
use super::network::{ParamTensor, PolicyWeights};

/// The ONNX protobuf messages, generated from `proto/onnx.proto` by prost-build.
#[allow(clippy::all, missing_docs, rustdoc::all)]
pub mod onnx {
    include!(concat!(env!("OUT_DIR"), "/onnx.rs"));
}

use onnx::attribute_proto::AttributeType;
use onnx::tensor_proto::DataType;
use onnx::tensor_shape_proto::{dimension, Dimension};

/// The ONNX IR version written (IR 8 goes with opset 17).
///
/// cbindgen:ignore
pub const IR_VERSION: i64 = 8;
/// The default-domain opset written.
///
/// cbindgen:ignore
pub const OPSET_VERSION: i64 = 17;
/// `producer_name` of every exported model.
pub const PRODUCER_NAME: &str = "ocean-nav";

/// The model as ONNX protobuf bytes.
pub fn export_onnx(weights: &PolicyWeights, contract: &PolicyContract) -> Result<Vec<u8>> {
    Ok(build_model(weights, contract)?.encode_to_vec())
}

/// Writes the model to `path` (the parent directory must exist).
pub fn write_onnx(path: &Path, weights: &PolicyWeights, contract: &PolicyContract) -> Result<()> {
    let bytes = export_onnx(weights, contract)?;
    std::fs::write(path, bytes)
        .map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: format!("cannot write the model: {e}") })
}

/// The model as a protobuf message.
pub fn build_model(weights: &PolicyWeights, contract: &PolicyContract) -> Result<onnx::ModelProto> {
    let json = contract.to_json()?;
    let spec = weights.spec();
    if *spec != contract.network {
        return Err(Error::ModelContract(format!("the weights' network spec {spec:?} differs from the contract's {:?}", contract.network)));
    }
    let mut g = Graph::default();
    for (name, tensor) in weights.iter() {
        g.initializer.push(float_tensor(&name, tensor));
    }
    for t in 0..spec.history_length {
        g.initializer.push(onnx::TensorProto {
            name: Some(format!("time_index_{t}")),
            data_type: Some(DataType::Int64 as i32),
            dims: vec![],
            int64_data: vec![t as i64],
            ..Default::default()
        });
    }

    let pad = (spec.kernel_size / 2) as i64;
    let k = spec.kernel_size as i64;
    let conv_attributes = || vec![ints("kernel_shape", &[k, k]), ints("pads", &[pad, pad, pad, pad]), ints("strides", &[1, 1])];
    let mut sequence: Vec<String> = (0..spec.history_length)
        .map(|t| {
            let out = format!("field.t{t}");
            g.node("Gather", &[INPUT_FIELD, &format!("time_index_{t}")], &out, vec![int("axis", 1)]);
            out
        })
        .collect();
    let layers = spec.rcl_channels.len();
    for l in 1..=layers {
        let mut pooled = Vec::with_capacity(sequence.len());
        let mut h_prev: Option<String> = None;
        for (t, x) in sequence.iter().enumerate() {
            let input = format!("rcl{l}.t{t}.input");
            g.node("Conv", &[x, &format!("rcl{l}.input.weight"), &format!("rcl{l}.input.bias")], &input, conv_attributes());
            let pre = match &h_prev {
                None => input,
                Some(h) => {
                    let feedback = format!("rcl{l}.t{t}.feedback");
                    g.node("Conv", &[h, &format!("rcl{l}.feedback.weight")], &feedback, conv_attributes());
                    let sum = format!("rcl{l}.t{t}.sum");
                    g.node("Add", &[&input, &feedback], &sum, vec![]);
                    sum
                }
            };
            let h = format!("rcl{l}.t{t}.h");
            g.node("Relu", &[&pre], &h, vec![]);
            // The last layer passes on only its last output: pool that one alone.
            if l < layers || t + 1 == sequence.len() {
                let p = format!("rcl{l}.t{t}.pooled");
                g.node("MaxPool", &[&h], &p, vec![ints("kernel_shape", &[2, 2]), ints("strides", &[2, 2])]);
                pooled.push(p);
            }
            h_prev = Some(h);
        }
        sequence = pooled;
    }
    let last = sequence.pop().ok_or_else(|| Error::Internal("no RCL output".into()))?;
    g.node("Flatten", &[&last], "environment", vec![int("axis", 1)]);

    g.node("Flatten", &[INPUT_VEHICLE], "vehicle.flat", vec![int("axis", 1)]);
    let mut v = "vehicle.flat".to_string();
    for j in 1..=spec.vehicle_hidden.len() {
        let z = format!("vehicle.fc{j}");
        g.node("Gemm", &[&v, &format!("vehicle.fc{j}.weight"), &format!("vehicle.fc{j}.bias")], &z, vec![int("transB", 1)]);
        let a = format!("vehicle.fc{j}.relu");
        g.node("Relu", &[&z], &a, vec![]);
        v = a;
    }
    g.node("Concat", &["environment", &v], "joined", vec![int("axis", 1)]);
    g.node("Gemm", &["joined", "head.fc1.weight", "head.fc1.bias"], "head.fc1", vec![int("transB", 1)]);
    g.node("Relu", &["head.fc1"], "head.fc1.relu", vec![]);
    g.node("Gemm", &["head.fc1.relu", "head.fc2.weight", "head.fc2.bias"], OUTPUT_LOGITS, vec![int("transB", 1)]);
    g.node("Softmax", &[OUTPUT_LOGITS], OUTPUT_PROBS, vec![int("axis", 1)]);

    let batch = || Dimension { denotation: None, value: Some(dimension::Value::DimParam("N".into())) };
    let fixed = |n: usize| Dimension { denotation: None, value: Some(dimension::Value::DimValue(n as i64)) };
    let value_info = |name: &str, dims: Vec<Dimension>, doc: &str| onnx::ValueInfoProto {
        name: Some(name.into()),
        r#type: Some(onnx::TypeProto {
            denotation: None,
            value: Some(onnx::type_proto::Value::TensorType(onnx::type_proto::Tensor {
                elem_type: Some(DataType::Float as i32),
                shape: Some(onnx::TensorShapeProto { dim: dims }),
            })),
        }),
        doc_string: Some(doc.into()),
        metadata_props: vec![],
    };
    let (t, p) = (spec.history_length, spec.patch_size);
    let inputs = vec![
        value_info(
            INPUT_FIELD,
            vec![batch(), fixed(t), fixed(spec.field_channels), fixed(p), fixed(p)],
            "[N, T, 3, P, P]: time oldest->newest; channels current east, current north, map; rows south->north; columns west->east",
        ),
        value_info(
            INPUT_VEHICLE,
            vec![batch(), fixed(t), fixed(spec.vehicle_features)],
            "[N, T, V]: vehicle vectors (see the contract's vehicle_layout)",
        ),
    ];
    let outputs = vec![
        value_info(OUTPUT_PROBS, vec![batch(), fixed(spec.num_actions)], "[N, K]: softmax over the contract's actions"),
        value_info(OUTPUT_LOGITS, vec![batch(), fixed(spec.num_actions)], "[N, K]: logits before the softmax"),
    ];
    let graph = onnx::GraphProto {
        name: Some("ocean_nav_policy".into()),
        node: g.nodes,
        initializer: g.initializer,
        input: inputs,
        output: outputs,
        doc_string: Some("Recurrent-convolutional navigation policy (Huang, Yin, Liu) exported by ocean-nav".into()),
        ..Default::default()
    };
    Ok(onnx::ModelProto {
        ir_version: Some(IR_VERSION),
        opset_import: vec![onnx::OperatorSetIdProto { domain: Some(String::new()), version: Some(OPSET_VERSION) }],
        producer_name: Some(PRODUCER_NAME.into()),
        producer_version: Some(crate::VERSION.into()),
        domain: Some("org.ocean-nav".into()),
        model_version: Some(contract.schema_version as i64),
        doc_string: Some(format!("ocean-nav policy; the input and output contract is the JSON under metadata_props key `{CONTRACT_KEY}`")),
        graph: Some(graph),
        metadata_props: vec![onnx::StringStringEntryProto { key: Some(CONTRACT_KEY.into()), value: Some(json) }],
        ..Default::default()
    })
}

/// Nodes and initializers under construction.
#[derive(Default)]
struct Graph {
    nodes: Vec<onnx::NodeProto>,
    initializer: Vec<onnx::TensorProto>,
}

impl Graph {
    fn node(&mut self, op: &str, inputs: &[&str], output: &str, attribute: Vec<onnx::AttributeProto>) {
        self.nodes.push(onnx::NodeProto {
            input: inputs.iter().map(|s| s.to_string()).collect(),
            output: vec![output.to_string()],
            name: Some(format!("{op}:{output}")),
            op_type: Some(op.into()),
            attribute,
            ..Default::default()
        });
    }
}

fn float_tensor(name: &str, t: &ParamTensor) -> onnx::TensorProto {
    let raw: Vec<u8> = t.data.iter().flat_map(|v| v.to_le_bytes()).collect();
    onnx::TensorProto {
        name: Some(name.into()),
        data_type: Some(DataType::Float as i32),
        dims: t.shape.iter().map(|&d| d as i64).collect(),
        raw_data: Some(raw),
        ..Default::default()
    }
}

fn int(name: &str, value: i64) -> onnx::AttributeProto {
    onnx::AttributeProto { name: Some(name.into()), r#type: Some(AttributeType::Int as i32), i: Some(value), ..Default::default() }
}

fn ints(name: &str, values: &[i64]) -> onnx::AttributeProto {
    onnx::AttributeProto { name: Some(name.into()), r#type: Some(AttributeType::Ints as i32), ints: values.to_vec(), ..Default::default() }
}

/// Reads a model written by [`export_onnx`] back into its contract and weights, and checks that
/// its graph is exactly the one this exporter writes for them (so the weights alone describe
/// what the file computes). Fails with [`Error::ModelContract`] for any other ONNX model.
pub fn read_onnx(bytes: &[u8]) -> Result<(PolicyContract, PolicyWeights)> {
    let model = onnx::ModelProto::decode(bytes)
        .map_err(|e| Error::Format { path: "<model>".into(), message: format!("not an ONNX model: {e}") })?;
    let json = model
        .metadata_props
        .iter()
        .find(|p| p.key.as_deref() == Some(CONTRACT_KEY))
        .and_then(|p| p.value.clone())
        .ok_or_else(|| Error::ModelContract(format!("the model has no `{CONTRACT_KEY}` metadata; export it with ocean-nav")))?;
    let contract = PolicyContract::from_json(&json)?;
    let graph = model.graph.as_ref().ok_or_else(|| Error::ModelContract("the model has no graph".into()))?;
    let mut tensors = std::collections::BTreeMap::new();
    for info in contract.network.parameters() {
        let t = graph
            .initializer
            .iter()
            .find(|i| i.name.as_deref() == Some(info.name.as_str()))
            .ok_or_else(|| Error::ModelContract(format!("the model has no initializer `{}`", info.name)))?;
        let data: Vec<f32> = match (&t.raw_data, t.data_type) {
            (Some(raw), Some(dt)) if dt == DataType::Float as i32 && raw.len() % 4 == 0 => {
                raw.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
            }
            (None, Some(dt)) if dt == DataType::Float as i32 => t.float_data.clone(),
            _ => return Err(Error::ModelContract(format!("initializer `{}` is not float32", info.name))),
        };
        let shape = t.dims.iter().map(|&d| usize::try_from(d).unwrap_or(usize::MAX)).collect();
        tensors.insert(info.name.clone(), ParamTensor { shape, data });
    }
    let weights = PolicyWeights::new(contract.network.clone(), tensors)?;
    let expected = build_model(&weights, &contract)?;
    if expected.graph.as_ref().map(|g| (&g.node, &g.input, &g.output)) != Some((&graph.node, &graph.input, &graph.output)) {
        return Err(Error::ModelContract("the model's graph is not the one ocean-nav exports for its weights".into()));
    }
    Ok((contract, weights))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::Glider;

    fn small() -> (PolicyContract, PolicyWeights) {
        let contract = PolicyContract::new(&Glider::default(), 20.0, 100.0).with_patch_size(16).with_num_actions(5);
        let weights = PolicyWeights::random(&contract.network, 3).unwrap();
        (contract, weights)
    }

    #[test]
    fn exported_model_round_trips() {
        let (contract, weights) = small();
        let bytes = export_onnx(&weights, &contract).unwrap();
        let model = onnx::ModelProto::decode(bytes.as_slice()).unwrap();
        assert_eq!(model.ir_version, Some(IR_VERSION));
        assert_eq!(model.opset_import[0].version, Some(OPSET_VERSION));
        let graph = model.graph.as_ref().unwrap();
        assert_eq!(graph.input.iter().map(|i| i.name.clone().unwrap()).collect::<Vec<_>>(), vec!["field", "vehicle"]);
        assert_eq!(graph.output.iter().map(|i| i.name.clone().unwrap()).collect::<Vec<_>>(), vec!["probs", "logits"]);
        // 3 gathers; RCL: 3 input convs, 2 feedback convs + adds, 3 relus per layer; pools 3 + 3 + 1.
        let count = |op: &str| graph.node.iter().filter(|n| n.op_type.as_deref() == Some(op)).count();
        assert_eq!(count("Gather"), 3);
        assert_eq!(count("Conv"), 15);
        assert_eq!(count("Add"), 6);
        assert_eq!(count("MaxPool"), 7);
        assert_eq!(count("Gemm"), 4);
        let (c2, w2) = read_onnx(&bytes).unwrap();
        assert_eq!(c2, contract);
        assert_eq!(w2, weights);
    }

    #[test]
    fn mismatches_and_foreign_models_are_refused() {
        let (contract, weights) = small();
        let other = contract.clone().with_num_actions(7);
        assert!(matches!(export_onnx(&weights, &other), Err(Error::ModelContract(_))));
        assert!(matches!(read_onnx(b"definitely not protobuf \xff\xff"), Err(Error::Format { .. })));
        let mut model = build_model(&weights, &contract).unwrap();
        model.metadata_props.clear();
        assert!(matches!(read_onnx(&model.encode_to_vec()), Err(Error::ModelContract(m)) if m.contains("metadata")));
        let mut model = build_model(&weights, &contract).unwrap();
        model.graph.as_mut().unwrap().node.pop();
        assert!(matches!(read_onnx(&model.encode_to_vec()), Err(Error::ModelContract(m)) if m.contains("graph")));
    }
}
