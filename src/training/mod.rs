//! Training of the learned policy (cargo feature `train`): the paper's recurrent-convolutional
//! network in candle ([`network`]), episodes over randomised artificial current patterns
//! ([`scenario`], [`episodes`]), the per-episode reward ([`reward`]), experience replay
//! ([`replay`]) and guided policy search with iLQR-MPC guiding samples ([`loss`], [`trainer`]).
//!
//! The shared library does not carry this module or its dependencies (candle, indicatif).

pub mod config;
pub mod episodes;
pub mod evaluate;
pub mod loss;
pub mod network;
pub mod optim;
pub mod replay;
pub mod reward;
pub mod scenario;
pub mod trainer;

pub use config::{GuideConfig, TrainConfig};
pub use network::PolicyNet;
pub use trainer::{run, RoundLog, RunPaths, Trainer};

impl From<candle_core::Error> for crate::Error {
    fn from(e: candle_core::Error) -> Self {
        crate::Error::Internal(format!("candle: {e}"))
    }
}
