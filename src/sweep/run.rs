//! A whole local sweep run, as `barchain sweep` and the Python package's `barchain.sweep` do it:
//! lock and check the output, validate the spec, the case and every design before a file is
//! created, evaluate the shard's pending designs chunk by chunk on the chosen screening backend,
//! and publish the dataset with its manifest.

use std::path::PathBuf;
use std::time::Instant;

use crate::case::Case;
use crate::sweep::{dataset, engine, run_sweep, DatasetWriter, DesignResult, Designs, Manifest, RunIdentity, RunOptions, Shard, SweepError, SweepSpec, WriteMode};
use crate::{Error, Wing};

/// The screening backend asked for: `auto` (a hardware GPU if present, else the CPU), `gpu` (any
/// adapter, software included), `cpu`.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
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

/// Runs a sweep, screening on the backend `choice` opens ([`ScreenBackend::open`], after every
/// input check); `on_chunk(done, total)` is called after each chunk is evaluated
/// and may stop the run by returning an error (chunks already written stay written).
pub fn run_spec(
    run: &SweepRun,
    spec: &SweepSpec,
    choice: BackendChoice,
    mut on_chunk: impl FnMut(usize, usize) -> Result<(), SweepError>,
) -> Result<RunOutcome, Error> {
    let started = Instant::now();
    let out = &run.out;
    if run.options.chunk_size == 0 {
        return Err(Error::Usage("--chunk 0: a chunk holds at least one design (give an integer >= 1)".into()));
    }
    let case = Case::load(spec.case_path())?;
    crate::gradient::Parameter::parse_names(spec.gradients(), &case)?;
    dataset::check_output_location(out, &run.mode.inputs)?;
    let lock = dataset::OutputLock::acquire(out)?;
    let base = spec.validate_fields(|field| case.get(field).map_err(|e| e.to_string()))?;
    let designs = Designs::new(spec, &base)?;
    // Every design's case, and the aerodynamic model of the shard's first, are checked before a
    // file is created: a config error must not leave a partial dataset behind.
    let refusal = |error| spec.invalid_design(&designs, |i| engine::design_case(&case, &designs, i).map(drop)).unwrap_or(error);
    let evaluator = engine::Evaluator::new(spec, case.clone(), &designs).map_err(refusal)?;
    if let Some(first) = designs.shard(run.shard).next() {
        Wing::build(&engine::design_case(&case, &designs, first)?, spec.aero().into())?;
    }
    let backend = ScreenBackend::open(choice)?;
    let identity = RunIdentity::of(spec, run.shard)?;
    let mut writer = match DatasetWriter::open_with(lock, &designs, identity, &run.mode) {
        Err(SweepError::AlreadyComplete { .. }) => return Ok(RunOutcome { manifest: None, evaluated: 0, already_done: designs.len() }),
        opened => opened?,
    };
    let total = run.shard.len_of(designs.len());
    let mut done = writer.completed_designs().len();
    let evaluate = |chunk: &[usize]| {
        let rows = backend.evaluate(&evaluator, chunk)?;
        done += chunk.len();
        on_chunk(done, total)?;
        Ok(rows)
    };
    let summary = match run_sweep(&mut writer, &run.options, evaluate) {
        Ok(summary) => summary,
        Err(e @ SweepError::Interrupted { .. }) => return Err(e.into()),
        Err(e) => {
            writer.discard_if_empty()?;
            return Err(e.into());
        }
    };
    let mut manifest = Manifest::new(spec, backend.name(), backend.adapter())?;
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

/// The screening backend of a sweep.
pub enum ScreenBackend {
    /// The f64 CPU screen.
    Cpu,
    /// The f32 wgpu screen.
    #[cfg(feature = "gpu")]
    Gpu(Box<crate::gpu::GpuScreen>),
}

impl ScreenBackend {
    /// `cpu`; `auto`: a hardware adapter if there is one, else the CPU; `gpu`: any adapter,
    /// software (llvmpipe) included, or an error.
    pub fn open(choice: BackendChoice) -> Result<ScreenBackend, Error> {
        match choice {
            BackendChoice::Cpu => Ok(ScreenBackend::Cpu),
            #[cfg(feature = "gpu")]
            BackendChoice::Auto | BackendChoice::Gpu => {
                let allow_software = choice == BackendChoice::Gpu;
                match crate::gpu::GpuScreen::new(allow_software) {
                    Ok(Some(gpu)) => Ok(ScreenBackend::Gpu(Box::new(gpu))),
                    Ok(None) if choice == BackendChoice::Auto => Ok(ScreenBackend::Cpu),
                    Ok(None) => Err(Error::Usage("--backend gpu: no GPU adapter found (install a Vulkan driver, e.g. mesa-vulkan-drivers for llvmpipe)".into())),
                    Err(e) if choice == BackendChoice::Auto => {
                        eprintln!("notice: GPU adapter unusable ({e}); screening on the CPU");
                        Ok(ScreenBackend::Cpu)
                    }
                    Err(e) => Err(Error::Output(format!("--backend gpu: {e}"))),
                }
            }
            #[cfg(not(feature = "gpu"))]
            BackendChoice::Auto => Ok(ScreenBackend::Cpu),
            #[cfg(not(feature = "gpu"))]
            BackendChoice::Gpu => Err(Error::Usage("--backend gpu: this build has no GPU support (feature `gpu`)".into())),
        }
    }

    /// Screens and refines one chunk of designs.
    pub fn evaluate(&self, evaluator: &engine::Evaluator, chunk: &[usize]) -> Result<Vec<DesignResult>, SweepError> {
        match self {
            ScreenBackend::Cpu => evaluator.evaluate_cpu(chunk),
            #[cfg(feature = "gpu")]
            ScreenBackend::Gpu(gpu) => evaluator.evaluate_gpu(chunk, gpu),
        }
    }

    /// `cpu` or `gpu`, as in the manifest.
    pub fn name(&self) -> &'static str {
        match self {
            ScreenBackend::Cpu => "cpu",
            #[cfg(feature = "gpu")]
            ScreenBackend::Gpu(_) => "gpu",
        }
    }

    /// The adapter's summary (GPU only).
    pub fn adapter(&self) -> Option<String> {
        match self {
            ScreenBackend::Cpu => None,
            #[cfg(feature = "gpu")]
            ScreenBackend::Gpu(gpu) => Some(gpu.adapter_summary()),
        }
    }
}
