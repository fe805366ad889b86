//! `relkin sweep slurm --submit` on a real Slurm: a one-node cluster
//! (munged, slurmctld, slurmd from Debian's `munge` and `slurm-wlm`) started
//! by the test in a temporary folder with its own munge socket and ports,
//! stopped by the pids in its pid files when the test ends, also on failure.
//!
//! Without the daemons (or without root) the tests print why and pass,
//! unless `RELKIN_REQUIRE_SLURM` is set: then they fail. `.ci/slurm-setup`
//! installs the packages.

use serde_json::Value as Json;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// One cluster at a time: both tests want the machine's cores.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// 8 symbolic cells: the nearest-neighbour and the task-sensitive learner
/// on 4-box chains, 4 seeds; the last cell (ts, seed 4) is a rule learner.
const SPEC: &str = r#"
name = "slurm-test"
[fixed]
backend = "symbolic"
runs = 1
episodes = 2
restarts = 1
[grid]
experiment = ["chain"]
learner = ["nn", "ts"]
seed = { from = 1, to = 4 }
"#;

/// 8 symbolic cells for the kill test: chain and generalize, nearest
/// neighbour and task-sensitive, 2 seeds. The last cell (generalize, ts,
/// seed 2) is by far the longest (it learns on 4 long chains after the
/// chain protocol: seconds where the others take a fraction of one), so the
/// test has time to see it writing and cancel it.
const KILL_SPEC: &str = r#"
name = "slurm-kill-test"
[fixed]
backend = "symbolic"
runs = 1
episodes = 2
restarts = 1
generalize_chains = 4
[grid]
experiment = ["chain", "generalize"]
learner = ["nn", "ts"]
seed = { from = 1, to = 2 }
"#;

const DAEMONS: [&str; 4] = ["munged", "mungekey", "slurmctld", "slurmd"];
const CLIENTS: [&str; 5] = ["sbatch", "scontrol", "squeue", "scancel", "sinfo"];

