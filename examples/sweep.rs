//! A small sweep through the library: a 5-design grid over Goland's torsional stiffness (a spec
//! written to a temporary folder, naming the shipped `cases/goland.toml`), screened on the CPU,
//! written as a CSV dataset with its manifest; prints the manifest's counts.
//!
//! `cargo run --release --example sweep`

use barchain::sweep::manifest::manifest_path;
use barchain::{run_spec, BackendChoice, RunOptions, Shard, SweepRun, SweepSpec, WriteMode};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = tempfile::tempdir()?;
    let case = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
    let spec_file = dir.path().join("goland_gj.toml");
    std::fs::write(
        &spec_file,
        format!(
            r#"case = {case:?}
aero = "sst"
flow = "unsteady"
speeds = {{ from = 5.0, to = 300.0, step = 5.0 }}
sampling = "grid"

[[axis]]
param = "structure.GJ"
scale = true
from = 0.8
to = 1.2
count = 5
"#
        ),
    )?;
    let spec = SweepSpec::load(&spec_file)?;
    let out = dir.path().join("goland_gj.csv");
    let run = SweepRun {
        spec: spec_file.clone(),
        out: out.clone(),
        shard: Shard::WHOLE,
        // Never write over the inputs, even with `force`.
        mode: WriteMode { inputs: vec![spec_file, spec.case_path().to_path_buf()], ..WriteMode::default() },
        options: RunOptions { chunk_size: 2, quiet: true },
    };
    let started = |s: &barchain::sweep::run::RunStart| println!("{} designs on the {} screen", s.designs, s.backend);
    let outcome = run_spec(&run, &spec, BackendChoice::Cpu, started, |done, total| {
        println!("  {done}/{total} designs");
        Ok(())
    })?;
    let manifest = outcome.manifest.expect("a fresh output folder is never already complete");
    let c = &manifest.counts;
    println!("{} written, manifest {}", out.display(), manifest_path(&out).display());
    println!(
        "designs {} of {}, flagged {}, refined {}, modes checked {} ({} unconverged), evaluate {:.2} s",
        c.designs, c.designs_total, c.flagged, c.refined, c.modes_checked, c.modes_unconverged, manifest.timings_s["evaluate"]
    );
    print!("{}", std::fs::read_to_string(&out)?.lines().take(3).map(|l| format!("{l}\n")).collect::<String>());
    Ok(())
}
