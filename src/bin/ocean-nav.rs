//! `ocean-nav`: the command line. `ocean-nav eval` runs the seeded evaluation suites and writes
//! the paper's tables (Markdown), every trial (JSON, CSV), every trajectory (CSV, GeoJSON on
//! real data) and pictures (PNG, SVG).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use clap::{Parser, Subcommand};
use ocean_nav::evaluation::methods::{methods_by_name, MinTimeReference};
use ocean_nav::evaluation::real::{self, Overrides, RealArea};
use ocean_nav::evaluation::{self, plots, report, tracks, MissionTemplate, ReferenceTime, RunOptions, Suite};
use ocean_nav::fields::{AnalyticField, AnalyticOptions, CurrentField, ForecastOptions, Obstacles, PatternKind};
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
    /// Plan a glider route through an ocean-model file; write GeoJSON, CSV or a Slocum goto list.
    Plan(ocean_nav::export::cli::PlanArgs),
}

/// A count of at least 1 (trials, threads), with a clear message otherwise.
fn count(text: &str) -> std::result::Result<usize, String> {
    match text.trim().parse::<i64>() {
        Ok(n) if n >= 1 => usize::try_from(n).map_err(|_| format!("{n} is too large")),
        Ok(n) => Err(format!("must be at least 1, got {n}")),
        Err(_) => Err(format!("`{text}` is not a whole number")),
    }
}

/// A count of 0 or more.
fn count0(text: &str) -> std::result::Result<usize, String> {
    match text.trim().parse::<i64>() {
        Ok(n) if n >= 0 => usize::try_from(n).map_err(|_| format!("{n} is too large")),
        Ok(n) => Err(format!("must be 0 or more, got {n}")),
        Err(_) => Err(format!("`{text}` is not a whole number")),
    }
}

/// A finite positive number.
fn positive(text: &str) -> std::result::Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("must be a positive number, got {v}")),
        Err(_) => Err(format!("`{text}` is not a number")),
    }
}

#[derive(clap::Args)]
struct EvalArgs {
    /// Artificial patterns to evaluate (vortex, meander, spin, centripetal, uniform, double_gyre);
    /// `none` (or empty) for none.
    #[arg(long, value_delimiter = ',', default_value = "vortex,meander,spin,centripetal")]
    patterns: Vec<String>,
    /// Peak current speed of the artificial patterns (m/s); their vehicle's speed is 1 m/s.
    #[arg(long, default_value_t = 0.9, value_parser = positive, allow_negative_numbers = true)]
    peak_speed: f64,
    /// Trials per artificial pattern (the paper: 50).
    #[arg(long, default_value_t = 50, value_parser = count, allow_negative_numbers = true)]
    trials: usize,
    /// Real-data presets: `shelf` (three 8–15 km areas of the WCOFS ROMS file, 0.5 m/s glider,
    /// 2–4 km missions in its 3 h), `basin` (Gulf Stream, equatorial Pacific and Antarctic
    /// Circumpolar Current areas of the CMEMS month, 0.4 m/s glider, 300–800 km missions in its
    /// 25 days); `none` for neither.
    #[arg(long, value_delimiter = ',', default_value = "shelf,basin")]
    real: Vec<String>,
    /// An extra real-data area `NAME=WEST,SOUTH,EAST,NORTH[@FILE]` (degrees; the basin preset's
    /// mission settings; FILE defaults to the basin file). Repeatable.
    #[arg(long = "area", allow_hyphen_values = true)]
    areas: Vec<String>,
    /// Directory of the real-data files (default: $OCEAN_NAV_DATA_DIR, else `../shared/data/ocean`
    /// from the working directory, the installation or the source tree).
    #[arg(long)]
    data_dir: Option<PathBuf>,
    /// File of the shelf preset (default: WCOFS_subset.nc in the data directory).
    #[arg(long)]
    shelf_file: Option<PathBuf>,
    /// File of the basin preset and of `--area` without a file (default:
    /// cmems_glo_cur_2024-01_1deg_5day.nc in the data directory).
    #[arg(long)]
    basin_file: Option<PathBuf>,
    /// Trials per real-data area (the paper: 15).
    #[arg(long, default_value_t = 15, value_parser = count, allow_negative_numbers = true)]
    real_trials: usize,
    /// Glider speed in every real-data area (m/s), instead of each preset's.
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    real_speed: Option<f64>,
    /// Start–goal distance range in every real-data area, `MIN,MAX` (km).
    #[arg(long)]
    real_distance_km: Option<String>,
    /// Mission time limit in every real-data area (hours; default: the data's span).
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    real_time_limit_h: Option<f64>,
    /// Control interval in every real-data area (s).
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    real_dt: Option<f64>,
    /// Methods to fly: straight, compensating, ilqr-mpc, time-optimal, policy.
    #[arg(long, value_delimiter = ',', default_value = "policy,ilqr-mpc,time-optimal,straight,compensating")]
    methods: Vec<String>,
    /// ONNX policy for the `policy` method (default: $OCEAN_NAV_POLICY, else models/policy.onnx
    /// from the working directory, the installation or the source tree).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Skip the minimum-travel-time reference T*.
    #[arg(long)]
    no_reference: bool,
    /// Base seed of the trials.
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_parser = count, allow_negative_numbers = true)]
    threads: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "out/eval")]
    out: PathBuf,
    /// Trajectory pictures for the first N trials of each suite.
    #[arg(long, default_value_t = 1, value_parser = count0, allow_negative_numbers = true)]
    pictures: usize,
    /// Do not write every trial's trajectories (`trajectories/<suite>/trial<k>.csv`, `.geojson`).
    #[arg(long)]
    no_trajectories: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Also fly every suite with the methods deciding on a forecast while the trials fly the
    /// truth (T* stays the truth's), as suites `NAME+KIND`: `persistence`, `lag[:LAG_S]`,
    /// `smoothed[:SCALE_M]`, `eddies[:AMPLITUDE_MPS[:LENGTH_SCALE_M]]` (defaults: 6 h lag,
    /// 50 km smoothing, 0.1 m/s eddies 50 km across; each trial's seed seeds its eddies; the
    /// parameters are in the suite's note). Each kind at most once. `file:PATH` (real-data areas
    /// only) takes the forecast from another file of the same area, loaded with each area's box
    /// and put on the truth's clock by the files' start times: suites `NAME+file`.
    #[arg(long, value_delimiter = ',')]
    forecast: Vec<String>,
    /// Sharded runs (`ocean_nav.distributed`): a plan, a range of trials, or a merge of shards.
    #[command(flatten)]
    shard: evaluation::shard::ShardArgs,
}

