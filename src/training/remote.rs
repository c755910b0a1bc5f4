//! Training episodes flown elsewhere: by an external episode runner (the Ray driver
//! `python -m ocean_nav.distributed episode-runner`), while the learner stays in this process.
//!
//! Every batch of episodes the trainer collects (`Trainer::collect`: the guiding episodes of the
//! warm start and of each round, the on-policy episodes, the guiding restarts) is a pure function
//! of the configuration, the current weights, the round and the episode's index (each episode's
//! randomness comes from `rng_for(seed, purpose, round, index)`). With a runner the trainer
//! writes that as a job file ([`JobFile`]: the configuration, which batch, the weights as exact
//! f32 bits, and for restarts the round's on-policy episodes they start from), asks the runner
//! for its `count` episodes, and reads them back in index order. The runner has the job's
//! index ranges flown by `ocean-nav-train episodes --job FILE --range A..B --out FILE`
//! ([`episodes_command`]), which rebuilds the trainer from the job and calls the very trainer
//! methods a local round calls, restricted to its range ([`EpisodeSource::Worker`]). So the
//! trained model is the same as a local run's, whatever the number of workers or how the
//! indices are split.
//!
//! Episodes travel as JSON lines of their records (`serde_json` with `float_roundtrip`; a record
//! that would not read back exactly is refused); the learner rebuilds their observations with
//! THE observation builder, as a resumed checkpoint does.
//!
//! The runner protocol: the trainer starts `sh -c RUNNER` once, with piped stdin and stdout;
//! for each batch it writes one line `{"job": PATH, "count": N, "out": PATH}` and reads one line
//! back, `{"ok": true}` once `out` holds the N episodes (JSON lines `{"index": i, "episode":
//! record}`, i = 0..N in order), or `{"ok": false, "error": "..."}`.
//!
//! Every batch has a time limit ([`Runner::with_timeout`], `ocean-nav-train train
//! --episode-timeout-s`; by default [`default_timeout`]: 300 s plus 60 s per episode). The
//! request carries `"timeout_s"`, a little less than the limit, so that the runner can stop its
//! own tasks and answer with an error naming the episodes that did not finish; a runner that
//! does not answer within the limit is killed (its whole process group) and the batch fails
//! with an error naming the job, its kind, round and episodes. A hung task never hangs the
//! trainer.

use std::io::{BufRead, BufReader, Write};
use std::ops::Range;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde_json::json;

use crate::controllers::policy::{ObservationBuilder, ParamTensor, PolicyWeights};
use crate::error::{Error, Result};

use super::config::TrainConfig;
use super::episodes::{rebuild_frames, Episode, EpisodeRecord};
use super::network::PolicyNet;
use super::pool::run_indexed;
use super::trainer::Trainer;

/// Format tag of job files.
pub const JOB_FORMAT: &str = "ocean-nav-episode-job/1";

/// Which of the trainer's episode batches a job is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JobKind {
    /// `Trainer::guide_episodes(round, n)`.
    Guide,
    /// `Trainer::policy_episodes(round, n)` (needs the weights).
    Policy,
    /// `Trainer::guide_restarts(round, policy, n)` (needs the round's on-policy episodes).
    Restart,
}

/// A batch of episodes as the trainer asks for it.
#[derive(Debug, Clone, Copy)]
pub enum EpisodeJob<'a> {
    Guide { round: usize, count: usize },
    Policy { round: usize, count: usize },
    Restart { round: usize, count: usize, policy: &'a [Episode] },
}

/// One weight tensor, its values as f32 bit patterns (exact in JSON).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WeightBits {
    pub name: String,
    pub shape: Vec<usize>,
    pub bits: Vec<u32>,
}