fn find(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin", "/usr/bin", "/sbin"].map(PathBuf::from))
        .map(|d| d.join(program))
        .find(|p| p.is_file())
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Why the cluster cannot start here, if it cannot.
fn missing_requirements() -> Option<String> {
    let missing: Vec<&str> = DAEMONS
        .iter()
        .chain(&CLIENTS)
        .copied()
        .filter(|p| find(p).is_none())
        .collect();
    if !missing.is_empty() {
        return Some(format!(
            "not installed: {} (run .ci/slurm-setup)",
            missing.join(", ")
        ));
    }
    if !is_root() {
        return Some("slurmd must run as root".into());
    }
    None
}

/// A one-node Slurm cluster in a temporary folder.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    /// Pid files of the started daemons, in start order.
    pid_files: Vec<PathBuf>,
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

fn read_pid(file: &Path) -> Option<u32> {
    std::fs::read_to_string(file).ok()?.trim().parse().ok()
}

fn alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

fn wait_until(what: &str, limit: Duration, mut ok: impl FnMut() -> bool) {
    let t = Instant::now();
    while !ok() {
        assert!(
            t.elapsed() < limit,
            "timed out after {limit:?} waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

impl Cluster {
    /// The cluster, or `None` (with the reason printed) when Slurm is not
    /// there and not required.
    fn start_or_skip(test: &str) -> Option<Cluster> {
        if let Some(why) = missing_requirements() {
            if std::env::var_os("RELKIN_REQUIRE_SLURM").is_some() {
                panic!("RELKIN_REQUIRE_SLURM is set but {why}");
            }
            eprintln!("skipping {test}: {why}");
            return None;
        }
        Some(Cluster::start(test))
    }

    fn start(test: &str) -> Cluster {
        use std::os::unix::fs::PermissionsExt;
        let dir = std::env::temp_dir().join(format!("relkin-slurm-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for d in ["munge", "state", "spool", "log"] {
            std::fs::create_dir_all(dir.join(d)).unwrap();
        }
        // munged wants every folder above its socket searchable by all.
        for d in [dir.clone(), dir.join("munge")] {
            std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o755)).unwrap();
        }
        let conf = dir.join("slurm.conf");
        // The guard exists before the first daemon, so a failing start
        // stops what did start.
        let mut c = Cluster {
            dir: dir.clone(),
            conf: conf.clone(),
            pid_files: Vec::new(),
        };
        let m = dir.join("munge");
        let ok = Command::new(find("mungekey").unwrap())
            .arg("--create")
            .arg(format!("--keyfile={}", m.join("munge.key").display()))
            .status()
            .unwrap();
        assert!(ok.success(), "mungekey failed");
        c.daemon(
            "munged",
            &[
                format!("--socket={}", m.join("socket").display()),
                format!("--key-file={}", m.join("munge.key").display()),
                format!("--log-file={}", m.join("munged.log").display()),
                format!("--pid-file={}", m.join("munged.pid").display()),
                format!("--seed-file={}", m.join("munged.seed").display()),
            ],
            m.join("munged.pid"),
        );
        let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .unwrap()
            .trim()
            .to_string();
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let d = dir.display();
        let text = format!(
            "ClusterName=relkintest\n\
             SlurmctldHost={host}(127.0.0.1)\n\
             SlurmctldPort={}\nSlurmdPort={}\n\
             SlurmUser=root\nSlurmdUser=root\n\
             AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket={d}/munge/socket\n\
             ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
             SelectType=select/cons_tres\nSelectTypeParameters=CR_Core\n\
             SchedulerType=sched/backfill\nMpiDefault=none\n\
             JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n\
             StateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
             SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
             SlurmctldLogFile={d}/log/slurmctld.log\nSlurmdLogFile={d}/log/slurmd.log\n\
             ReturnToService=2\nKillWait=2\nMinJobAge=600\n\
             NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN\n\
             PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
            free_port(),
            free_port(),
        );
        std::fs::write(&conf, text).unwrap();
        let f = ["-f".to_string(), conf.display().to_string()];
        c.daemon("slurmctld", &f, dir.join("slurmctld.pid"));
        c.daemon("slurmd", &f, dir.join("slurmd.pid"));
        wait_until("the node to be idle", Duration::from_secs(60), || {
            let o = c.cmd("sinfo", &["-h", "-o", "%t"]);
            String::from_utf8_lossy(&o.stdout).trim() == "idle"
        });
        c
    }

    /// Start a daemon (it forks) and wait for its pid file.
    fn daemon(&mut self, name: &str, args: &[String], pid_file: PathBuf) {
        let st = Command::new(find(name).unwrap())
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .status()
            .unwrap();
        assert!(st.success(), "{name} failed to start: {st}");
        self.pid_files.push(pid_file.clone());
        wait_until(
            &format!("{name}'s pid file"),
            Duration::from_secs(20),
            || read_pid(&pid_file).is_some_and(alive),
        );
    }

    /// Run a Slurm client on this cluster.
    fn cmd(&self, program: &str, args: &[&str]) -> Output {
        Command::new(program)
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .output()
            .unwrap()
    }

    /// `relkin …` with this cluster's configuration; must succeed.
    fn relkin(&self, args: &[&str]) -> String {
        let o = Command::new(env!("CARGO_BIN_EXE_relkin"))
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(
            o.status.success(),
            "relkin {args:?} failed\nstdout: {stdout}\nstderr: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        stdout
    }

    /// `JobState` of a job (`None` once Slurm forgot it).
    fn job_state(&self, id: &str) -> Option<String> {
        let o = self.cmd("scontrol", &["show", "job", id, "-o"]);
        let text = String::from_utf8_lossy(&o.stdout).to_string();
        text.split_whitespace()
            .find_map(|w| w.strip_prefix("JobState="))
            .map(str::to_string)
    }

    /// Wait for a job to end; its final state.
    fn wait_job(&self, id: &str, limit: Duration) -> String {
        let mut state = String::new();
        wait_until(&format!("job {id}"), limit, || {
            state = self.job_state(id).unwrap_or_default();
            !matches!(
                state.as_str(),
                "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING" | ""
            )
        });
        state
    }

    fn log_tail(&self) -> String {
        ["log/slurmctld.log", "log/slurmd.log", "munge/munged.log"]
            .iter()
            .map(|f| {
                let t = std::fs::read_to_string(self.dir.join(f)).unwrap_or_default();
                let lines: Vec<&str> = t.lines().collect();
                format!(
                    "== {f}\n{}",
                    lines[lines.len().saturating_sub(15)..].join("\n")
                )
            })
            .collect::<Vec<_>>()
            .join("\n")
    }
}

impl Drop for Cluster {
    /// Cancel every job, then stop the daemons by their pids (newest
    /// first), TERM then KILL.
    fn drop(&mut self) {
        let _ = self.cmd("scancel", &["--user=root"]);
        let t = Instant::now();
        while t.elapsed() < Duration::from_secs(10)
            && !String::from_utf8_lossy(&self.cmd("squeue", &["-h"]).stdout)
                .trim()
                .is_empty()
        {
            std::thread::sleep(Duration::from_millis(100));
        }
        for f in self.pid_files.iter().rev() {
            let Some(pid) = read_pid(f) else { continue };
            let _ = Command::new("kill").arg(pid.to_string()).status();
            let t = Instant::now();
            while alive(pid) && t.elapsed() < Duration::from_secs(10) {
                std::thread::sleep(Duration::from_millis(50));
            }
            if alive(pid) {
                let _ = Command::new("kill")
                    .args(["-KILL", &pid.to_string()])
                    .status();
            }
        }
        if std::thread::panicking() {
            eprintln!(
                "cluster folder kept: {}\n{}",
                self.dir.display(),
                self.log_tail()
            );
        } else {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

fn read_json(p: &Path) -> Json {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn without_timings(mut j: Json) -> Json {
    j.as_object_mut().unwrap().remove("timings");
    j
}

/// The job id printed after `label` ("array job 12").
fn job_id(stdout: &str, label: &str) -> String {
    stdout
        .lines()
        .find_map(|l| l.strip_prefix(label))
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| panic!("no `{label}` in {stdout}"))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_slurm_array_and_its_collector_give_the_summary_of_a_local_run() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    let Some(c) = Cluster::start_or_skip("match") else {
        return;
    };
    let spec = c.dir.join("sweep.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let on_slurm = c.dir.join("on-slurm");
    let printed = c.relkin(&[
        "sweep",
        "slurm",
        s(&spec),
        "--out",
        s(&on_slurm),
        "--time",
        "10:00",
        "--submit",
    ]);
    let array = job_id(&printed, "array job ");
    let collector = job_id(&printed, "collector job ");
    let script = std::fs::read_to_string(on_slurm.join("slurm/array.sh")).unwrap();
    assert!(script.contains("#SBATCH --array=0-7\n"), "{script}");
    assert!(script.contains("sweep run-cell"), "{script}");
    assert_eq!(
        c.wait_job(&collector, Duration::from_secs(100)),
        "COMPLETED"
    );
    let slurm = read_json(&on_slurm.join("summary.json"));
    assert_eq!(slurm["complete"], 8, "{slurm:#}");

    // The cells ran as tasks of the array.
    let cells: Vec<PathBuf> = std::fs::read_dir(on_slurm.join("cells"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(cells.len(), 8);
    for d in &cells {
        let rec = read_json(&d.join("cell.json"));
        assert_eq!(rec["provenance"]["slurm_job"], array.as_str(), "{rec:#}");
    }

    let local = c.dir.join("local");
    c.relkin(&["sweep", "run", s(&spec), "--out", s(&local), "--jobs", "2"]);
    let here = read_json(&local.join("summary.json"));
    assert_eq!(
        without_timings(slurm.clone()),
        without_timings(here.clone())
    );
    assert!(
        slurm["timings"]["cell_wall_seconds_total"]
            .as_f64()
            .unwrap()
            > 0.0
    );
}

#[test]
fn after_a_killed_array_task_a_resubmission_runs_only_the_missing_cell() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    let Some(c) = Cluster::start_or_skip("kill") else {
        return;
    };
    let spec = c.dir.join("sweep.toml");
    std::fs::write(&spec, KILL_SPEC).unwrap();
    let out = c.dir.join("out");
    let submit = || {
        c.relkin(&[
            "sweep",
            "slurm",
            s(&spec),
            "--out",
            s(&out),
            "--time",
            "10:00",
            "--submit",
        ])
    };
    let printed = submit();
    let array = job_id(&printed, "array job ");
    let collector = job_id(&printed, "collector job ");

    // Kill the last task (generalize, ts, seed 2) once it is writing its
    // cell.
    let plan = c.relkin(&["sweep", "plan", s(&spec), "--out", s(&out)]);
    let victim = plan
        .lines()
        .find_map(|l| l.trim_start().strip_prefix("7 "))
        .and_then(|l| l.split_whitespace().next())
        .unwrap_or_else(|| panic!("no cell 7 in {plan}"))
        .to_string();
    let task = format!("{array}_7");
    let tmp = out.join("tmp");
    let staging = || -> Vec<String> {
        std::fs::read_dir(&tmp)
            .map(|d| {
                d.flatten()
                    .map(|e| e.file_name().to_string_lossy().to_string())
                    .filter(|n| n.starts_with(&victim))
                    .collect()
            })
            .unwrap_or_default()
    };
    let done = || out.join("cells").join(&victim).exists();
    wait_until("task 7 writing its cell", Duration::from_secs(100), || {
        !staging().is_empty() || done()
    });
    assert!(!done(), "cell 7 ended before the test saw it run");
    let o = c.cmd("scancel", &[&task]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        c.wait_job(&task, Duration::from_secs(30)),
        "CANCELLED",
        "task 7 ended before scancel reached it"
    );
    assert_eq!(
        c.wait_job(&collector, Duration::from_secs(100)),
        "COMPLETED"
    );

    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["complete"], 7, "{summary:#}");
    let missing = summary["missing"].as_array().unwrap();
    assert_eq!(missing.len(), 1, "{summary:#}");
    assert_eq!(missing[0]["index"], 7);
    assert_eq!(missing[0]["id"], victim.as_str());
    // No half-written cell: the killed one left only its staging folder.
    assert!(!out.join("cells").join(&victim).exists());
    assert_eq!(staging().len(), 1);
    let plan = c.relkin(&["sweep", "plan", s(&spec), "--out", s(&out)]);
    assert!(
        plan.contains("8 cells, 7 complete, 0 failed, 1 missing"),
        "{plan}"
    );

    let before: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(out.join("cells"))
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path().join("cell.json");
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect();
    assert_eq!(before.len(), 7);

    let printed = submit();
    assert!(printed.contains("(1 of 8 cells: --array=7)"), "{printed}");
    let script = std::fs::read_to_string(out.join("slurm/array.sh")).unwrap();
    assert!(script.contains("#SBATCH --array=7\n"), "{script}");
    let array2 = job_id(&printed, "array job ");
    let collector2 = job_id(&printed, "collector job ");
    assert_eq!(
        c.wait_job(&collector2, Duration::from_secs(100)),
        "COMPLETED"
    );

    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["complete"], 8, "{summary:#}");
    for (p, b) in &before {
        assert_eq!(
            &std::fs::read(p).unwrap(),
            b,
            "{} was rewritten",
            p.display()
        );
    }
    let rec = read_json(&out.join("cells").join(&victim).join("cell.json"));
    assert_eq!(rec["provenance"]["slurm_job"], array2.as_str());
    assert_eq!(rec["provenance"]["slurm_task"], "7");
    let logs: Vec<String> = std::fs::read_dir(out.join("slurm/logs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(&format!("-job-{array2}.out")))
        .collect();
    assert_eq!(logs, [format!("cell-7-job-{array2}.out")]);
}
