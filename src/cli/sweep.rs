//! `barchain sweep`: its options, the run (validate everything and take the output lock before
//! a file is created, evaluate chunk by chunk, publish) and the screening backend.

use barchain::case::Case;
use barchain::{Error, Wing};
use clap::Args;
use std::path::PathBuf;

/// Options of `barchain sweep`.
#[derive(Args)]
pub(super) struct SweepArgs {
    /// Sweep spec (TOML): case, aero, flow, speeds {from,to,step}, sampling, samples, seed, check_modes, [[axis]].
    pub(super) spec: PathBuf,
    /// Screening backend: auto (a hardware GPU if present, else CPU), gpu (any adapter, software included), cpu.
    #[arg(long, value_enum, default_value = "auto")]
    pub(super) backend: BackendArg,
    /// Output dataset (CSV); the manifest goes to OUT.manifest.json, the plot to OUT with .svg (OUT.plot.svg if OUT ends in .svg), the lock to OUT.lock. Default: SPEC stem + .csv.
    #[arg(long)]
    out: Option<PathBuf>,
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
    pub(super) chunk: usize,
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
    pub(super) slurm_opts: Vec<String>,
    /// With --slurm: submit both jobs through sbatch and print their ids.
    #[arg(long, requires = "slurm")]
    pub(super) submit: bool,
}

#[derive(Clone, Copy, PartialEq, Debug, clap::ValueEnum)]
pub(super) enum BackendArg {
    Auto,
    Gpu,
    Cpu,
}