/// What a worker needs to fly a batch of episodes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JobFile {
    pub format: String,
    pub config: TrainConfig,
    pub kind: JobKind,
    pub round: usize,
    /// The count argument of the trainer's method (episodes asked, or restarts tried).
    pub method_count: usize,
    /// Episodes the batch yields (indices `0..count`; restarts from land are skipped).
    pub count: usize,
    /// The current weights (on-policy batches only).
    #[serde(default)]
    pub weights: Vec<WeightBits>,
    /// The round's on-policy episodes (restart batches only).
    #[serde(default)]
    pub policy: Vec<EpisodeRecord>,
}

/// Where the trainer's episodes come from.
#[derive(Default)]
pub enum EpisodeSource {
    /// Flown here, on `config.threads` threads.
    #[default]
    Local,
    /// Flown by an external runner (module docs).
    Runner(Box<Runner>),
    /// This process is a worker: only the indices in the range are flown and returned.
    Worker(Range<usize>),
}

/// The default time limit of a batch of `count` episodes: 300 s (a Ray start, a cluster's
/// scheduling) plus 60 s per episode, as if one worker flew them all one after the other.
pub fn default_timeout(count: usize) -> Duration {
    Duration::from_secs(300u64.saturating_add(60u64.saturating_mul(count as u64)))
}

/// A running episode runner.
pub struct Runner {
    command: String,
    io: Mutex<Option<RunnerIo>>,
    dir: PathBuf,
    /// The time limit of every batch; `None`: [`default_timeout`] of its episode count.
    timeout: Option<Duration>,
}

struct RunnerIo {
    child: Child,
    stdin: ChildStdin,
    /// The runner's answer lines, read by a thread of their own (so that a wait can time out).
    answers: Receiver<std::io::Result<String>>,
    jobs: usize,
}

impl RunnerIo {
    /// Kills the runner's whole process group (the shell, the driver and what it started) and
    /// reaps the shell.
    fn kill(mut self) {
        // The runner leads its own process group (`process_group(0)` in `start`).
        if let Ok(pid) = i32::try_from(self.child.id()) {
            // SAFETY: kill(2) with a negative pid signals that process group; no memory is involved.
            unsafe {
                libc::kill(-pid, libc::SIGKILL);
            }
        }
        self.child.kill().ok();
        self.child.wait().ok();
    }
}

impl Runner {
    /// A runner for the shell command `command`, started on the first batch.
    pub fn new(command: &str) -> Result<Self> {
        if command.trim().is_empty() {
            return Err(Error::invalid("--episode-runner: empty command"));
        }
        let dir = std::env::temp_dir().join(format!("ocean-nav-episodes-{}", std::process::id()));
        Ok(Runner { command: command.to_string(), io: Mutex::new(None), dir, timeout: None })
    }

    /// The same runner with the time limit `timeout` for every batch (`None`: [`default_timeout`]).
    pub fn with_timeout(mut self, timeout: Option<Duration>) -> Result<Self> {
        if timeout.is_some_and(|t| t.is_zero()) {
            return Err(Error::invalid("--episode-timeout-s must be positive"));
        }
        self.timeout = timeout;
        Ok(self)
    }

    /// The time limit of a batch of `count` episodes.
    pub fn timeout_for(&self, count: usize) -> Duration {
        self.timeout.unwrap_or_else(|| default_timeout(count))
    }

    fn start(&self) -> Result<RunnerIo> {
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(&self.command)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .process_group(0)
            // The runner stops when this process is gone (it is in a process group of its own).
            .env("OCEAN_NAV_TRAINER_PID", std::process::id().to_string())
            .spawn()
            .map_err(|e| Error::Internal(format!("cannot start the episode runner `{}`: {e}", self.command)))?;
        let (stdin, stdout) = match (child.stdin.take(), child.stdout.take()) {
            (Some(i), Some(o)) => (i, BufReader::new(o)),
            _ => return Err(Error::Internal("the episode runner has no pipes".into())),
        };
        let (send, answers) = mpsc::channel();
        std::thread::Builder::new()
            .name("episode-runner-answers".into())
            .spawn(move || {
                for line in stdout.lines() {
                    if send.send(line).is_err() {
                        break;
                    }
                }
            })
            .map_err(|e| Error::Internal(format!("cannot start the episode runner's reader: {e}")))?;
        std::fs::create_dir_all(&self.dir).map_err(|e| Error::FileNotFound { path: self.dir.clone(), message: e.to_string() })?;
        Ok(RunnerIo { child, stdin, answers, jobs: 0 })
    }

