//! `ocean-nav`: the command line. `ocean-nav eval` runs the seeded evaluation suites and writes
//! the paper's tables (Markdown), every trial (JSON, CSV) and pictures (PNG, SVG).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use clap::{Parser, Subcommand};
use ocean_nav::evaluation::{self, plots, report, Method, MissionTemplate, RunOptions, Suite};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, CurrentField, Obstacles, PatternKind};
use ocean_nav::{Error, Result};

#[derive(Parser)]
#[command(name = "ocean-nav", version, about = "Navigation through ocean currents: evaluation and tools")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the seeded evaluation suites (the paper's Tables I–III) and write tables and pictures.
    Eval(EvalArgs),
}

#[derive(clap::Args)]
struct EvalArgs {
    /// Artificial patterns to evaluate (vortex, meander, spin, centripetal, uniform, double_gyre).
    #[arg(long, value_delimiter = ',', default_value = "vortex,meander,spin,centripetal")]
    patterns: Vec<String>,
    /// Peak current speed of the artificial patterns (m/s); the vehicle's speed is 1 m/s, and
    /// the paper's premise is currents no stronger than the vehicle.
    #[arg(long, default_value_t = 0.9)]
    peak_speed: f64,
    /// Trials per artificial pattern (the paper: 50).
    #[arg(long, default_value_t = 50)]
    trials: usize,
    /// Methods to fly.
    #[arg(long, value_delimiter = ',', default_value = "straight,compensating")]
    methods: Vec<String>,
    /// Base seed of the trials.
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "out/eval")]
    out: PathBuf,
    /// Trajectory pictures for the first N trials of each suite.
    #[arg(long, default_value_t = 1)]
    pictures: usize,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn artificial_suite(name: &str, peak_speed_mps: f64, trials: usize, seed: u64) -> Result<Suite> {
    let kind = PatternKind::from_name(name)?;
    let mut options = AnalyticOptions::new(kind);
    options.peak_speed_mps = peak_speed_mps;
    let field = AnalyticField::new(options, Obstacles::none())?;
    let extent = field.extent();
    let field: Arc<dyn CurrentField> = Arc::new(field);
    let template = MissionTemplate::for_domain(extent.width_m(), extent.height_m());
    let trials = evaluation::generate_trials(field.as_ref(), &template, trials, seed ^ kind as u64)?;
    Ok(Suite { name: kind.name().to_string(), field, template, trials, note: String::new() })
}

fn methods(names: &[String]) -> Result<Vec<Arc<dyn Method>>> {
    let available = evaluation::baseline_methods();
    names
        .iter()
        .map(|n| {
            available.iter().find(|m| m.name() == *n).cloned().ok_or_else(|| {
                let known: Vec<String> = available.iter().map(|m| m.name()).collect();
                Error::invalid(format!("unknown method `{n}` (available: {})", known.join(", ")))
            })
        })
        .collect()
}

fn write(path: PathBuf, text: &str) -> Result<PathBuf> {
    std::fs::write(&path, text).map_err(|e| Error::FileNotFound { path: path.clone(), message: e.to_string() })?;
    Ok(path)
}

fn eval(args: &EvalArgs) -> Result<()> {
    let started = std::time::Instant::now();
    let suites = args.patterns.iter().map(|p| artificial_suite(p, args.peak_speed, args.trials, args.seed)).collect::<Result<Vec<_>>>()?;
    let methods = methods(&args.methods)?;
    let options = RunOptions {
        threads: args.threads.unwrap_or_else(|| RunOptions::default().threads),
        progress: !args.quiet,
        keep_trajectories: args.pictures,
    };
    let result = evaluation::run(&suites, &methods, None, options)?;
    std::fs::create_dir_all(&args.out).map_err(|e| Error::FileNotFound { path: args.out.clone(), message: e.to_string() })?;
    let markdown = report::markdown(&result);
    let mut written = vec![
        write(args.out.join("tables.md"), &markdown)?,
        write(args.out.join("trials.csv"), &report::csv(&result))?,
        write(
            args.out.join("results.json"),
            &serde_json::to_string_pretty(&serde_json::json!({
                "summaries": report::summarise(&result),
                "trials": result.results.iter().map(|r| { let mut r = r.clone(); r.trajectory.clear(); r }).collect::<Vec<_>>(),
            }))
            .map_err(|e| Error::Internal(e.to_string()))?,
        )?,
    ];
    let pictures = args.out.join("pictures");
    for suite in &suites {
        for trial in 0..args.pictures.min(suite.trials.len()) {
            written.extend(plots::trajectories(&result, suite.field.as_ref(), &suite.name, trial, &pictures)?);
        }
        written.extend(plots::costs(&result, &suite.name, &pictures)?);
    }
    println!("{markdown}");
    println!(
        "{} trials x {} methods in {:.1} s; wrote:",
        result.results.len() / methods.len().max(1),
        methods.len(),
        started.elapsed().as_secs_f64()
    );
    for p in written {
        println!("  {}", p.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match &cli.command {
        Command::Eval(args) => eval(args),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ocean-nav: {e}");
            ExitCode::FAILURE
        }
    }
}
