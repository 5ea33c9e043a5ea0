//! A whole local sweep run, as `barchain sweep` and the Python package's `barchain.sweep` do it:
//! lock and check the output, validate the spec, the case and every design before a file is
//! created, evaluate the shard's pending designs chunk by chunk on the chosen screening backend,
//! and publish the dataset with its manifest.

use std::path::PathBuf;
use std::time::Instant;

use crate::case::Case;
use crate::screen::{CpuScreener, Screener};
use crate::sweep::{dataset, engine, run_sweep, DatasetWriter, Designs, Manifest, RunIdentity, RunOptions, Shard, SweepError, SweepSpec, WriteMode};
use crate::{Error, WingModel};

/// The screening backend asked for: `auto` (a hardware GPU if present, else the CPU), `gpu` (any
/// adapter, software included), `cpu`.
#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum BackendChoice {
    /// A hardware adapter if there is one (and the build has the `gpu` feature), else the CPU.
    Auto,
    /// Any adapter, software (llvmpipe) included, or an error.
    Gpu,
    /// The f64 CPU screen.
    Cpu,
}

/// What one sweep run is asked to do.
#[derive(Clone, Debug)]
pub struct SweepRun {
    /// The sweep spec file.
    pub spec: PathBuf,
    /// The dataset to write (its manifest, lock and sidecars go beside it).
    pub out: PathBuf,
    /// Designs `i % N == I` only.
    pub shard: Shard,
    /// Continue an interrupted run; replace existing outputs.
    pub mode: WriteMode,
    /// Designs per chunk (≥ 1) and whether to hide the progress bar.
    pub options: RunOptions,
}

/// What a finished run did: its manifest and the designs evaluated by this call.
#[derive(Debug)]
pub struct RunOutcome {
    /// The published manifest, `None` when `--resume` found the dataset already complete.
    pub manifest: Option<Manifest>,
    /// Designs evaluated by this call.
    pub evaluated: usize,
    /// Designs found already written by an interrupted earlier run.
    pub already_done: usize,
}

/// What a run is about to do, once every input is checked and the backend is open.
#[derive(Debug)]
pub struct RunStart<'a> {
    /// `cpu` or `gpu`, as in the manifest.
    pub backend: &'a str,
    /// The GPU adapter's summary (GPU only).
    pub adapter: Option<String>,
    /// Designs of the whole sweep.
    pub designs: usize,
    /// Designs of this run's shard.
    pub shard_designs: usize,
    /// Of those, designs already written by an interrupted earlier run.
    pub already_done: usize,
}