    /// Has the runner fly `job` (its `count` episodes) and returns their records in index order.
    fn records(&self, job: &JobFile) -> Result<Vec<EpisodeRecord>> {
        let mut guard = self.io.lock().map_err(|_| Error::Internal("episode runner lock poisoned".into()))?;
        if guard.is_none() {
            *guard = Some(self.start()?);
        }
        let io = guard.as_mut().ok_or_else(|| Error::Internal("episode runner not started".into()))?;
        io.jobs += 1;
        let job_path = self.dir.join(format!("job{}.json", io.jobs));
        let out_path = self.dir.join(format!("episodes{}.jsonl", io.jobs));
        let text = serde_json::to_string(job).map_err(|e| Error::Internal(format!("writing an episode job: {e}")))?;
        std::fs::write(&job_path, text).map_err(|e| Error::FileNotFound { path: job_path.clone(), message: e.to_string() })?;
        let timeout = self.timeout_for(job.count);
        // The runner's own limit leaves it time to stop its tasks and say which did not finish.
        let runner_timeout = timeout.saturating_sub((timeout / 10).min(Duration::from_secs(30)));
        let request = json!({"job": job_path, "count": job.count, "out": out_path, "timeout_s": runner_timeout.as_secs_f64()});
        let broken = |what: String| Error::Internal(format!("episode runner `{}`: {what}", self.command));
        let which = format!("job {} ({:?} episodes 0..{} of round {})", io.jobs, job.kind, job.count, job.round).to_lowercase();
        writeln!(io.stdin, "{request}").and_then(|_| io.stdin.flush()).map_err(|e| broken(format!("cannot send {which}: {e}")))?;
        let line = match io.answers.recv_timeout(timeout) {
            Ok(Ok(line)) => line,
            Ok(Err(e)) => return Err(broken(format!("cannot read its answer to {which}: {e}"))),
            Err(RecvTimeoutError::Disconnected) => {
                let status = io.child.wait().map(|s| s.to_string()).unwrap_or_default();
                *guard = None;
                return Err(broken(format!("exited ({status}) without answering {which}")));
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Some(io) = guard.take() {
                    io.kill();
                }
                return Err(broken(format!(
                    "no answer to {which} within {} s; the runner was stopped (--episode-timeout-s sets the limit)",
                    timeout.as_secs_f64()
                )));
            }
        };
        let answer: serde_json::Value =
            serde_json::from_str(line.trim()).map_err(|e| broken(format!("answered `{}` to {which}: {e}", line.trim())))?;
        if answer["ok"] != true {
            return Err(broken(format!("failed {which}: {}", answer["error"].as_str().unwrap_or("no reason given"))));
        }
        let records = read_episodes(&out_path, 0..job.count)?;
        std::fs::remove_file(&job_path).ok();
        std::fs::remove_file(&out_path).ok();
        Ok(records)
    }
}

impl Drop for Runner {
    fn drop(&mut self) {
        if let Ok(mut guard) = self.io.lock() {
            if let Some(mut io) = guard.take() {
                // Closing stdin ends the runner's loop; it shuts its Ray down and exits.
                drop(io.stdin);
                io.child.wait().ok();
            }
        }
        std::fs::remove_dir_all(&self.dir).ok();
    }
}

/// The f32 bits of the network's weights.
pub fn weight_bits(net: &PolicyNet) -> Result<Vec<WeightBits>> {
    Ok(net
        .to_weights()?
        .iter()
        .map(|(name, t)| WeightBits { name, shape: t.shape.clone(), bits: t.data.iter().map(|v| v.to_bits()).collect() })
        .collect())
}