/// Where installed and source-tree files are looked for: the working directory, the
/// installation prefix (`<prefix>/bin/ocean-nav` → `<prefix>/share/ocean-nav`), the source tree
/// of a cargo build (`<root>/target/release/ocean-nav` → `<root>`) and the tree it was built from.
fn search_roots() -> Vec<PathBuf> {
    let mut roots = vec![PathBuf::from(".")];
    if let Some(bin) = std::env::current_exe().ok().and_then(|p| p.parent().map(Path::to_path_buf)) {
        if let Some(prefix) = bin.parent() {
            roots.push(prefix.join("share").join("ocean-nav"));
            // target/release/ocean-nav, or target/release/deps/... for tests.
            roots.extend(prefix.parent().map(Path::to_path_buf));
            roots.extend(prefix.parent().and_then(Path::parent).map(Path::to_path_buf));
        }
    }
    roots.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    roots
}

/// The first existing `relative` under the search roots, after the environment variable `var`;
/// otherwise an error listing where it was looked for.
fn locate(var: &str, relative: &Path, what: &str, option: &str) -> Result<PathBuf> {
    if let Some(p) = std::env::var_os(var).filter(|v| !v.is_empty()).map(PathBuf::from) {
        return if p.exists() {
            Ok(p)
        } else {
            Err(Error::FileNotFound { path: p, message: format!("{what} named by {var} does not exist") })
        };
    }
    let candidates: Vec<PathBuf> = search_roots().into_iter().map(|r| r.join(relative)).collect();
    candidates.iter().find(|p| p.exists()).cloned().ok_or_else(|| Error::FileNotFound {
        path: relative.to_path_buf(),
        message: format!(
            "no {what} found (looked at {}); pass {option} or set {var}",
            candidates.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
        ),
    })
}

