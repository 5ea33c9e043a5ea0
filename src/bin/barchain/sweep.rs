//! `barchain sweep`: its options, the lines that say up front what the run will do and where
//! its outputs go, and its summary line; the run itself is `barchain::sweep::run`.

use crate::error::CliError;
use barchain::case::Case;
use barchain::sweep::manifest::manifest_path;
use barchain::sweep::dataset::plot_path;
use barchain::sweep::run::{run_spec, BackendChoice, RunStart, SweepRun};
use barchain::sweep::{Designs, Format, RunOptions, Shard, SweepSpec, WriteMode};
use clap::Args;
use std::path::{Path, PathBuf};

/// Options of `barchain sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// Sweep spec (TOML): case, aero, flow, speeds {from,to,step} [m/s], sampling, samples, seed, check_modes, [[axis]].
    pub spec: PathBuf,
    /// Screening backend: auto (a hardware GPU if present, else CPU), gpu (any adapter, software included), cpu.
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: BackendChoice,
    /// Output dataset (CSV); the manifest goes to OUT.manifest.json, the plot to OUT with .svg (OUT.plot.svg if OUT ends in .svg), the lock to OUT.lock. Default: SPEC stem + .csv.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Dataset format: csv or parquet (typed columns, manifest in the metadata). Default: from --out's extension (.parquet, else CSV); the default --out gets this extension.
    #[arg(long, value_enum)]
    format: Option<Format>,
    /// Evaluate the designs i with i % N == I only (default from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT).
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Continue an interrupted run (OUT.partial) without repeating or losing designs; on a finished dataset of this spec it says so and does nothing (exit 0).
    #[arg(long)]
    resume: bool,
    /// Replace an existing dataset, manifest or plot at OUT, or discard an interrupted run (never the spec or the case).
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Designs per chunk (the unit written at once, and the most a kill can lose).
    #[arg(long, default_value_t = 256)]
    pub chunk: usize,
    /// Skip the summary plot (the SLURM array tasks do; their merge job draws it).
    #[arg(long)]
    no_plot: bool,
    /// Write the sweep as a SLURM array job of N tasks (shard I/N into OUT.part-I-of-N) plus a
    /// merge job into OUT that waits for them (afterok): scripts in OUT.slurm/. See README.
    #[arg(long, value_name = "N", conflicts_with_all = ["shard", "resume"])]
    slurm: Option<usize>,
    /// With --slurm: an sbatch option for the jobs (time=02:00:00, partition=P, account=A,
    /// mem=4G …), or throttle=K for at most K tasks at once (the array's %K). Repeatable.
    #[arg(long = "slurm-opt", value_name = "KEY=VALUE", requires = "slurm")]
    pub slurm_opts: Vec<String>,
    /// With --slurm: submit both jobs through sbatch and print their ids.
    #[arg(long, requires = "slurm")]
    pub submit: bool,
}

/// `barchain sweep`: lock and check the output, validate the spec, the case and every design,
/// say what the run will do, evaluate the shard's pending designs chunk by chunk, publish the
/// dataset and its plot.
pub fn run(args: SweepArgs) -> Result<(), CliError> {
    let started = std::time::Instant::now();
    let spec = SweepSpec::load(&args.spec)?;
    let format = args.format;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(args.spec.file_stem().map(|s| s.to_os_string()).unwrap_or_default()).with_extension(format.unwrap_or(Format::Csv).extension())
    });
    if let Some(f) = format.filter(|&f| f != Format::of_output(&out)) {
        return Err(CliError::Usage(format!("--format {} with --out {}: a name ending in .parquet is Parquet, any other CSV; give --out a .{} name or drop --format", f.extension(), out.display(), f.extension())));
    }
    barchain::gradient::Parameter::parse_names(spec.gradients(), &Case::load(spec.case_path())?)?;
    if let Some(tasks) = args.slurm {
        let case = Case::load(spec.case_path())?;
        let base = spec.validate_fields(|field| case.get(field).map_err(|e| e.to_string()))?;
        return crate::slurm::run(&args, tasks, &out, Designs::new(&spec, &base)?.len());
    }
    let mode = WriteMode { resume: args.resume, force: args.force, inputs: vec![args.spec.clone(), spec.case_path().to_path_buf()] };
    let shard = match &args.shard {
        Some(text) => Shard::parse(text)?,
        None => Shard::from_env()?.unwrap_or(Shard::WHOLE),
    };
    let run = SweepRun { spec: args.spec.clone(), out: out.clone(), shard, mode, options: RunOptions { chunk_size: args.chunk, quiet: args.quiet } };
    let plot = (!args.no_plot).then(|| plot_path(&out));
    let outcome = run_spec(&run, &spec, args.backend, |start| eprint!("{}", banner(&args.spec, &out, plot.as_deref(), shard, start)), |_, _| Ok(()))?;
    let manifest_file = manifest_path(&out);
    let Some(manifest) = outcome.manifest else {
        eprintln!("{}: already complete (see {}); nothing to resume", out.display(), manifest_file.display());
        return Ok(());
    };
    let plot = if args.no_plot { String::new() } else { format!("; plot {}", barchain::report::sweep::write_summary_plot(&out, &spec)?.display()) };
    let counts = &manifest.counts;
    if counts.modes_unconverged > 0 {
        eprintln!(
            "warning: modal convergence: {} of {} designs re-run with twice the modes moved their flutter speed by more than 2 % or changed mode (flag modes_unconverged); retain more modes (analysis.modes)",
            counts.modes_unconverged, counts.modes_checked
        );
    }
    eprintln!(
        "{}: {} designs ({} this run, {} resumed), {} flagged, {} refined, backends {} — {:.2} s{plot}; manifest {}",
        out.display(), counts.designs, outcome.evaluated, outcome.already_done,
        counts.flagged, counts.refined, manifest.backends.join("+"), started.elapsed().as_secs_f64(), manifest_file.display()
    );
    Ok(())
}

/// The lines printed before the first chunk: what is evaluated, on which backend, and where
/// every output goes.
fn banner(spec: &Path, out: &Path, plot: Option<&Path>, shard: Shard, start: &RunStart) -> String {
    let adapter = start.adapter.as_deref().map(|a| format!(" ({a})")).unwrap_or_default();
    let shard_text = if shard == Shard::WHOLE { String::new() } else { format!(", shard {shard}: {} of them", start.shard_designs) };
    let resumed = if start.already_done > 0 { format!(", {} already done", start.already_done) } else { String::new() };
    let plot = plot.map(|p| format!(", plot {}", p.display())).unwrap_or_default();
    format!(
        "sweep {}: {} designs{shard_text}{resumed}; screening on {}{adapter}\noutputs: dataset {}, manifest {}{plot}\n",
        spec.display(), start.designs, start.backend, out.display(), manifest_path(out).display()
    )
}
