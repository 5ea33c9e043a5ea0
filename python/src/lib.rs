//! `barchain._barchain`: the native half of the Python package. Every function here calls the
//! library the way the CLI (`src/bin/barchain/`) does, with the GIL released during the computation;
//! bad input is raised as `ValueError` with the CLI's message, a failed analysis as
//! `barchain.AnalysisError`. The Python half (`barchain/`) wraps the JSON-shaped results.

use std::path::PathBuf;

use barchain::aero::StripTheory;
use barchain::case::Case;
use barchain::flutter::{analyse, Flow, Method};
use barchain::gradient::{gradients, Parameter};
use barchain::structure::{BarChain, ModeSolver, Modes};
use barchain::sweep::run::{run_spec, BackendChoice, SweepRun};
use barchain::sweep::{RunOptions, Shard, SweepError, SweepSpec, WriteMode};
use barchain::{study, Error, WingModel};
use numpy::IntoPyArray;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(_barchain, AnalysisError, PyRuntimeError, "An analysis that failed (the CLI's exit code 1).");

/// Bad input (the CLI's exit code 2) as `ValueError`, anything else as `AnalysisError`, with the CLI's message.
fn py_err(e: Error) -> PyErr {
    raised(e.is_bad_input(), e.to_string())
}

/// [`py_err`] for a sweep's error.
fn py_sweep_err(e: SweepError) -> PyErr {
    raised(e.is_bad_input(), e.to_string())
}

fn raised(bad_input: bool, message: String) -> PyErr {
    if bad_input {
        PyValueError::new_err(message)
    } else {
        AnalysisError::new_err(message)
    }
}

/// `value` without its `null`s (unset optional case fields): TOML has no null.
fn without_nulls(value: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match value {
        Value::Object(map) => Value::Object(map.into_iter().filter(|(_, v)| !v.is_null()).map(|(k, v)| (k, without_nulls(v))).collect()),
        Value::Array(items) => Value::Array(items.into_iter().map(without_nulls).collect()),
        other => other,
    }
}

fn to_py(py: Python<'_>, value: &serde_json::Value) -> PyResult<PyObject> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(py.import_bound("json")?.call_method1("loads", (text,))?.unbind())
}

/// A validated wing case (the TOML case file of the CLI).
#[pyclass(name = "Case", module = "barchain", frozen)]
#[derive(Clone)]
struct Case_ {
    case: Case,
}

#[pymethods]
impl Case_ {
    /// Reads and validates a case file (TOML).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Case::load(&path).map(|case| Case_ { case }).map_err(|e| py_err(e.into()))
    }

    /// A case from a dict shaped like the TOML file (`{"name": …, "wing": {…}, …}`).
    #[staticmethod]
    fn from_dict(py: Python<'_>, data: &Bound<'_, PyDict>) -> PyResult<Self> {
        let text: String = py.import_bound("json")?.call_method1("dumps", (data,))?.extract()?;
        let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| PyValueError::new_err(format!("case dict: {e}")))?;
        let value: toml::Value = serde_json::from_value(without_nulls(json)).map_err(|e| PyValueError::new_err(format!("case dict: {e}")))?;
        let toml_text = toml::to_string(&value).map_err(|e| PyValueError::new_err(format!("case dict: {e}")))?;
        Case::parse(&toml_text, &PathBuf::from("<dict>")).map(|case| Case_ { case }).map_err(|e| py_err(e.into()))
    }

    /// A copy with numeric fields set (`{"structure.GJ": 9e5}`, the `--set` addressing), validated.
    fn with_values(&self, values: std::collections::BTreeMap<String, f64>) -> PyResult<Self> {
        let mut case = self.case.clone();
        for (field, value) in &values {
            case.set(field, *value).map_err(|e| py_err(e.into()))?;
        }
        case.validate().map_err(|e| match e {
            barchain::case::CaseError::Invalid { field, value, allowed, .. } => {
                let file = PathBuf::from("Case.with_values");
                py_err(barchain::case::CaseError::Invalid { file, field, value, allowed, line: None }.into())
            }
            other => py_err(other.into()),
        })?;
        Ok(Case_ { case })
    }

    /// The value of a numeric field (`"structure.EI"`).
    fn get(&self, field: &str) -> PyResult<f64> {
        self.case.get(field).map_err(|e| py_err(e.into()))
    }

    /// Every numeric field path of this case, in file order.
    fn fields(&self) -> Vec<String> {
        self.case.field_paths()
    }

    /// The case as a dict shaped like the TOML file (unset optional fields left out).
    fn to_dict(&self, py: Python<'_>) -> PyResult<PyObject> {
        to_py(py, &without_nulls(serde_json::to_value(&self.case).map_err(|e| PyRuntimeError::new_err(e.to_string()))?))
    }

    /// The case's name.
    #[getter]
    fn name(&self) -> String {
        self.case.name.clone()
    }

    fn __repr__(&self) -> String {
        format!("barchain.Case({:?}, segments={}, modes={})", self.case.name, self.case.analysis.segments, self.case.analysis.modes)
    }
}