/// Runs a sweep, screening on the backend `choice` opens (`open_screener`, after every
/// input check); `on_start` is told what the run will do before the first chunk, and
/// `on_chunk(done, total)` is called after each chunk is evaluated and may stop the run by
/// returning an error (chunks already written stay written).
///
/// ```
/// use barchain::{run_spec, BackendChoice, RunOptions, Shard, SweepRun, SweepSpec, WriteMode};
/// let dir = tempfile::tempdir()?;
/// let case = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
/// let spec_file = dir.path().join("spec.toml");
/// let axis = "[[axis]]\nparam = \"structure.GJ\"\nscale = true\nfrom = 0.9\nto = 1.1\ncount = 2\n";
/// let text = format!("case = {case:?}\naero = \"sst\"\nflow = \"unsteady\"\nspeeds = {{ from = 10.0, to = 300.0, step = 10.0 }}\nsampling = \"grid\"\ncheck_modes = 0\n{axis}");
/// std::fs::write(&spec_file, text)?;
/// let spec = SweepSpec::load(&spec_file)?;
/// let run = SweepRun {
///     spec: spec_file.clone(),
///     out: dir.path().join("out.csv"),
///     shard: Shard::WHOLE,
///     mode: WriteMode { inputs: vec![spec_file], ..WriteMode::default() },
///     options: RunOptions { chunk_size: 1, quiet: true },
/// };
/// let outcome = run_spec(&run, &spec, BackendChoice::Cpu, |_| {}, |_, _| Ok(()))?;
/// assert_eq!(outcome.evaluated, 2);
/// assert_eq!(outcome.manifest.unwrap().counts.designs, 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn run_spec(
    run: &SweepRun,
    spec: &SweepSpec,
    choice: BackendChoice,
    on_start: impl FnOnce(&RunStart),
    mut on_chunk: impl FnMut(usize, usize) -> Result<(), SweepError>,
) -> Result<RunOutcome, SweepError> {
    let started = Instant::now();
    let out = &run.out;
    if run.options.chunk_size == 0 {
        return Err(Error::Invalid("--chunk 0: a chunk holds at least one design (give an integer >= 1)".into()).into());
    }
    let case = Case::load(spec.case_path()).map_err(Error::from)?;
    crate::gradient::Parameter::parse_names(spec.gradients(), &case)?;
    dataset::check_output_location(out, &run.mode.inputs)?;
    let lock = dataset::OutputLock::acquire(out)?;
    let base = spec.validate_fields(|field| case.get(field).map_err(|e| e.to_string()))?;
    let designs = Designs::new(spec, &base)?;
    let warnings = spec.unscaled_axis_warnings(&base);
    for warning in &warnings {
        eprintln!("warning: {warning}");
    }
    // Every design's case, and the aerodynamic model of the shard's first, are checked before a
    // file is created: a config error must not leave a partial dataset behind.
    let refusal = |error| designs.invalid_design(spec, |i| engine::design_case(&case, &designs, i).map(drop)).unwrap_or(error);
    let evaluator = engine::Evaluator::new(spec, case.clone(), &designs).map_err(refusal)?;
    if let Some(first) = designs.shard(run.shard).next() {
        WingModel::build(&engine::design_case(&case, &designs, first)?, spec.aero())?;
    }
    let screener = open_screener(choice)?;
    let identity = RunIdentity::of(spec, run.shard)?;
    let mut writer = match DatasetWriter::open_with(lock, &designs, identity, &run.mode) {
        Err(SweepError::AlreadyComplete { .. }) => return Ok(RunOutcome { manifest: None, evaluated: 0, already_done: designs.len() }),
        opened => opened?,
    };
    let total = run.shard.len_of(designs.len());
    let mut done = writer.completed_designs().len();
    on_start(&RunStart { backend: screener.backend().as_str(), adapter: screener.adapter(), designs: designs.len(), shard_designs: total, already_done: done });
    let evaluate = |chunk: &[usize]| {
        let rows = evaluator.evaluate(chunk, screener.as_ref())?;
        done += chunk.len();
        on_chunk(done, total)?;
        Ok(rows)
    };
    let summary = match run_sweep(&mut writer, &run.options, evaluate) {
        Ok(summary) => summary,
        Err(e @ SweepError::Interrupted { .. }) => return Err(e),
        Err(e) => {
            writer.discard_if_empty()?;
            return Err(e);
        }
    };
    let mut manifest = Manifest::new(spec, screener.backend().as_str(), screener.adapter())?;
    manifest.warnings = warnings;
    let fields = spec.axes().iter().flat_map(|axis| &axis.fields);
    manifest.base_values = fields.filter_map(|f| base.get(f).map(|v| (f.clone(), v))).collect();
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
    Ok(RunOutcome { manifest: Some(manifest), evaluated: summary.evaluated, already_done: summary.already_done })
}

/// The screen `choice` asks for: `cpu`; `auto`: a hardware adapter if there is one, else the
/// CPU; `gpu`: any adapter, software (llvmpipe) included, or an error.
pub(crate) fn open_screener(choice: BackendChoice) -> Result<Box<dyn Screener>, Error> {
    match choice {
        BackendChoice::Cpu => Ok(Box::new(CpuScreener)),
        #[cfg(feature = "gpu")]
        BackendChoice::Auto | BackendChoice::Gpu => {
            let allow_software = choice == BackendChoice::Gpu;
            match crate::gpu::GpuScreen::new(allow_software) {
                Ok(Some(gpu)) => Ok(Box::new(gpu)),
                Ok(None) if choice == BackendChoice::Auto => Ok(Box::new(CpuScreener)),
                Ok(None) => Err(Error::Invalid("--backend gpu: no GPU adapter found (install a Vulkan driver, e.g. mesa-vulkan-drivers for llvmpipe)".into())),
                Err(e) if choice == BackendChoice::Auto => {
                    eprintln!("notice: GPU adapter unusable ({e}); screening on the CPU");
                    Ok(Box::new(CpuScreener))
                }
                Err(e) => Err(Error::Output(format!("--backend gpu: {e}"))),
            }
        }
        #[cfg(not(feature = "gpu"))]
        BackendChoice::Auto => Ok(Box::new(CpuScreener)),
        #[cfg(not(feature = "gpu"))]
        BackendChoice::Gpu => Err(Error::Invalid("--backend gpu: this build has no GPU support (feature `gpu`)".into())),
    }
}