/// Loads weights given as bits into `net` (the same spec).
pub fn load_weight_bits(net: &PolicyNet, bits: &[WeightBits]) -> Result<()> {
    let tensors = bits
        .iter()
        .map(|w| (w.name.clone(), ParamTensor { shape: w.shape.clone(), data: w.bits.iter().map(|b| f32::from_bits(*b)).collect() }))
        .collect();
    net.load_weights(&PolicyWeights::new(net.spec().clone(), tensors)?)
}

/// The collection hook of `Trainer::collect`: `run(i)` for `i` in `0..count` here, only the
/// worker's range, or the whole batch by the runner (module docs).
#[allow(clippy::too_many_arguments)]
pub(super) fn collect<F>(
    source: &EpisodeSource,
    config: &TrainConfig,
    net: &PolicyNet,
    builder: &ObservationBuilder,
    job: EpisodeJob<'_>,
    count: usize,
    run: F,
) -> Result<Vec<Episode>>
where
    F: Fn(usize) -> Result<Episode> + Sync,
{
    match source {
        EpisodeSource::Local => run_indexed(count, config.threads, || (), |_, i| run(i)),
        EpisodeSource::Worker(range) => {
            let range = range.start.min(count)..range.end.min(count);
            run_indexed(range.len(), config.threads, || (), |_, j| run(range.start + j))
        }
        EpisodeSource::Runner(runner) => {
            let (kind, round, method_count, policy) = match job {
                EpisodeJob::Guide { round, count } => (JobKind::Guide, round, count, Vec::new()),
                EpisodeJob::Policy { round, count } => (JobKind::Policy, round, count, Vec::new()),
                EpisodeJob::Restart { round, count, policy } => {
                    (JobKind::Restart, round, count, policy.iter().map(|e| e.record.clone()).collect())
                }
            };
            if count == 0 {
                return Ok(Vec::new());
            }
            let weights = if kind == JobKind::Policy { weight_bits(net)? } else { Vec::new() };
            let file = JobFile { format: JOB_FORMAT.into(), config: config.clone(), kind, round, method_count, count, weights, policy };
            let records = runner.records(&file)?;
            let records: Vec<Mutex<Option<EpisodeRecord>>> = records.into_iter().map(|r| Mutex::new(Some(r))).collect();
            run_indexed(
                records.len(),
                config.threads,
                || (),
                |_, i| {
                    let record =
                        records[i].lock().ok().and_then(|mut r| r.take()).ok_or_else(|| Error::Internal("episode taken twice".into()))?;
                    let frames = rebuild_frames(&record, builder)?;
                    Ok(Episode { record, frames: Arc::new(frames) })
                },
            )
        }
    }
}

/// Reads `{"index", "episode"}` lines whose indices are exactly `expected`, in order.
pub fn read_episodes(path: &Path, expected: Range<usize>) -> Result<Vec<EpisodeRecord>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() })?;
    let mut out = Vec::with_capacity(expected.len());
    for (n, line) in text.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        let bad = |m: String| Error::Format { path: path.to_path_buf(), message: format!("line {}: {m}", n + 1) };
        let v: serde_json::Value = serde_json::from_str(line).map_err(|e| bad(e.to_string()))?;
        let want = expected.start + n;
        if v["index"].as_u64() != Some(want as u64) {
            return Err(bad(format!("episode {} where {want} was due", v["index"])));
        }
        out.push(serde_json::from_value(v["episode"].clone()).map_err(|e| bad(e.to_string()))?);
    }
    if out.len() != expected.len() {
        return Err(Error::Format {
            path: path.to_path_buf(),
            message: format!("{} episodes where {} ({}..{}) were due", out.len(), expected.len(), expected.start, expected.end),
        });
    }
    Ok(out)
}

