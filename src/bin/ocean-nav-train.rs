//! `ocean-nav-train`: trains the learned policy by guided policy search and writes the ONNX model
//! the library runs; `ocean-nav-train evaluate` measures a model on held-out missions.
//!
//! ```text
//! ocean-nav-train train --preset default --seed 1 --output models/policy.onnx --run-dir runs/default
//! ocean-nav-train train --config my.toml --rounds 20 --resume --run-dir runs/default
//! ocean-nav-train evaluate --model models/policy.onnx --missions 100 --seed 2024
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use ocean_nav::controllers::ilqr::IlqrOptions;
use ocean_nav::controllers::mpc::{IlqrMpc, MpcOptions};
use ocean_nav::controllers::policy::{ActionSelection, Policy, PolicyContract, PolicyController, RuntimeOptions};
use ocean_nav::controllers::{CurrentCompensating, StraightToGoal};
use ocean_nav::fields::PatternKind;
use ocean_nav::training::episodes::{ActionChoice, CandleController};
use ocean_nav::training::evaluate::{evaluate, held_out_rules, PatternResult};
use ocean_nav::training::scenario::ScenarioConfig;
use ocean_nav::training::{RunPaths, TrainConfig, Trainer};
use ocean_nav::vehicle::Glider;
use ocean_nav::{Error, Result};

#[derive(Parser)]
#[command(name = "ocean-nav-train", version, about = "Train and evaluate the ocean-nav learned policy")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train (or resume) and export the ONNX model.
    Train(TrainArgs),
    /// Success rates of a model on held-out missions per artificial pattern.
    Evaluate(EvalArgs),
    /// Fly a range of a training job's episodes (the worker side of --episode-runner).
    Episodes(ocean_nav::training::remote::EpisodesArgs),
    /// How closely a model imitates the time-optimal teacher on held-out teacher states
    /// (`training::imitation`), beside the straight-to-goal command and zero.
    Imitation(ImitationArgs),
}

#[derive(Args)]
struct ImitationArgs {
    /// The ONNX model.
    #[arg(long)]
    model: PathBuf,
    /// Training configuration whose scenario mixture and guide are used (default: the `default`
    /// preset: all six patterns at 0.3–1.5 m/s, the time-optimal teacher).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Patterns, comma-separated (default: the configuration's).
    #[arg(long, value_delimiter = ',')]
    patterns: Option<Vec<String>>,
    /// Peak current range `LO HI` (m/s; default: the configuration's).
    #[arg(long, num_args = 2)]
    peak_speed: Option<Vec<f64>>,
    /// Teacher episodes.
    #[arg(long, default_value_t = 20)]
    episodes: usize,
    /// Seed of the held-out scenarios.
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    #[arg(long, default_value_t = 2)]
    threads: usize,
}

fn imitation_cmd(args: ImitationArgs) -> Result<()> {
    let mut config = match &args.config {
        Some(path) => TrainConfig::from_file(path)?,
        None => TrainConfig::preset("default")?,
    };
    if let Some(p) = &args.patterns {
        config.set_patterns(p)?;
    }
    if let Some(r) = &args.peak_speed {
        config.scenario.peak_speed_mps = ocean_nav::training::scenario::Range::new(r[0], r[1]);
    }
    let config = config.validated()?;
    let bytes = std::fs::read(&args.model).map_err(|e| Error::FileNotFound { path: args.model.clone(), message: e.to_string() })?;
    let (contract, weights) = ocean_nav::controllers::policy::read_onnx(&bytes)?;
    let report = ocean_nav::training::imitation::imitation_report(
        &weights,
        &contract,
        &config.guide,
        &config.scenario,
        args.episodes,
        args.seed,
        args.threads,
    )?;
    println!("{}", serde_json::to_string_pretty(&report).map_err(|e| Error::Internal(e.to_string()))?);
    Ok(())
}

