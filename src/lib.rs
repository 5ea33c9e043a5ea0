//! barchain — flutter and divergence analysis of flexible slender wings with Hencky's bar-chain
//! model (rigid segments joined by bending and torsion springs) and strip-theory aerodynamics.
//!
//! Section references (§S2, §F3 …) point into `theory.md` (shipped as `docs/theory.md`).
//! Data flow: [`Case`] → [`structure::BarChain`] → [`Modes`] → [`flutter::ModalModel`] →
//! solvers (p, p-k, lag-state p, divergence) → [`Stability`]; the sweep engine ([`run_spec`])
//! batches the last steps over many designs.
//!
//! # The front door
//!
//! What the command line and the Python package call is re-exported here:
//!
//! | step | items |
//! |---|---|
//! | load a case, override fields | [`Case::load`], [`Case::load_with_overrides`], [`Case::get`], [`Case::set`], [`Case::validate`] |
//! | natural modes and the modal model | [`WingModel::build`] (its `modes.info` are [`ModeInfo`]s), [`StripTheory`] |
//! | analyse | [`analyse`] with a [`Method`] ([`Flow`] the airload it solves), [`divergence_speed`], [`flutter_speeds`] → [`Stability`] |
//! | sweep | [`SweepSpec::load`], [`SweepRun`], [`run_spec`] → [`RunOutcome`] with its [`Manifest`] |
//! | errors | [`Error`] (wraps [`CaseError`], [`FlutterError`], [`SweepError`]) |
//!
//! Runnable programs: `cargo run --release --example goland` (modes, p-k flutter and divergence
//! of Goland's wing with an overridden field) and `--example sweep` (a small sweep).
//!
//! # Example
//!
//! The p-k flutter speed of Goland's wing (theory.md §V row V1: 137.1 m/s with SST p-k), here with a
//! coarse chain and speed grid to keep it quick:
//!
//! ```
//! use barchain::{analyse, Case, Method, StripTheory, WingModel};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
//! let mut case = Case::load(path.as_ref())?;
//! case.set("analysis.segments", 40.0)?;
//! case.validate()?;
//! let wing = WingModel::build(&case, StripTheory::Sst)?;
//! let speeds: Vec<f64> = (1..=40).map(|i| 5.0 * i as f64).collect(); // 5 … 200 m/s
//! let result = analyse(&wing.model, Method::Pk, &speeds)?;
//! let flutter = result.flutter().expect("Goland's wing flutters below 200 m/s");
//! println!("flutter at {:.1} m/s, {:.2} Hz ({})", flutter.speed_m_s, flutter.frequency_hz, flutter.mode);
//! assert!((120.0..150.0).contains(&flutter.speed_m_s));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod aero;
pub mod case;
pub mod eig;
pub mod error;
pub mod flutter;
pub mod gradient;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod report;
pub mod screen;
pub mod section;
pub mod statics;
pub mod structure;
pub mod study;
pub mod sweep;
pub mod wing;

pub use error::{ensure_finite, Error};
pub use wing::WingModel;

/// The crate version printed in every JSON output.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

pub use aero::StripTheory;
pub use case::{Case, CaseError, SpeedRange};
pub use flutter::{analyse, divergence_speed, Crossing, Flow, FlutterError, Method, Stability};
pub use structure::{ModeInfo, Modes};
pub use study::flutter_speeds;
pub use sweep::run::{run_spec, BackendChoice, RunOutcome, SweepRun};
pub use sweep::{Manifest, RunOptions, Shard, SweepError, SweepSpec, WriteMode};