/// The episodes of indices `range` of `job`, flown by a trainer rebuilt from it (the worker side).
pub fn run_job(job: &JobFile, range: Range<usize>, threads: usize) -> Result<Vec<EpisodeRecord>> {
    if job.format != JOB_FORMAT {
        return Err(Error::invalid(format!("not an episode job (format `{}`, expected {JOB_FORMAT})", job.format)));
    }
    if range.end > job.count || range.is_empty() {
        return Err(Error::invalid(format!("--range {}..{}: the job has episodes 0..{}", range.start, range.end, job.count)));
    }
    let mut config = job.config.clone();
    config.threads = threads.clamp(1, 64);
    let mut trainer = Trainer::new(config)?;
    if job.kind == JobKind::Policy {
        load_weight_bits(trainer.net(), &job.weights)?;
    }
    let policy: Vec<Episode> = job.policy.iter().map(|r| Episode { record: r.clone(), frames: Arc::new(Vec::new()) }).collect();
    let expected = range.len();
    trainer.set_episode_source(EpisodeSource::Worker(range));
    let episodes = trainer.job_episodes(job.kind, job.round, job.method_count, &policy)?;
    if episodes.len() != expected {
        return Err(Error::Internal(format!("the job yielded {} episodes where {expected} were due", episodes.len())));
    }
    Ok(episodes.into_iter().map(|e| e.record).collect())
}

/// One JSON line per episode, each checked to read back exactly.
pub fn episode_lines(records: &[EpisodeRecord], first: usize) -> Result<String> {
    let mut text = String::new();
    for (k, r) in records.iter().enumerate() {
        let value = serde_json::to_value(r).map_err(|e| Error::Internal(format!("serialising an episode: {e}")))?;
        let back: std::result::Result<EpisodeRecord, _> = serde_json::from_value(value.clone());
        if !back.is_ok_and(|b| &b == r && format!("{b:?}") == format!("{r:?}")) {
            return Err(Error::Unsupported(format!("episode {} holds a value JSON cannot carry exactly (NaN or infinity)", first + k)));
        }
        text.push_str(&json!({"index": first + k, "episode": value}).to_string());
        text.push('\n');
    }
    Ok(text)
}

/// The arguments of `ocean-nav-train episodes`.
#[derive(Debug, Clone, clap::Args)]
pub struct EpisodesArgs {
    /// A job file written by a trainer with --episode-runner.
    #[arg(long)]
    pub job: PathBuf,
    /// The episode indices to fly, `A..B`.
    #[arg(long, value_name = "A..B")]
    pub range: String,
    /// Where the episodes go (JSON lines, in index order).
    #[arg(long)]
    pub out: PathBuf,
    /// Threads (the episodes do not depend on it).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
}

