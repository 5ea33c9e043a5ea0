//! A real SLURM cluster on this machine: munged, slurmctld and slurmd started from a generated
//! slurm.conf (one node, 2 CPUs) in a temporary folder, a sweep of 400 Goland designs submitted
//! with `barchain sweep --slurm 4 --submit`, one task told its time limit is near (it requeues
//! itself and resumes), one task cancelled mid-run (the merge job then never starts), the sweep
//! submitted again (finished tasks succeed at once, the cancelled one resumes), and the merged
//! dataset compared row by row with an unsharded run.
//!
//! Skipped with a notice when the SLURM or munge programs are absent, unless
//! `BARCHAIN_REQUIRE_SLURM=1` (CI), where their absence fails the test. Every daemon started is
//! stopped by pid at the end, also when the test fails; every wait is bounded.

use std::fs::File;
use std::io::Read;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const PROGRAMS: [&str; 7] = ["munged", "slurmctld", "slurmd", "sbatch", "scontrol", "squeue", "scancel"];
/// The longest any one wait may take.
const WAIT: Duration = Duration::from_secs(120);
const BARCHAIN: &str = env!("CARGO_BIN_EXE_barchain");

/// `name` on PATH or in the sbin folders (daemons live there, often off a user's PATH).
fn program(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let sbin = ["/usr/sbin", "/sbin", "/usr/local/sbin"].map(PathBuf::from);
    std::env::split_paths(&path).chain(sbin).map(|dir| dir.join(name)).find(|p| p.is_file())
}