#[derive(Args)]
struct TrainArgs {
    /// Configuration file (JSON or TOML); flags override it.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Preset: paper, default or tiny (ignored with --config unless the file names none).
    #[arg(long)]
    preset: Option<String>,
    /// Patterns to train on, comma-separated (vortex,meander,spin,centripetal).
    #[arg(long, value_delimiter = ',')]
    patterns: Option<Vec<String>>,
    /// Guided policy-gradient rounds after the warm start.
    #[arg(long)]
    rounds: Option<usize>,
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads for episode collection (the result does not depend on it).
    #[arg(long)]
    threads: Option<usize>,
    /// Where the ONNX model goes.
    #[arg(long, default_value = "policy.onnx")]
    output: PathBuf,
    /// Directory of the checkpoint and the JSON-lines log.
    #[arg(long, default_value = "train-run")]
    run_dir: PathBuf,
    /// Continue from the checkpoint in --run-dir.
    #[arg(long)]
    resume: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Also evaluate the trained network on this many held-out missions per pattern.
    #[arg(long, default_value_t = 0)]
    evaluate: usize,
    /// Fly the episodes through this episode runner, a shell command (e.g. `python -m
    /// ocean_nav.distributed episode-runner --workers 2`, on Ray); the model does not depend on it.
    #[arg(long, value_name = "COMMAND")]
    episode_runner: Option<String>,
    /// Time limit of each batch of episodes the runner flies (s; default: 300 plus 60 per
    /// episode); a runner that does not answer in time is stopped and training fails.
    #[arg(long, value_name = "SECONDS", requires = "episode_runner")]
    episode_timeout_s: Option<f64>,
}

#[derive(Args)]
struct EvalArgs {
    /// An ONNX model (run through ONNX Runtime, as the library runs it).
    #[arg(long, conflicts_with = "checkpoint")]
    model: Option<PathBuf>,
    /// A training checkpoint directory (run through the trainer's candle network).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Instead of a model, a reference controller on the same missions: `guide` (the paper's
    /// training guide, iLQR-MPC with the default preset's settings), `teacher` (the default
    /// preset's time-optimal teacher), `compensating` or `straight`.
    #[arg(long, conflicts_with_all = ["model", "checkpoint"])]
    baseline: Option<String>,
    /// Missions per pattern.
    #[arg(long, default_value_t = 100)]
    missions: usize,
    /// Evaluation seed.
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    /// Patterns, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "vortex,meander,spin,centripetal")]
    patterns: Vec<String>,
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Write the results as JSON here too.
    #[arg(long)]
    json: Option<PathBuf>,
}

fn print_results(results: &[PatternResult]) {
    println!("{:<12} {:>8} {:>8} {:>12} {:>10}  outcomes", "pattern", "missions", "success", "time cost s", "step cost");
    for r in results {
        let o: Vec<String> = r.outcomes.iter().map(|(n, c)| format!("{n} {c}")).collect();
        println!(
            "{:<12} {:>8} {:>8.3} {:>12} {:>10}  {}",
            r.pattern,
            r.missions,
            r.success_rate,
            r.mean_time_cost_s.map_or("-".into(), |v| format!("{v:.0}")),
            r.mean_step_cost.map_or("-".into(), |v| format!("{v:.1}")),
            o.join(", ")
        );
    }
}

fn train(args: TrainArgs) -> Result<()> {
    let mut config = match (&args.config, &args.preset) {
        (Some(path), _) => TrainConfig::from_file(path)?,
        (None, Some(p)) => TrainConfig::preset(p)?,
        (None, None) => TrainConfig::preset("default")?,
    };
    if let (Some(_), Some(p)) = (&args.config, &args.preset) {
        if *p != config.preset {
            return Err(Error::invalid(format!("--preset {p} contradicts the config file's preset `{}`", config.preset)));
        }
    }
    if let Some(p) = &args.patterns {
        config.set_patterns(p)?;
    }
    if let Some(r) = args.rounds {
        config.rounds = r;
    }
    if let Some(s) = args.seed {
        config.seed = s;
    }
    if let Some(t) = args.threads {
        config.threads = t;
    }
    let config = config.validated()?;
    let paths = RunPaths::in_dir(&args.run_dir);
    let episodes = match &args.episode_runner {
        Some(command) => {
            let timeout = match args.episode_timeout_s {
                Some(t) if t.is_finite() && t > 0.0 && t < 1e9 => Some(std::time::Duration::from_secs_f64(t)),
                Some(t) => return Err(ocean_nav::Error::invalid(format!("--episode-timeout-s must be positive seconds, got {t}"))),
                None => None,
            };
            let runner = ocean_nav::training::remote::Runner::new(command)?.with_timeout(timeout)?;
            ocean_nav::training::remote::EpisodeSource::Runner(Box::new(runner))
        }
        None => ocean_nav::training::remote::EpisodeSource::Local,
    };
    let trainer = ocean_nav::training::run_with(config, &paths, args.resume, !args.quiet, episodes)?;
    let total_s = trainer.training_time_s();
    let command: Vec<String> = std::env::args().collect();
    let provenance = serde_json::json!({
        "trainer": format!("ocean-nav-train {}", ocean_nav::VERSION),
        "command": command.join(" "),
        "preset": trainer.config().preset,
        "seed": trainer.config().seed,
        "rounds": trainer.config().rounds,
        "guide": trainer.config().guide.kind,
        "patterns": trainer.config().scenario.patterns.iter().map(|k| k.name()).collect::<Vec<_>>(),
        "wall_time_s": (total_s * 10.0).round() / 10.0,
        "last_round": trainer.logs().last(),
    });
    let mut contract: PolicyContract = trainer.contract().clone();
    contract.training = Some(provenance);
    let weights = trainer.weights()?;
    ocean_nav::controllers::policy::write_onnx(&args.output, &weights, &contract)?;
    eprintln!("wrote {} after {:.0} s of training ({} parameters)", args.output.display(), total_s, trainer.net().parameter_count());
    if args.evaluate > 0 {
        let results = evaluate_trainer(&trainer, &PatternKind::PAPER, args.evaluate, 2024, trainer.config().threads)?;
        print_results(&results);
    }
    Ok(())
}

