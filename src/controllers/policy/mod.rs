//! The learned policy: the paper's recurrent-convolutional network, its ONNX model contract, the
//! observation builder that the trainer and the C API share, and inference.
//!
//! - [`network`]: architecture ([`NetworkSpec`]), weights ([`PolicyWeights`]) and a plain-Rust
//!   reference forward pass;
//! - [`contract`]: the `ocean_nav.policy` metadata JSON ([`PolicyContract`]);
//! - [`observation`]: THE observation builder ([`ObservationBuilder`], [`ObservationHistory`]);
//! - [`onnx_export`]: the ONNX exporter ([`export_onnx`], [`write_onnx`]) and its reader;
//! - [`runtime`]: a loaded model run by ONNX Runtime ([`Policy`], shareable between threads);
//! - [`agent`]: one vehicle's (or a fleet's) observation history and action choice ([`Agent`]),
//!   and the policy as a mission controller ([`PolicyController`]).

pub mod agent;
pub mod contract;
pub mod network;
pub mod observation;
pub mod onnx_export;
pub mod runtime;

pub use agent::{ActionSelection, Agent, AgentOptions, Decision, PolicyController};
pub use contract::{
    ActionDecode, ActionSet, CellSizeSource, FieldChannel, MapEncoding, Normalisation, PolicyContract, VehicleFeature, CONTRACT_KEY,
};
pub use network::{ForwardOutput, NetworkSpec, ParamInfo, ParamRole, ParamTensor, PolicyWeights};
pub use observation::{Observation, ObservationBuilder, ObservationHistory};
pub use onnx_export::{export_onnx, read_onnx, write_onnx};
pub use runtime::{Backend, Policy, RuntimeOptions};