/// The daemons and jobs this test started; dropping it cancels the jobs and stops the daemons.
struct Cluster {
    dir: tempfile::TempDir,
    conf: PathBuf,
    node: String,
    /// The processes started, stopped in reverse order.
    daemons: Vec<(&'static str, Child)>,
    jobs: Vec<String>,
}

impl Cluster {
    fn start() -> Cluster {
        let dir = tempfile::tempdir().expect("temporary folder");
        let root = dir.path().to_path_buf();
        // munged wants its socket folder traversable by all.
        set_mode(&root, 0o755);
        for sub in ["munge", "state", "spool", "log"] {
            std::fs::create_dir(root.join(sub)).expect("create folder");
            set_mode(&root.join(sub), 0o755);
        }
        let node = run(Command::new("hostname").arg("-s")).trim().to_string();
        let mut cluster = Cluster { conf: root.join("slurm.conf"), dir, node, daemons: Vec::new(), jobs: Vec::new() };
        let key = root.join("munge/munge.key");
        let mut bytes = vec![0u8; 1024];
        File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut bytes)).expect("read /dev/urandom");
        std::fs::write(&key, &bytes).expect("write munge key");
        set_mode(&key, 0o600);
        let socket = root.join("munge/munge.socket");
        let mut munged = Command::new(program("munged").expect("munged"));
        munged.arg("--foreground").arg(format!("--socket={}", socket.display())).arg(format!("--key-file={}", key.display()));
        for (option, file) in [("pid-file", "munge/munged.pid"), ("seed-file", "munge/munged.seed"), ("log-file", "log/munged.log")] {
            munged.arg(format!("--{option}={}", root.join(file).display()));
        }
        cluster.spawn("munged", munged);
        cluster.wait("munged's socket", || socket.exists().then_some(()));
        std::fs::write(&cluster.conf, slurm_conf(&root, &cluster.node, &socket)).expect("write slurm.conf");
        for daemon in ["slurmctld", "slurmd"] {
            let mut command = Command::new(program(daemon).expect(daemon));
            command.arg("-D").arg("-f").arg(&cluster.conf);
            cluster.spawn(daemon, command);
        }
        let node = cluster.node.clone();
        cluster.wait("the node to be idle", || {
            let out = cluster.slurm("scontrol", &["show", "node", &node]).ok()?;
            field(&out, "State").filter(|s| s.starts_with("IDLE")).map(drop)
        });
        cluster
    }

    /// Spawns a daemon (or a client left running) with its output in `log/NAME.out` and
    /// `SLURM_CONF` set; [`Drop`] stops it.
    fn spawn(&mut self, name: &'static str, mut command: Command) {
        let log = File::create(self.dir.path().join(format!("log/{name}.out"))).expect("daemon log");
        let child = command.env("SLURM_CONF", &self.conf).stdin(Stdio::null()).stdout(log.try_clone().expect("log")).stderr(log)
            .spawn().unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
        self.daemons.push((name, child));
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// A SLURM client command against this cluster: its stdout, or its stderr as the error.
    fn slurm(&self, name: &str, args: &[&str]) -> Result<String, String> {
        let output = Command::new(program(name).expect(name)).args(args).env("SLURM_CONF", &self.conf).output().map_err(|e| e.to_string())?;
        match output.status.success() {
            true => Ok(String::from_utf8_lossy(&output.stdout).into_owned()),
            false => Err(String::from_utf8_lossy(&output.stderr).into_owned()),
        }
    }

    /// `field` of `scontrol show job JOB` (JobState, Reason, Restarts …).
    fn job(&self, job: &str, name: &str) -> Option<String> {
        field(&self.slurm("scontrol", &["show", "job", job]).ok()?, name)
    }

    /// `probe` until it answers, at most [`WAIT`]; else fails with the daemons' log tails.
    fn wait<T>(&self, what: &str, mut probe: impl FnMut() -> Option<T>) -> T {
        let started = Instant::now();
        loop {
            if let Some(answer) = probe() {
                return answer;
            }
            if started.elapsed() > WAIT {
                panic!("timed out after {WAIT:?} waiting for {what}\n{}", self.logs());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The last lines of every daemon and job log, for failure messages.
    fn logs(&self) -> String {
        let mut files: Vec<PathBuf> = ["log/slurmctld.out", "log/slurmctld.log", "log/slurmd.out", "log/slurmd.log", "log/munged.out", "log/munged.log"].iter().map(|f| self.path(f)).collect();
        if let Ok(entries) = std::fs::read_dir(self.path("out.csv.slurm/logs")) {
            files.extend(entries.flatten().map(|e| e.path()));
        }
        files.iter().map(|file| {
            let text = std::fs::read_to_string(file).unwrap_or_default();
            let lines: Vec<&str> = text.lines().collect();
            format!("--- {} (last lines)\n{}\n", file.display(), lines[lines.len().saturating_sub(25)..].join("\n"))
        }).collect()
    }

    /// `barchain sweep spec.toml --slurm 4 --submit`; records and returns the array and merge job ids.
    fn submit(&mut self) -> (String, String) {
        // sbatch exports the environment to the tasks: 40 ms after each one-design chunk keeps a
        // task running for seconds, so the cancel below lands mid-run on any machine.
        let output = Command::new(BARCHAIN).current_dir(self.dir.path()).env("SLURM_CONF", &self.conf).env(barchain::sweep::CHUNK_DELAY_VAR, "40")
            .args(["sweep", "spec.toml", "--out", "out.csv", "--backend", "cpu", "--chunk", "1", "--slurm", "4", "--submit"])
            .args(["--slurm-opt", "time=00:10:00"]).output().expect("run barchain");
        let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
        assert!(output.status.success(), "submit failed: {stdout}{}\n{}", String::from_utf8_lossy(&output.stderr), self.logs());
        // "submitted array job A (4 tasks) and merge job M (afterok:A) into …"
        let words: Vec<&str> = stdout.split_whitespace().collect();
        let (array, merge) = (words[3].to_string(), words[9].to_string());
        self.jobs.extend([array.clone(), merge.clone()]);
        (array, merge)
    }

    /// Designs committed so far to part `task` (0 when it has not started), and whether the part is complete.
    fn progress(&self, task: usize) -> (usize, bool) {
        let part = self.path(&format!("out.csv.part-{task}-of-4"));
        let sidecar = std::fs::read_to_string(self.path(&format!("out.csv.part-{task}-of-4.progress.json"))).unwrap_or_default();
        let progress: serde_json::Value = serde_json::from_str(&sidecar).unwrap_or_default();
        let chunks = progress["chunks"].as_array().map_or(0, Vec::len);
        (chunks, part.exists())
    }

    /// Waits until task `task` has committed 20 of its 100 designs (chunks of one), and fails if it completes first.
    fn wait_mid_run(&self, task: usize) {
        self.wait(&format!("task {task} to commit chunks"), || match self.progress(task) {
            (_, true) => panic!("task {task} completed before it could be interrupted: the test sweep is too small for this machine"),
            (chunks, false) => (chunks >= 20).then_some(()),
        });
    }

    fn task_log(&self, array: &str, task: usize) -> String {
        std::fs::read_to_string(self.path(&format!("out.csv.slurm/logs/sweep-{array}_{task}.out"))).unwrap_or_default()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if !self.jobs.is_empty() {
            let jobs: Vec<&str> = self.jobs.iter().map(String::as_str).collect();
            let _ = self.slurm("scancel", &jobs);
            let deadline = Instant::now() + Duration::from_secs(20);
            while Instant::now() < deadline && self.slurm("squeue", &["-h"]).is_ok_and(|q| !q.trim().is_empty()) {
                std::thread::sleep(Duration::from_millis(200));
            }
        }
        while let Some((name, child)) = self.daemons.pop() {
            stop(name, child);
        }
    }
}

/// Stops a process this test spawned: SIGTERM to its pid, at most 15 s to exit, then SIGKILL.
fn stop(name: &str, mut child: Child) {
    let _ = Command::new("kill").arg("-TERM").arg(child.id().to_string()).status();
    let deadline = Instant::now() + Duration::from_secs(15);
    while Instant::now() < deadline && matches!(child.try_wait(), Ok(None)) {
        std::thread::sleep(Duration::from_millis(50));
    }
    if matches!(child.try_wait(), Ok(None)) {
        eprintln!("{name} (pid {}) ignored SIGTERM: killing it", child.id());
        let _ = child.kill();
    }
    let _ = child.wait();
}

fn slurm_conf(root: &Path, node: &str, socket: &Path) -> String {
    let [controller, daemon] = [(); 2].map(|_| TcpListener::bind("0.0.0.0:0").and_then(|l| l.local_addr()).expect("a free port").port());
    let root = root.display();
    format!(
        "ClusterName=barchain-test
SlurmctldHost={node}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort={controller}
SlurmdPort={daemon}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={socket}
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
SlurmctldLogFile={root}/log/slurmctld.log
SlurmdLogFile={root}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=2
MpiDefault=none
ReturnToService=2
MinJobAge=600
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
NodeName={node} NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes={node} Default=YES MaxTime=INFINITE State=UP
",
        socket = socket.display()
    )
}

/// `NAME=value` from `scontrol show` output.
fn field(text: &str, name: &str) -> Option<String> {
    let key = format!("{name}=");
    text.split_whitespace().find_map(|word| word.strip_prefix(key.as_str())).map(str::to_string)
}

fn set_mode(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).expect("chmod");
}

fn run(command: &mut Command) -> String {
    let Output { status, stdout, stderr } = command.output().expect("run");
    assert!(status.success(), "{command:?}: {}", String::from_utf8_lossy(&stderr));
    String::from_utf8_lossy(&stdout).into_owned()
}

/// The `R` of the last "(K this run, R resumed)" in a task log.
fn resumed(log: &str) -> Option<usize> {
    log.rsplit(" this run, ").next()?.split(" resumed").next()?.trim().parse().ok()
}

fn rows(path: &Path) -> Vec<csv::StringRecord> {
    let mut reader = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut rows = vec![reader.headers().expect("header").clone()];
    rows.extend(reader.records().map(|r| r.expect("row")));
    rows
}

/// `spec.toml` and a copy of `cases/goland.toml` in `dir`: a `count` × `count` grid over EI and
/// GJ (0.7 … 1.3 of Goland's), SST unsteady, speeds `step` … 300 m/s.
fn write_spec(dir: &Path, count: usize, step: f64) {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/goland.toml");
    std::fs::copy(case, dir.join("goland.toml")).expect("copy the case");
    let grid = |field: &str| format!("[[axis]]\nparam = \"{field}\"\nscale = true\nfrom = 0.7\nto = 1.3\ncount = {count}\n");
    let spec = format!(
        "case = \"goland.toml\"\naero = \"sst\"\nflow = \"unsteady\"\nspeeds = {{ from = {step:?}, to = 300.0, step = {step:?} }}\nsampling = \"grid\"\n{}{}",
        grid("structure.EI"),
        grid("structure.GJ")
    );
    std::fs::write(dir.join("spec.toml"), spec).expect("write the spec");
}

fn barchain(dir: &Path, args: &[&str]) -> Output {
    Command::new(BARCHAIN).current_dir(dir).args(args).output().expect("run barchain")
}

fn text(output: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

#[test]
fn without_submit_the_scripts_are_written_and_the_sbatch_commands_printed() {
    let dir = tempfile::tempdir().expect("temporary folder");
    write_spec(dir.path(), 2, 50.0);
    let args = ["sweep", "spec.toml", "--out", "out.csv", "--slurm", "3", "--slurm-opt", "time=5", "--slurm-opt", "throttle=2"];
    let first = barchain(dir.path(), &args);
    assert!(first.status.success(), "{}", text(&first));
    let folder = dir.path().canonicalize().expect("absolute").join("out.csv.slurm");
    let sweep = std::fs::read_to_string(folder.join("sweep.sbatch")).expect("sweep.sbatch");
    assert!(sweep.contains("#SBATCH --array=0-2%2\n") && sweep.contains("#SBATCH --time=5\n"), "{sweep}");
    assert!(sweep.contains(&format!("{BARCHAIN} sweep ")), "the scripts run this very binary:\n{sweep}");
    let stdout = String::from_utf8_lossy(&first.stdout);
    assert!(stdout.contains(&format!("sbatch --dependency=afterok:$jobid {}", folder.join("merge.sbatch").display())), "{stdout}");
    let again = barchain(dir.path(), &args);
    assert!(again.status.success(), "the same plan again reuses its scripts: {}", text(&again));
    // Run by hand before any task has finished, the merge script refuses and writes nothing.
    let merge = Command::new("bash").arg(folder.join("merge.sbatch")).output().expect("run bash");
    assert_eq!(merge.status.code(), Some(1), "{}", text(&merge));
    assert!(text(&merge).contains("out.csv.part-2-of-3 is missing"), "{}", text(&merge));
    assert!(!dir.path().join("out.csv").exists());
    let outside = Command::new("bash").arg(folder.join("sweep.sbatch")).env_remove("SLURM_ARRAY_TASK_ID").output().expect("run bash");
    assert!(!outside.status.success() && text(&outside).contains("run this script with sbatch"), "{}", text(&outside));
    for (bad, needle) in [(&["--slurm", "0"][..], "--slurm 0"), (&["--slurm", "5"], "1..=4"), (&["--slurm", "2", "--slurm-opt", "array=1-3"], "--slurm-opt")] {
        let out = barchain(dir.path(), &[&["sweep", "spec.toml", "--out", "other.csv"][..], bad].concat());
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {}", text(&out));
        assert!(text(&out).contains(needle), "{bad:?}: {}", text(&out));
    }
    std::fs::write(dir.path().join("taken.csv"), "mine").expect("write");
    let taken = barchain(dir.path(), &["sweep", "spec.toml", "--out", "taken.csv", "--slurm", "2"]);
    assert_eq!(taken.status.code(), Some(2), "{}", text(&taken));
    assert_eq!(std::fs::read_to_string(dir.path().join("taken.csv")).expect("read"), "mine");
}

#[test]
fn resume_of_a_complete_part_succeeds_without_touching_it_and_refuses_another_shard() {
    let dir = tempfile::tempdir().expect("temporary folder");
    write_spec(dir.path(), 2, 50.0);
    let shard = |index: &str, resume: bool| {
        let mut args = vec!["sweep", "spec.toml", "--out", "part", "--backend", "cpu", "--quiet", "--shard", index];
        args.extend(resume.then_some("--resume"));
        barchain(dir.path(), &args)
    };
    let first = shard("1/2", false);
    assert!(first.status.success(), "{}", text(&first));
    let written = std::fs::read(dir.path().join("part")).expect("part");
    let rerun = shard("1/2", true);
    assert!(rerun.status.success() && text(&rerun).contains("part: already complete"), "{}", text(&rerun));
    assert_eq!(std::fs::read(dir.path().join("part")).expect("part"), written);
    let other = shard("0/2", true);
    assert_eq!(other.status.code(), Some(2), "{}", text(&other));
    assert!(text(&other).contains("exists already"), "{}", text(&other));
    assert_eq!(std::fs::read(dir.path().join("part")).expect("part"), written, "a refused resume leaves the part alone");
}

#[test]
fn a_sweep_survives_a_requeue_and_a_cancel_on_a_real_slurm_cluster() {
    let missing: Vec<&str> = PROGRAMS.into_iter().filter(|p| program(p).is_none()).collect();
    if !missing.is_empty() {
        assert!(std::env::var("BARCHAIN_REQUIRE_SLURM").as_deref() != Ok("1"), "BARCHAIN_REQUIRE_SLURM=1 but {missing:?} not installed (apt-get install slurm-wlm munge)");
        eprintln!("notice: SLURM test skipped: {missing:?} not installed (apt-get install slurm-wlm munge; BARCHAIN_REQUIRE_SLURM=1 makes this a failure)");
        return;
    }
    let started = Instant::now();
    let mut cluster = Cluster::start();
    let root = cluster.dir.path().to_path_buf();
    write_spec(&root, 20, 2.0);
    let whole = barchain(&root, &["sweep", "spec.toml", "--out", "whole.csv", "--backend", "cpu", "--quiet"]);
    assert!(whole.status.success(), "{}", text(&whole));

    // Phase 1: task 1 is cancelled mid-run; task 2, mid-run, is told its time limit is near (the
    // USR1 SLURM sends at --signal time), requeues itself and resumes.
    let (array, merge) = cluster.submit();
    let (one, two) = (format!("{array}_1"), format!("{array}_2"));
    cluster.wait_mid_run(1);
    cluster.slurm("scancel", &[&one]).expect("scancel task 1");
    cluster.wait("task 1 to be cancelled", || (cluster.job(&one, "JobState")? == "CANCELLED").then_some(()));
    let (committed_one, done_one) = cluster.progress(1);
    assert!(!done_one && committed_one > 0, "the cancel did not land mid-run (task 1: {committed_one} chunks, complete: {done_one})");
    cluster.wait_mid_run(2);
    let mut signal = Command::new(program("scancel").expect("scancel"));
    signal.args(["--batch", "--signal=USR1", &two]);
    cluster.spawn("scancel", signal);
    cluster.wait("task 2 to requeue itself", || {
        (cluster.job(&two, "Restarts")? != "0" && cluster.job(&two, "JobState")? == "PENDING").then_some(())
    });
    // scancel keeps retrying while the requeued task is held: stop it before releasing the task.
    let (name, scancel) = cluster.daemons.pop().expect("the scancel process");
    stop(name, scancel);
    let (committed_two, done_two) = cluster.progress(2);
    assert!(!done_two, "task 2 finished before the signal landed: the test sweep is too small for this machine");
    // SLURM holds a requeued task for about two minutes; release it now.
    let mut released = Instant::now() - Duration::from_secs(1);
    cluster.wait("the requeued task 2 to start again", || match cluster.job(&two, "JobState")?.as_str() {
        "PENDING" if released.elapsed() >= Duration::from_secs(1) => {
            released = Instant::now();
            // The job may leave PENDING between the query and the update, which then fails:
            // the bounded wait asks again.
            let _ = cluster.slurm("scontrol", &["update", &format!("jobid={two}"), "StartTime=now"]);
            None
        }
        "PENDING" => None,
        _ => Some(()),
    });
    for task in [0, 2, 3] {
        let id = format!("{array}_{task}");
        cluster.wait(&format!("task {task} to complete"), || (cluster.job(&id, "JobState")? == "COMPLETED").then_some(()));
    }
    let log_two = cluster.task_log(&array, 2);
    assert!(log_two.contains("time limit near: requeueing task 2") && log_two.contains("restart 1"), "{log_two}");
    let resumed_two = resumed(&log_two).expect("task 2's summary line");
    assert_eq!(resumed_two, committed_two, "task 2 resumes exactly the designs it had committed\n{log_two}");
    assert!(committed_two > 0, "the signal landed before task 2 had committed anything");
    // A cancelled task makes the merge refuse: it never starts, no dataset appears.
    cluster.wait("the merge job to refuse", || (cluster.job(&merge, "Reason")? == "DependencyNeverSatisfied").then_some(()));
    assert_eq!(cluster.job(&merge, "JobState").as_deref(), Some("PENDING"));
    assert!(!root.join("out.csv").exists(), "a dataset was merged although task 1 was cancelled");
    cluster.slurm("scancel", &[&merge]).expect("scancel the refused merge job");

    // Phase 2: the same command again; the complete parts succeed at once, part 1 resumes.
    let (again, merge_again) = cluster.submit();
    cluster.wait("the second merge job to complete", || match cluster.job(&merge_again, "JobState")?.as_str() {
        "COMPLETED" => Some(()),
        "PENDING" | "RUNNING" | "COMPLETING" => None,
        other => panic!("merge job {merge_again} ended {other}\n{}", cluster.logs()),
    });
    for task in [0, 2, 3] {
        let log = cluster.task_log(&again, task);
        assert!(log.contains(&format!("out.csv.part-{task}-of-4: already complete")), "task {task} reran: {log}");
    }
    let log_one = cluster.task_log(&again, 1);
    let resumed_one = resumed(&log_one).expect("task 1's summary line");
    assert_eq!(resumed_one, committed_one, "task 1 resumes exactly the designs it had committed\n{log_one}");

    let (merged, whole) = (rows(&root.join("out.csv")), rows(&root.join("whole.csv")));
    assert_eq!(merged[0], whole[0], "headers");
    assert_eq!((merged.len(), whole.len()), (401, 401), "400 designs and the header");
    for (k, (m, w)) in merged.iter().zip(&whole).enumerate().skip(1) {
        assert_eq!(m.get(0), Some((k - 1).to_string().as_str()), "row {k}: design ids must run 0..400 without a hole");
        assert_eq!(m, w, "row {k} differs from the unsharded run");
    }
    assert!(root.join("out.svg").exists(), "the merge job draws the summary plot");
    eprintln!(
        "SLURM test: task 1 cancelled after {committed_one} designs, resumed {resumed_one} on the rerun; task 2 requeued itself \
         after {committed_two} designs, resumed {resumed_two}; 400 merged rows equal the unsharded run; {:.1} s",
        started.elapsed().as_secs_f64()
    );
}
