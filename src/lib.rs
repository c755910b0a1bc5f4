//! ocean-nav: navigation of underwater gliders and slow surface vehicles through strong,
//! changing ocean currents.
//!
//! The modules follow the flow of data:
//! [`fields`] (what the water does) → [`vehicle`] (how the glider moves in it) →
//! [`task`] (the plain mission description) → [`controllers`] (which way to turn) → [`missions`] (fly a controller to a goal and measure it)
//! → `evaluation` (feature `eval`: seeded suites, the paper's tables, pictures)
//! → [`ffi`] (the C ABI, a thin skin over all of the above).
//!
//! Units are SI throughout (metres, seconds, m/s, radians); positions are in a local east-north
//! frame; headings are counter-clockwise from east.

pub mod error;
pub mod geo;
pub mod limits;
pub mod fields;
pub mod vehicle;
pub mod task;
pub mod controllers;
pub mod missions;
#[cfg(feature = "eval")]
pub mod evaluation;
pub mod ffi;
pub mod export;
#[cfg(feature = "train")]
pub mod training;

pub use error::{Error, Result};

/// The crate version, as in Cargo.toml.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
