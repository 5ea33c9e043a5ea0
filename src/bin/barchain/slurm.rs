//! `barchain sweep SPEC --slurm N [--slurm-opt KEY=VALUE]... [--submit]`: checks the request,
//! writes the batch scripts of `barchain::sweep::slurm` and submits them.

use crate::args::name;
use crate::error::{output_error, CliError};
use crate::sweep::SweepArgs;
use barchain::sweep::slurm::{self, SlurmOptions, SlurmPlan};
use std::path::{absolute, Path};

/// `sweep --slurm N`: writes the array and merge scripts (barchain::sweep::slurm) and, with
/// `--submit`, submits them.
pub fn run(args: &SweepArgs, tasks: usize, out: &Path, designs: usize) -> Result<(), CliError> {
    if tasks == 0 || tasks > designs {
        return Err(CliError::Usage(format!("--slurm {tasks}: the number of array tasks must lie in 1..={designs} (the sweep's designs)")));
    }
    if out.exists() {
        return Err(CliError::Usage(format!("--out {}: exists already; the merge job would replace it: choose another --out or move it away", out.display())));
    }
    let abs = |path: &Path| absolute(path).map_err(|e| output_error(path)(e.to_string()));
    let backend = name(args.backend);
    let plan = SlurmPlan {
        barchain: std::env::current_exe().map_err(|e| barchain::Error::Output(format!("cannot locate the barchain binary: {e}")))?,
        spec: abs(&args.spec)?,
        out: abs(out)?,
        tasks,
        sweep_args: vec!["--backend".into(), backend, "--chunk".into(), args.chunk.to_string()],
        options: SlurmOptions::parse(&args.slurm_opts)?,
    };
    let scripts = plan.write()?;
    if args.submit {
        let jobs = slurm::submit(&scripts)?;
        println!("submitted array job {} ({tasks} tasks) and merge job {} (afterok:{}) into {}; logs in {}",
            jobs.array, jobs.merge, jobs.array, plan.out.display(), scripts.logs.display());
    } else {
        println!("wrote {} and {}; submit with\n  jobid=$(sbatch --parsable {})\n  sbatch --dependency=afterok:$jobid {}",
            scripts.array.display(), scripts.merge.display(), scripts.array.display(), scripts.merge.display());
    }
    Ok(())
}
