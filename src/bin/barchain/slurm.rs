//! `barchain sweep SPEC --slurm N [--slurm-opt KEY=VALUE]... [--submit]`: checks the request,
//! writes the batch scripts of `barchain::sweep::slurm` and submits them. A child module of the
//! CLI, so it reads the sweep's own arguments.

use super::sweep::SweepArgs;
use barchain::sweep::slurm::{self, SlurmOptions, SlurmPlan};
use barchain::Error;
use std::path::{absolute, Path};

/// `sweep --slurm N`: writes the array and merge scripts (barchain::sweep::slurm) and, with
/// `--submit`, submits them.
pub(super) fn slurm_command(args: &SweepArgs, tasks: usize, out: &Path, designs: usize) -> Result<(), Error> {
    if tasks == 0 || tasks > designs {
        return Err(Error::Usage(format!("--slurm {tasks}: the number of array tasks must lie in 1..={designs} (the sweep's designs)")));
    }
    if out.exists() {
        return Err(Error::Usage(format!("--out {}: exists already; the merge job would replace it: choose another --out or move it away", out.display())));
    }
    let abs = |path: &Path| absolute(path).map_err(|e| Error::Output(format!("{}: {e}", path.display())));
    let backend = format!("{:?}", args.backend).to_lowercase();
    let plan = SlurmPlan {
        barchain: std::env::current_exe().map_err(|e| Error::Output(format!("cannot locate the barchain binary: {e}")))?,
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