fn evaluate_trainer(trainer: &Trainer, patterns: &[PatternKind], missions: usize, seed: u64, threads: usize) -> Result<Vec<PatternResult>> {
    let rates = &trainer.contract().actions.turn_rates_radps;
    let like = held_out_rules(trainer.config().scenario.glider, trainer.config().scenario.dt_s);
    evaluate(patterns, &like, missions, seed, threads, || {
        use rand::SeedableRng;
        Ok(Box::new(
            CandleController::new(trainer.net(), trainer.builder(), rates, ActionChoice::Greedy, rand_chacha::ChaCha8Rng::seed_from_u64(0))
                .with_decode(trainer.contract().actions.decode),
        ))
    })
}

fn evaluate_cmd(args: EvalArgs) -> Result<()> {
    let patterns = args.patterns.iter().map(|p| PatternKind::from_name(p)).collect::<Result<Vec<_>>>()?;
    if let Some(name) = &args.baseline {
        let guide = TrainConfig::preset("default")?.guide;
        let options = MpcOptions {
            horizon_steps: guide.horizon_steps,
            replan_every_steps: guide.replan_every_steps,
            max_iterations_per_replan: guide.max_iterations_per_replan,
            ..MpcOptions::default()
        };
        let like = held_out_rules(Glider::default(), ScenarioConfig::default().dt_s);
        let results = match name.as_str() {
            "guide" => evaluate(&patterns, &like, args.missions, args.seed, args.threads, || {
                Ok(Box::new(IlqrMpc::new(IlqrOptions::default(), options)?))
            })?,
            "teacher" => {
                let teacher = TrainConfig::preset("default")?.guide;
                evaluate(&patterns, &like, args.missions, args.seed, args.threads, || {
                    ocean_nav::training::teacher::make_guide(&teacher, false)
                })?
            }
            "compensating" => evaluate(&patterns, &like, args.missions, args.seed, args.threads, || Ok(Box::new(CurrentCompensating)))?,
            "straight" => evaluate(&patterns, &like, args.missions, args.seed, args.threads, || Ok(Box::new(StraightToGoal)))?,
            other => return Err(Error::invalid(format!("unknown baseline `{other}` (guide, teacher, compensating, straight)"))),
        };
        print_results(&results);
        return Ok(());
    }
    let results = match (&args.model, &args.checkpoint) {
        (Some(model), None) => {
            let policy = std::sync::Arc::new(Policy::load(model, &RuntimeOptions::default())?);
            let c = policy.contract();
            let like =
                held_out_rules(Glider { speed_mps: c.speed_mps, max_turn_rate_radps: c.max_turn_rate_radps, ..Glider::default() }, c.dt_s);
            evaluate(&patterns, &like, args.missions, args.seed, args.threads, || {
                Ok(Box::new(PolicyController::new(policy.clone(), ActionSelection::Greedy)?))
            })?
        }
        (None, Some(dir)) => {
            let trainer = Trainer::load_checkpoint(dir)?;
            evaluate_trainer(&trainer, &patterns, args.missions, args.seed, args.threads)?
        }
        _ => return Err(Error::invalid("give --model FILE.onnx or --checkpoint DIR")),
    };
    print_results(&results);
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&results).map_err(|e| Error::Internal(e.to_string()))?;
        std::fs::write(path, json).map_err(|e| Error::FileNotFound { path: path.clone(), message: e.to_string() })?;
    }
    Ok(())
}

fn main() -> ExitCode {
    ocean_nav::training::keep_freed_memory();
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Train(a) => train(a),
        Command::Evaluate(a) => evaluate_cmd(a),
        Command::Episodes(a) => ocean_nav::training::remote::episodes_command(&a),
        Command::Imitation(a) => imitation_cmd(a),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ocean-nav-train: {e}");
            ExitCode::FAILURE
        }
    }
}