/// `barchain sweep`: lock and check the output, validate the spec, the case and every design,
/// evaluate the shard's pending designs chunk by chunk, publish the dataset and its plot.
pub(super) fn sweep_command(args: SweepArgs) -> Result<(), Error> {
    use barchain::sweep::{self, dataset, engine, DatasetWriter, Designs, Manifest, RunIdentity, RunOptions, Shard, SweepError, SweepSpec, WriteMode};
    let started = std::time::Instant::now();
    let spec = SweepSpec::load(&args.spec)?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(args.spec.file_stem().map(|s| s.to_os_string()).unwrap_or_default()).with_extension("csv")
    });
    barchain::gradient::Parameter::parse_names(spec.gradients(), &Case::load(spec.case_path())?)?;
    if let Some(tasks) = args.slurm {
        let case = Case::load(spec.case_path())?;
        let base = spec.validate_fields(|field| case.get(field).map_err(|e| e.to_string()))?;
        return super::slurm::slurm_command(&args, tasks, &out, Designs::new(&spec, &base)?.len());
    }
    let mode = WriteMode { resume: args.resume, force: args.force, inputs: vec![args.spec.clone(), spec.case_path().to_path_buf()] };
    dataset::check_output_location(&out, &mode.inputs)?;
    let lock = dataset::OutputLock::acquire(&out)?;
    let case = Case::load(spec.case_path())?;
    let base = spec.validate_fields(|field| case.get(field).map_err(|e| e.to_string()))?;
    let designs = Designs::new(&spec, &base)?;
    let shard = match &args.shard {
        Some(text) => Shard::parse(text)?,
        None => Shard::from_env()?.unwrap_or(Shard::WHOLE),
    };
    if args.chunk == 0 {
        return Err(Error::Usage("--chunk 0: a chunk holds at least one design (give an integer >= 1)".into()));
    }
    // Every design's case, and the aerodynamic model of the shard's first, are checked before a
    // file is created: a config error must not leave a partial dataset behind.
    let refusal = |error| spec.invalid_design(&designs, |i| engine::design_case(&case, &designs, i).map(drop)).unwrap_or(error);
    let evaluator = engine::Evaluator::new(&spec, case.clone(), &designs).map_err(refusal)?;
    if let Some(first) = designs.shard(shard).next() {
        Wing::build(&engine::design_case(&case, &designs, first)?, spec.aero().into())?;
    }
    let backend = ScreenBackend::open(args.backend)?;
    let identity = RunIdentity::of(&spec, shard)?;
    let mut writer = match DatasetWriter::open_with(lock, &designs, identity, &mode) {
        Err(SweepError::AlreadyComplete { path }) => {
            eprintln!("{}: already complete (see {}); nothing to resume", path.display(), barchain::sweep::manifest::manifest_path(&path).display());
            return Ok(());
        }
        opened => opened?,
    };
    let options = RunOptions { chunk_size: args.chunk, quiet: args.quiet };
    let summary = match sweep::run_sweep(&mut writer, &options, |chunk| backend.evaluate(&evaluator, chunk)) {
        Ok(summary) => summary,
        Err(e @ SweepError::Interrupted { .. }) => return Err(e.into()),
        Err(e) => {
            writer.discard_if_empty()?;
            return Err(e.into());
        }
    };
    let mut manifest = Manifest::new(&spec, backend.name(), backend.adapter())?;
    manifest.timings_s.insert("evaluate".into(), summary.elapsed_s);
    manifest.timings_s.insert("write".into(), summary.write_s);
    for (phase, seconds) in evaluator.times.seconds() {
        manifest.timings_s.insert(phase.into(), seconds);
    }
    let (eigenproblems, core_designs) = evaluator.times.counts();
    let wall = summary.elapsed_s.max(f64::MIN_POSITIVE);
    manifest.throughput.insert("designs_per_s".into(), summary.evaluated as f64 / wall);
    manifest.throughput.insert("screen_eigenproblems_per_s".into(), eigenproblems as f64 / wall);
    manifest.throughput.insert("core_designs".into(), core_designs as f64);
    manifest.timings_s.insert("total".into(), started.elapsed().as_secs_f64());
    let manifest = writer.finish(manifest)?;
    let plot = if args.no_plot { String::new() } else { format!("; plot {}", sweep::write_summary_plot(&out, &spec)?.display()) };
    let counts = &manifest.counts;
    if counts.modes_unconverged > 0 {
        eprintln!(
            "warning: modal convergence: {} of {} designs re-run with twice the modes moved their flutter speed by more than 2 % or changed mode (flag modes_unconverged); retain more modes (analysis.modes)",
            counts.modes_unconverged, counts.modes_checked
        );
    }
    eprintln!(
        "{}: {} designs ({} this run, {} resumed), {} flagged, {} refined, backends {} — {:.2} s{plot}",
        out.display(), manifest.counts.designs, summary.evaluated, summary.already_done,
        manifest.counts.flagged, manifest.counts.refined, manifest.backends.join("+"), started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The screening backend of a sweep.
enum ScreenBackend {
    Cpu,
    #[cfg(feature = "gpu")]
    Gpu(Box<barchain::gpu::GpuScreen>),
}

impl ScreenBackend {
    /// `cpu`; `auto`: a hardware adapter if there is one, else the CPU; `gpu`: any adapter,
    /// software (llvmpipe) included, or an error.
    fn open(choice: BackendArg) -> Result<ScreenBackend, Error> {
        match choice {
            BackendArg::Cpu => Ok(ScreenBackend::Cpu),
            #[cfg(feature = "gpu")]
            BackendArg::Auto | BackendArg::Gpu => {
                let allow_software = choice == BackendArg::Gpu;
                match barchain::gpu::GpuScreen::new(allow_software) {
                    Ok(Some(gpu)) => Ok(ScreenBackend::Gpu(Box::new(gpu))),
                    Ok(None) if choice == BackendArg::Auto => Ok(ScreenBackend::Cpu),
                    Ok(None) => Err(Error::Usage("--backend gpu: no GPU adapter found (install a Vulkan driver, e.g. mesa-vulkan-drivers for llvmpipe)".into())),
                    Err(e) if choice == BackendArg::Auto => {
                        eprintln!("notice: GPU adapter unusable ({e}); screening on the CPU");
                        Ok(ScreenBackend::Cpu)
                    }
                    Err(e) => Err(Error::Output(format!("--backend gpu: {e}"))),
                }
            }
            #[cfg(not(feature = "gpu"))]
            BackendArg::Auto => Ok(ScreenBackend::Cpu),
            #[cfg(not(feature = "gpu"))]
            BackendArg::Gpu => Err(Error::Usage("--backend gpu: this build has no GPU support (feature `gpu`)".into())),
        }
    }

    fn evaluate(&self, evaluator: &barchain::sweep::engine::Evaluator, chunk: &[usize]) -> Result<Vec<barchain::sweep::DesignResult>, barchain::sweep::SweepError> {
        match self {
            ScreenBackend::Cpu => evaluator.evaluate_cpu(chunk),
            #[cfg(feature = "gpu")]
            ScreenBackend::Gpu(gpu) => evaluator.evaluate_gpu(chunk, gpu),
        }
    }

    fn name(&self) -> &'static str {
        match self {
            ScreenBackend::Cpu => "cpu",
            #[cfg(feature = "gpu")]
            ScreenBackend::Gpu(_) => "gpu",
        }
    }

    fn adapter(&self) -> Option<String> {
        match self {
            ScreenBackend::Cpu => None,
            #[cfg(feature = "gpu")]
            ScreenBackend::Gpu(gpu) => Some(gpu.adapter_summary()),
        }
    }
}