/// `ocean-nav-train episodes`: flies a range of a job's episodes.
pub fn episodes_command(args: &EpisodesArgs) -> Result<()> {
    let range = args
        .range
        .split_once("..")
        .and_then(|(a, b)| Some(a.trim().parse::<usize>().ok()?..b.trim().parse::<usize>().ok()?))
        .filter(|r| r.start < r.end)
        .ok_or_else(|| Error::invalid(format!("--range `{}`: expected A..B with whole numbers A < B", args.range)))?;
    let text = std::fs::read_to_string(&args.job).map_err(|e| Error::FileNotFound { path: args.job.clone(), message: e.to_string() })?;
    let job: JobFile = serde_json::from_str(&text).map_err(|e| Error::Format { path: args.job.clone(), message: e.to_string() })?;
    let first = range.start;
    let records = run_job(&job, range, args.threads)?;
    std::fs::write(&args.out, episode_lines(&records, first)?)
        .map_err(|e| Error::FileNotFound { path: args.out.clone(), message: e.to_string() })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A round's three batches flown as jobs, split into ranges and read back, are exactly the
    /// trainer's own episodes, observations included.
    #[test]
    fn jobs_split_into_ranges_give_the_local_episodes() {
        let config = TrainConfig { threads: 2, ..TrainConfig::preset("tiny").unwrap() };
        let trainer = Trainer::new(config.clone()).unwrap();
        let dir = std::env::temp_dir().join(format!("ocean-nav-remote-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let round = 1;
        let policy = trainer.job_episodes(JobKind::Policy, round, 3, &[]).unwrap();
        let guide = trainer.job_episodes(JobKind::Guide, round, 2, &[]).unwrap();
        let restarts = trainer.job_episodes(JobKind::Restart, round, 2, &policy).unwrap();
        assert_eq!((policy.len(), guide.len()), (3, 2));
        for (kind, method_count, local) in [(JobKind::Policy, 3, &policy), (JobKind::Guide, 2, &guide), (JobKind::Restart, 2, &restarts)] {
            let job = JobFile {
                format: JOB_FORMAT.into(),
                config: config.clone(),
                kind,
                round,
                method_count,
                count: local.len(),
                weights: if kind == JobKind::Policy { weight_bits(trainer.net()).unwrap() } else { Vec::new() },
                policy: if kind == JobKind::Restart { policy.iter().map(|e| e.record.clone()).collect() } else { Vec::new() },
            };
            // Through the file format, as a worker reads it.
            let job: JobFile = serde_json::from_str(&serde_json::to_string(&job).unwrap()).unwrap();
            let path = dir.join("episodes.jsonl");
            let mut text = String::new();
            let cut = local.len() / 2;
            for range in [0..cut, cut..local.len()].into_iter().filter(|r| !r.is_empty()) {
                text.push_str(&episode_lines(&run_job(&job, range.clone(), 1).unwrap(), range.start).unwrap());
            }
            std::fs::write(&path, text).unwrap();
            let records = read_episodes(&path, 0..local.len()).unwrap();
            for (r, e) in records.iter().zip(local.iter()) {
                assert_eq!(r, &e.record, "{kind:?}");
                assert_eq!(&rebuild_frames(r, trainer.builder()).unwrap(), e.frames.as_ref(), "{kind:?} observations");
            }
            assert!(read_episodes(&path, 0..local.len() + 1).is_err());
        }
        let mut bad = dummy(&config);
        bad.format = "x".into();
        assert!(run_job(&bad, 0..1, 1).unwrap_err().to_string().contains("not an episode job"));
        assert!(run_job(&dummy(&config), 0..2, 1).unwrap_err().to_string().contains("the job has episodes 0..1"));
        std::fs::remove_dir_all(dir).ok();
    }

    /// A runner that takes the job and never answers fails the batch at the limit, naming the
    /// job; one that exits without answering is reported as such; the default limit grows with
    /// the batch.
    #[test]
    fn a_silent_runner_fails_the_batch_at_its_time_limit() {
        let config = TrainConfig::preset("tiny").unwrap();
        let job = JobFile { kind: JobKind::Policy, round: 2, count: 3, ..dummy(&config) };
        let runner = Runner::new("read request; exec sleep 600").unwrap().with_timeout(Some(Duration::from_millis(500))).unwrap();
        let started = std::time::Instant::now();
        let err = runner.records(&job).unwrap_err().to_string();
        assert!(err.contains("no answer to job 1 (policy episodes 0..3 of round 2) within 0.5 s"), "{err}");
        assert!(started.elapsed() < Duration::from_secs(20), "{:?}", started.elapsed());
        // The runner was stopped; the next batch starts a new one.
        let err = runner.records(&job).unwrap_err().to_string();
        assert!(err.contains("no answer to job 1"), "{err}");
        let gone = Runner::new("read request; exit 3").unwrap();
        let err = gone.records(&job).unwrap_err().to_string();
        assert!(err.contains("without answering job 1") && err.contains('3'), "{err}");
        assert!(Runner::new("x").unwrap().with_timeout(Some(Duration::ZERO)).is_err());
        assert_eq!(default_timeout(4), Duration::from_secs(540));
        assert_eq!(Runner::new("x").unwrap().timeout_for(0), Duration::from_secs(300));
    }

    fn dummy(config: &TrainConfig) -> JobFile {
        JobFile {
            format: JOB_FORMAT.into(),
            config: config.clone(),
            kind: JobKind::Guide,
            round: 0,
            method_count: 1,
            count: 1,
            weights: Vec::new(),
            policy: Vec::new(),
        }
    }
}