fn artificial_suite(name: &str, peak_speed_mps: f64, trials: usize, seed: u64) -> Result<Suite> {
    let kind = PatternKind::from_name(name)?;
    let mut options = AnalyticOptions::new(kind);
    options.peak_speed_mps = peak_speed_mps;
    let field = AnalyticField::new(options, Obstacles::none())?;
    let extent = field.extent();
    let field: Arc<dyn CurrentField> = Arc::new(field);
    let template = MissionTemplate::for_domain(extent.width_m(), extent.height_m());
    let (trials, rejected_draws) = evaluation::trials::generate_trials_counted(field.as_ref(), &template, trials, seed ^ kind as u64)?;
    Ok(Suite { name: kind.name().to_string(), field, template, trials, note: String::new(), rejected_draws, forecast_field: None })
}

/// The real-data areas the arguments ask for.
fn real_areas(args: &EvalArgs) -> Result<Vec<RealArea>> {
    let presets: Vec<&String> = args.real.iter().filter(|p| !p.is_empty() && p.as_str() != "none").collect();
    if presets.is_empty() && args.areas.is_empty() {
        return Ok(Vec::new());
    }
    let data_dir = || -> Result<PathBuf> {
        match &args.data_dir {
            Some(d) => Ok(d.clone()),
            None => locate("OCEAN_NAV_DATA_DIR", Path::new("../shared/data/ocean"), "data directory", "--data-dir"),
        }
    };
    let file = |given: &Option<PathBuf>, name: &str| -> Result<PathBuf> {
        match given {
            Some(p) => Ok(p.clone()),
            None => Ok(data_dir()?.join(name)),
        }
    };
    let needs_basin = presets.iter().any(|p| p.as_str() == "basin") || args.areas.iter().any(|a| !a.contains('@'));
    let needs_shelf = presets.iter().any(|p| p.as_str() == "shelf");
    let shelf = if needs_shelf { file(&args.shelf_file, real::SHELF_FILE)? } else { PathBuf::new() };
    let basin = if needs_basin { file(&args.basin_file, real::BASIN_FILE)? } else { PathBuf::new() };
    let mut areas = Vec::new();
    for p in presets {
        areas.extend(real::preset_areas(p, &shelf, &basin)?);
    }
    for spec in &args.areas {
        areas.push(real::parse_area(spec, &basin)?);
    }
    let distance_m = match &args.real_distance_km {
        None => None,
        Some(text) => {
            let parsed: Option<(f64, f64)> = text.split_once(',').and_then(|(a, b)| Some((a.trim().parse().ok()?, b.trim().parse().ok()?)));
            let (lo, hi) = parsed
                .ok_or_else(|| Error::invalid(format!("--real-distance-km `{text}`: expected MIN,MAX in kilometres, e.g. 300,800")))?;
            Some((lo * 1000.0, hi * 1000.0))
        }
    };
    let overrides =
        Overrides { speed_mps: args.real_speed, distance_m, time_limit_s: args.real_time_limit_h.map(|h| h * 3600.0), dt_s: args.real_dt };
    for area in &mut areas {
        overrides.apply(area)?;
    }
    let mut names: Vec<&str> = areas.iter().map(|a| a.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(Error::invalid(format!("two real-data areas are named `{}`", w[0])));
    }
    Ok(areas)
}

fn write(path: PathBuf, text: &str) -> Result<PathBuf> {
    std::fs::write(&path, text).map_err(|e| Error::FileNotFound { path: path.clone(), message: e.to_string() })?;
    Ok(path)
}

