//! ocean-nav: navigation of underwater gliders and slow surface vehicles through strong,
//! changing ocean currents.
//!
//! The modules follow the flow of data:
//! [`fields`] (what the water does) → [`vehicle`] (how the glider moves in it) →
//! [`controllers`] (which way to turn) → [`missions`] (fly a controller to a goal and measure it)
//! → [`ffi`] (the C ABI, a thin skin over all of the above).
//!
//! Units are SI throughout (metres, seconds, m/s, radians); positions are in a local east-north
//! frame; headings are counter-clockwise from east.

pub mod controllers;
pub mod error;
pub mod ffi;
pub mod fields;
pub mod missions;
#[cfg(feature = "train")]
pub mod training;
pub mod vehicle;

pub use error::{Error, Result};

/// The crate version, as in Cargo.toml.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