/// `barchain modes --json` as a dict.
#[pyfunction]
#[pyo3(signature = (case, dense=false))]
fn modes(py: Python<'_>, case: &Case_, dense: bool) -> PyResult<PyObject> {
    let case = &case.case;
    let info = py
        .allow_threads(|| {
            let chain = BarChain::from_case(case, case.analysis.segments);
            let modes = Modes::compute(&chain, case.analysis.modes, if dense { ModeSolver::Dense } else { ModeSolver::Banded })?;
            study::check_finite_modes(&modes.info)?;
            Ok::<_, Error>(modes.info)
        })
        .map_err(py_err)?;
    let report = barchain::report::ModesReport { case: &case.name, segments: case.analysis.segments, modes: &info, version: barchain::VERSION };
    to_py(py, &serde_json::to_value(&report).map_err(|e| PyRuntimeError::new_err(e.to_string()))?)
}

fn theory_named(aero: &str) -> Result<StripTheory, Error> {
    match aero {
        "sst" => Ok(StripTheory::Sst),
        "tst" => Ok(StripTheory::Tst),
        "mst" => Ok(StripTheory::Mst),
        _ => Err(Error::Invalid(format!("aero = {aero:?}: use \"sst\", \"tst\" or \"mst\""))),
    }
}

fn flow_named(flow: &str) -> Result<Flow, Error> {
    match flow {
        "unsteady" => Ok(Flow::Unsteady),
        "squ" => Ok(Flow::Squ),
        _ => Err(Error::Invalid(format!("flow = {flow:?}: use \"unsteady\" or \"squ\""))),
    }
}

fn method_named(method: &str) -> Result<Method, Error> {
    match method {
        "pk" => Ok(Method::Pk),
        "p" => Ok(Method::SquP),
        "ss" => Ok(Method::LagStateP),
        _ => Err(Error::Invalid(format!("method = {method:?}: use \"pk\", \"p\" or \"ss\""))),
    }
}

/// The speeds a user gave: `"FROM:TO:STEP"` or an increasing sequence of positive speeds.
#[derive(FromPyObject)]
enum Speeds {
    Range(String),
    List(Vec<f64>),
}

fn speeds_of(speeds: Option<Speeds>, case: &Case, wing: &WingModel) -> Result<Vec<f64>, Error> {
    match speeds {
        Some(Speeds::List(list)) => {
            if let Some(i) = (0..list.len()).find(|&i| !(list[i].is_finite() && list[i] > 0.0) || (i > 0 && list[i] <= list[i - 1])) {
                return Err(Error::Invalid(format!("speeds[{i}] = {}: give finite, positive, strictly increasing speeds in m/s", list[i])));
            }
            if list.is_empty() {
                return Err(Error::Invalid("speeds = []: give at least one speed in m/s".into()));
            }
            barchain::case::validate_work(list.len(), case.analysis.modes).map_err(Error::Invalid)?;
            Ok(list)
        }
        Some(Speeds::Range(text)) => study::flutter_speeds(Some(text.parse().map_err(|e| Error::Invalid(format!("speeds {e}")))?), case, &wing.model),
        None => study::flutter_speeds(None, case, &wing.model),
    }
}

