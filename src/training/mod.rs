//! Training of the learned policy (cargo feature `train`): the paper's recurrent-convolutional
//! network in candle ([`network`]), episodes over randomised artificial current patterns
//! ([`scenario`], [`episodes`]), the per-episode reward ([`reward`]), experience replay
//! ([`replay`]) and guided policy search with iLQR-MPC or time-optimal guiding samples
//! ([`teacher`], [`loss`], [`trainer`]).
//!
//! The shared library does not carry this module or its dependencies (candle, indicatif).

pub mod config;
pub mod episodes;
pub mod evaluate;
pub mod imitation;
pub mod init;
pub mod loss;
pub mod network;
pub mod optim;
pub mod pool;
pub mod remote;
pub mod replay;
pub mod reward;
pub mod scenario;
pub mod teacher;
pub mod trainer;

pub use config::{Curriculum, GuideConfig, GuideKind, TrainConfig};
pub use network::PolicyNet;
pub use trainer::{run, run_with, RoundLog, RunPaths, Trainer};

/// Asks the C allocator to keep freed memory for reuse instead of returning it to the system.
///
/// candle allocates a fresh buffer for every tensor of every forward and backward pass, many of
/// them megabytes; glibc hands such blocks back to the kernel on free, so each pass page-faults
/// its memory in anew (a third of the training time in `perf`). Raising the mmap and trim
/// thresholds keeps the blocks in the heap: 35–50 % more samples per second on the default
/// network (`benches/training_throughput.rs`), at the cost of a resident heap the size of the
/// largest pass. Call it once, early, from a training process (it changes process-wide
/// allocator settings); a no-op elsewhere than Linux with glibc.
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes allocator parameters; it is called before other threads start.
    unsafe {
        // 32 MiB is the largest threshold glibc accepts (half its heap size); larger blocks stay mmapped.
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, i32::MAX);
        libc::mallopt(libc::M_TOP_PAD, 256 << 20);
    }
}

impl From<candle_core::Error> for crate::Error {
    fn from(e: candle_core::Error) -> Self {
        crate::Error::Internal(format!("candle: {e}"))
    }
}