fn eval(args: &EvalArgs) -> Result<()> {
    let started = std::time::Instant::now();
    let mut suites = args
        .patterns
        .iter()
        .filter(|p| !p.is_empty() && p.as_str() != "none")
        .map(|p| artificial_suite(p, args.peak_speed, args.trials, args.seed))
        .collect::<Result<Vec<_>>>()?;
    let areas = real_areas(args)?;
    let artificial = suites.len();
    suites.extend(real::real_suites(&areas, args.real_trials, args.seed)?);
    if suites.is_empty() {
        return Err(Error::invalid("no suites to evaluate: give --patterns, --real or --area"));
    }
    let truths = suites.clone();
    let mut kinds = Vec::new();
    for spec in args.forecast.iter().filter(|s| !s.is_empty()) {
        if let Some(file) = spec.strip_prefix("file:") {
            if kinds.contains(&"file") {
                return Err(Error::invalid("--forecast names `file` twice: give one forecast file"));
            }
            kinds.push("file");
            if file.is_empty() || areas.is_empty() {
                return Err(Error::invalid(format!(
                    "--forecast `{spec}`: a forecast file (file:PATH) is for the real-data areas (--real, --area), loaded with each area's box"
                )));
            }
            for (suite, area) in truths[artificial..].iter().zip(&areas) {
                suites.push(real::with_forecast_file(suite, area, Path::new(file))?);
            }
            continue;
        }
        let forecast = ForecastOptions::parse(spec)?;
        let kind = forecast.kind.name();
        if kinds.contains(&kind) {
            return Err(Error::invalid(format!("--forecast names `{kind}` twice: give each kind once")));
        }
        kinds.push(kind);
        for suite in &truths {
            let mut s = suite.clone();
            s.name = format!("{}+{kind}", suite.name);
            s.template.forecast = Some(forecast);
            s.note = format!("{} Methods decide on a forecast: {spec}.", suite.note).trim().to_string();
            suites.push(s);
        }
    }
    let wants_policy = args.methods.iter().any(|m| m == "policy");
    let model = match (&args.model, wants_policy) {
        (Some(p), _) => Some(p.clone()),
        (None, true) => Some(locate("OCEAN_NAV_POLICY", Path::new("models/policy.onnx"), "policy model", "--model")?),
        (None, false) => None,
    };
    let methods = methods_by_name(&args.methods, model.as_deref())?;
    let reference = MinTimeReference::default();
    let options = RunOptions {
        threads: args.threads.unwrap_or_else(|| RunOptions::default().threads),
        progress: !args.quiet,
        keep_trajectories: if args.no_trajectories { args.pictures } else { usize::MAX },
    };
    let reference = (!args.no_reference).then_some(&reference as &dyn ReferenceTime);
    // Without sharding options the whole run; a plan or a shard writes its file and stops here.
    let Some(result) = evaluation::shard::run(&args.shard, &suites, &methods, reference, options)? else {
        return Ok(());
    };
    let flown_s = started.elapsed().as_secs_f64();
    std::fs::create_dir_all(&args.out).map_err(|e| Error::FileNotFound { path: args.out.clone(), message: e.to_string() })?;
    let markdown = report::markdown(&result);
    let mut written = vec![
        write(args.out.join("tables.md"), &markdown)?,
        write(args.out.join("trials.csv"), &report::csv(&result)?)?,
        write(
            args.out.join("results.json"),
            &serde_json::to_string_pretty(&serde_json::json!({
                "reference": result.reference,
                "reference_tolerance": result.reference_tolerance,
                "rejected_draws": result.rejected_draws,
                "notes": result.notes,
                "summaries": report::summarise(&result),
                "trials": result.results.iter().map(|r| { let mut r = r.clone(); r.trajectory.clear(); r }).collect::<Vec<_>>(),
            }))
            .map_err(|e| Error::Internal(e.to_string()))?,
        )?,
    ];
    if !args.no_trajectories {
        let dir = args.out.join("trajectories");
        for suite in &suites {
            for trial in &suite.trials {
                written.extend(tracks::write_trial(&result, suite, trial.index, &dir)?);
            }
        }
    }
    let pictures = args.out.join("pictures");
    for suite in &suites {
        for trial in 0..args.pictures.min(suite.trials.len()) {
            written.extend(plots::trajectories(&result, suite.field.as_ref(), &suite.name, trial, &pictures)?);
        }
        written.extend(plots::costs(&result, &suite.name, &pictures)?);
    }
    println!("{markdown}");
    let trials: usize = suites.iter().map(|s| s.trials.len()).sum();
    println!(
        "{trials} trials x {} methods{} flown in {flown_s:.1} s on {} threads ({:.1} s with the outputs); wrote {} files, among them:",
        methods.len(),
        if args.no_reference { "" } else { " + T*" },
        options.threads,
        started.elapsed().as_secs_f64(),
        written.len()
    );
    for p in written.iter().filter(|p| !p.starts_with(args.out.join("trajectories"))) {
        println!("  {}", p.display());
    }
    if !args.no_trajectories {
        println!(
            "  {}/<suite>/trial<k>.csv (and .geojson on real data): every method's track of every trial",
            args.out.join("trajectories").display()
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match &cli.command {
        Command::Eval(args) => eval(args),
        Command::Plan(args) => ocean_nav::export::cli::run(args),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ocean-nav: {e}");
            ExitCode::FAILURE
        }
    }
}