/// `barchain flutter --json` as a dict, and the root locus as numpy arrays
/// `(speed_m_s, mode, real, imag, damping_ratio, frequency_hz)`.
#[pyfunction]
#[pyo3(signature = (case, aero="sst", flow="unsteady", method=None, speeds=None, gradient=None))]
fn flutter(
    py: Python<'_>,
    case: &Case_,
    aero: &str,
    flow: &str,
    method: Option<&str>,
    speeds: Option<Speeds>,
    gradient: Option<Vec<String>>,
) -> PyResult<(PyObject, PyObject)> {
    let case = &case.case;
    let (report, locus) = py
        .allow_threads(|| {
            let theory = theory_named(aero)?;
            let flow = flow_named(flow)?;
            let method = study::method_for(method.map(method_named).transpose()?, flow)?;
            let parameters = gradient.as_deref().map(|names| Parameter::parse_names(names, case)).transpose()?;
            let wing = WingModel::build(case, theory)?;
            let speeds = speeds_of(speeds, case, &wing)?;
            let result = analyse(&wing.model, method, &speeds)?;
            study::check_finite_result(&wing.modes.info, &result)?;
            let gradient = parameters.map(|p| gradients(&wing, theory, method, &result, &p)).transpose()?;
            let names = [aero.to_string(), format!("{flow:?}").to_lowercase(), format!("{method:?}").to_lowercase()];
            let report = study::flutter_report_json(case, &names, &wing.modes.info, &result, &wing.scaling.source, gradient.as_ref())?;
            Ok::<_, Error>((report, result.locus))
        })
        .map_err(py_err)?;
    let column = |f: fn(&barchain::flutter::LocusPoint) -> f64| locus.iter().map(f).collect::<Vec<f64>>().into_pyarray_bound(py).unbind();
    let arrays = PyDict::new_bound(py);
    arrays.set_item("speed_m_s", column(|p| p.speed_m_s))?;
    arrays.set_item("mode", locus.iter().map(|p| p.mode.clone()).collect::<Vec<String>>())?;
    arrays.set_item("real", column(|p| p.real))?;
    arrays.set_item("imag", column(|p| p.imag))?;
    arrays.set_item("damping_ratio", column(|p| p.damping_ratio))?;
    arrays.set_item("frequency_hz", column(|p| p.frequency_hz))?;
    Ok((to_py(py, &report)?, arrays.into_any().unbind()))
}

/// Runs the sweep `spec` into the dataset `out` (as `barchain sweep`); calls `progress(done,
/// total)` after each chunk (a Python exception there, e.g. KeyboardInterrupt, stops the run
/// with the chunks written kept). Returns the manifest as a dict, `None` when `resume` found
/// the dataset already complete. `plot` draws the summary plot as the CLI does.
#[pyfunction]
#[pyo3(signature = (spec, out, backend="auto", chunk=256, resume=false, force=false, progress=None, plot=false))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    spec: PathBuf,
    out: PathBuf,
    backend: &str,
    chunk: usize,
    resume: bool,
    force: bool,
    progress: Option<PyObject>,
    plot: bool,
) -> PyResult<Option<PyObject>> {
    let choice = match backend {
        "auto" => BackendChoice::Auto,
        "gpu" => BackendChoice::Gpu,
        "cpu" => BackendChoice::Cpu,
        _ => return Err(PyValueError::new_err(format!("backend = {backend:?}: use \"auto\", \"gpu\" or \"cpu\""))),
    };
    // The Python exception that stopped the run, raised again as itself.
    let stopped: std::sync::Mutex<Option<PyErr>> = std::sync::Mutex::new(None);
    let outcome = py
        .allow_threads(|| {
            let parsed = SweepSpec::load(&spec)?;
            let mode = WriteMode { resume, force, inputs: vec![spec.clone(), parsed.case_path().to_path_buf()] };
            let run = SweepRun { spec: spec.clone(), out: out.clone(), shard: Shard::WHOLE, mode, options: RunOptions { chunk_size: chunk, quiet: true } };
            let on_chunk = |done: usize, total: usize| {
                Python::with_gil(|py| {
                    py.check_signals()?;
                    match &progress {
                        Some(callback) => callback.call1(py, (done, total)).map(drop),
                        None => Ok(()),
                    }
                })
                .map_err(|e: PyErr| {
                    let message = format!("stopped by Python: {e}");
                    *stopped.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                    SweepError::Evaluator { message }
                })
            };
            let outcome = run_spec(&run, &parsed, choice, |_| (), on_chunk)?;
            if plot && outcome.manifest.is_some() {
                barchain::report::sweep::write_summary_plot(&out, &parsed)?;
            }
            Ok::<_, SweepError>(outcome)
        })
        .map_err(|e| stopped.lock().unwrap_or_else(|p| p.into_inner()).take().unwrap_or_else(|| py_sweep_err(e)))?;
    outcome
        .manifest
        .map(|m| to_py(py, &serde_json::to_value(&m).map_err(|e| PyRuntimeError::new_err(e.to_string()))?))
        .transpose()
}

#[pymodule]
fn _barchain(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Case_>()?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(flutter, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add("AnalysisError", m.py().get_type_bound::<AnalysisError>())?;
    m.add("VERSION", barchain::VERSION)?;
    Ok(())
}
