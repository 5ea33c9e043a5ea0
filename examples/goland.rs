//! Goland's wing through the library: load the shipped case, override a field the way `--set`
//! does (torsional stiffness GJ × 1.1), print the natural modes, then the p-k flutter point and
//! the divergence speed, each with its units.
//!
//! `cargo run --release --example goland`

use barchain::{analyse, flutter_speeds, Case, Method, StripTheory, WingModel};

fn main() -> Result<(), barchain::Error> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
    let mut case = Case::load(path.as_ref())?;
    // The case's own field addressing (`barchain flutter --set structure.GJ=…`, sweep axes).
    let gj = case.get("structure.GJ")?;
    case.set("structure.GJ", 1.1 * gj)?;
    case.validate()?;
    println!("{}: structure.GJ {gj:.0} → {:.0} N·m², {} segments", case.name, case.get("structure.GJ")?, case.analysis.segments);

    let wing = WingModel::build(&case, StripTheory::Sst)?;
    println!("\nnatural modes (no air):");
    println!("{:>5}  {:<5}  {:>14}  {:>16}", "mode", "label", "frequency [Hz]", "bending fraction");
    for mode in &wing.modes.info {
        println!("{:>5}  {:<5}  {:>14.3}  {:>16.3}", mode.index, mode.label, mode.frequency_hz, mode.bending_fraction);
    }

    // The CLI's default grid: 1 m/s steps up to twice the divergence speed.
    let speeds = flutter_speeds(None, &case, &wing.model)?;
    let result = analyse(&wing.model, Method::Pk, &speeds)?;
    println!("\nSST strip theory, unsteady flow, p-k method, {} speeds {}–{} m/s:", speeds.len(), speeds[0], speeds[speeds.len() - 1]);
    match result.flutter() {
        Some(f) => println!(
            "flutter     {:8.2} m/s  {:6.2} Hz  k = {:.3}  ({} mode)",
            f.speed_m_s, f.frequency_hz, f.reduced_frequency, f.mode
        ),
        None => println!("flutter     none in the speed range"),
    }
    match result.divergence_m_s {
        Some(u) => println!("divergence  {u:8.2} m/s"),
        None => println!("divergence  none"),
    }
    for warning in &result.warnings {
        println!("warning: {warning}");
    }
    Ok(())
}
