//! `weft-fuzz`: a mutation fuzzer on stable Rust for every reader of outside data in weft.
//!
//! The parent process mutates seeds (the project's assets) and feeds each input, over a pipe,
//! to a child process that reads it with weft's own loaders under a capped allocator, inside
//! `catch_unwind`. The child answers "read" or "refused with an error"; a panic, an abort (an
//! allocation above the cap, a stack overflow), or no answer within the time limit is a
//! failure: the parent saves the input under `--out`, restarts the child and goes on. Exit
//! status 1 when anything failed. See fuzz/README.md.

mod alloc;
mod btf;
mod images;
mod mutate;
mod reports;
mod scenes;
mod surface;
mod targets;

use clap::{Parser, Subcommand};
use std::io::{BufRead, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

#[global_allocator]
static ALLOC: alloc::Capped = alloc::Capped;

/// weft's memory limit inside the child by default (MiB): every reader must refuse, with an
/// error, what does not fit in it.
const CHILD_MEMORY_LIMIT_MIB: u64 = 256;

#[derive(Parser)]
#[command(about = "Mutation fuzzer for weft's readers (stable Rust; no nightly, no AFL).")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Fuzz one target, or `all` of them in turn.
    Run {
        /// Target name (see `weft-fuzz list`), or `all` (every target but the slow
        /// `scene-synth`, which synthesizes on most inputs).
        target: String,
        /// Inputs to try per target.
        #[arg(long, default_value_t = 10_000)]
        execs: u64,
        /// Seed of the mutator (the same seed tries the same inputs).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Per-input time limit in seconds: slower is a hang.
        #[arg(long, default_value_t = 10.0)]
        timeout: f64,
        /// Allocation cap of the child in MiB: live bytes above it abort the child (a reader
        /// that allocated without checking weft's 256 MiB memory limit).
        #[arg(long, default_value_t = 1024)]
        alloc_cap_mib: u64,
        /// weft's memory limit in the child, MiB (`--max-memory`): readers must refuse what
        /// does not fit with an error. Lower is faster (mutated headers ask for less).
        #[arg(long, default_value_t = CHILD_MEMORY_LIMIT_MIB)]
        memory_limit_mib: u64,
        /// Largest input in bytes.
        #[arg(long, default_value_t = 1 << 20)]
        max_len: usize,
        /// Stop each target after this many seconds even if fewer than --execs inputs ran
        /// (the summary says how many did).
        #[arg(long)]
        max_seconds: Option<f64>,
        /// Folder for failing inputs and the JSON summary.
        #[arg(long, default_value = "target/fuzz")]
        out: PathBuf,
        /// The repository (seeds come from its scenes/ folder).
        #[arg(long, default_value = ".")]
        root: PathBuf,
    },
    /// Read one input file in this process, as the child would (to reproduce a failure).
    Repro {
        /// Target name.
        target: String,
        /// The input.
        input: PathBuf,
        /// The repository (for the assets inputs refer to).
        #[arg(long, default_value = ".")]
        root: PathBuf,
    },
    /// List the targets.
    List,
    /// (internal) The child: reads inputs from stdin, answers on stdout.
    #[command(hide = true)]
    Child {
        target: String,
        root: PathBuf,
        alloc_cap_mib: u64,
        memory_limit_mib: u64,
    },
}

fn main() {
    let cli = Cli::parse();
    let code = match cli.cmd {
        Cmd::List => {
            for t in targets::TARGETS {
                println!("{:<11} {}", t.name, t.about);
            }
            0
        }
        Cmd::Repro {
            target,
            input,
            root,
        } => repro(&target, &input, &root),
        Cmd::Child {
            target,
            root,
            alloc_cap_mib,
            memory_limit_mib,
        } => child(&target, &root, alloc_cap_mib, memory_limit_mib),
        Cmd::Run {
            target,
            execs,
            seed,
            timeout,
            alloc_cap_mib,
            memory_limit_mib,
            max_len,
            max_seconds,
            out,
            root,
        } => {
            let names: Vec<&str> = if target == "all" {
                targets::TARGETS
                    .iter()
                    .filter(|t| !t.slow)
                    .map(|t| t.name)
                    .collect()
            } else {
                vec![target.as_str()]
            };
            let cfg = RunConfig {
                execs,
                seed,
                timeout: Duration::from_secs_f64(timeout),
                alloc_cap_mib,
                memory_limit_mib,
                max_len,
                max_seconds,
                out,
                root,
            };
            let mut failed = false;
            for n in names {
                match run(n, &cfg) {
                    Ok(s) => failed |= s.failures > 0,
                    Err(e) => {
                        eprintln!("weft-fuzz: {e}");
                        std::process::exit(2);
                    }
                }
            }
            i32::from(failed)
        }
    };
    std::process::exit(code);
}

/// Settings of a fuzzing run.
struct RunConfig {
    execs: u64,
    seed: u64,
    timeout: Duration,
    alloc_cap_mib: u64,
    memory_limit_mib: u64,
    max_len: usize,
    max_seconds: Option<f64>,
    out: PathBuf,
    root: PathBuf,
}

/// Figures of one target's run (also written as JSON).
#[derive(Default)]
struct Summary {
    execs: u64,
    read: u64,
    refused: u64,
    failures: u64,
    slowest: Duration,
    wall: Duration,
}

/// The child's answer to one input.
enum Answer {
    Read,
    Refused,
    Panicked(String),
}

/// A running child and its answer channel.
struct Worker {
    child: Child,
    stdin: ChildStdin,
    answers: mpsc::Receiver<Option<Answer>>,
    stderr_log: PathBuf,
}

impl Worker {
    fn spawn(target: &str, cfg: &RunConfig) -> Result<Worker, String> {
        std::fs::create_dir_all(&cfg.out).map_err(|e| format!("{}: {e}", cfg.out.display()))?;
        let stderr_log = cfg.out.join(format!("{target}.child-stderr.log"));
        let log = std::fs::File::create(&stderr_log).map_err(|e| e.to_string())?;
        let exe = std::env::current_exe().map_err(|e| e.to_string())?;
        let mut child = Command::new(exe)
            .arg("child")
            .arg(target)
            .arg(&cfg.root)
            .arg(cfg.alloc_cap_mib.to_string())
            .arg(cfg.memory_limit_mib.to_string())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::from(log))
            .spawn()
            .map_err(|e| format!("cannot start the child: {e}"))?;
        let stdin = child.stdin.take().ok_or("no child stdin")?;
        let stdout = child.stdout.take().ok_or("no child stdout")?;
        let (tx, answers) = mpsc::channel();
        std::thread::spawn(move || {
            let mut r = std::io::BufReader::new(stdout);
            loop {
                let mut line = String::new();
                let answer = match r.read_line(&mut line) {
                    Ok(0) | Err(_) => None,
                    Ok(_) => match line.trim_end().split_once(' ') {
                        Some(("panic", msg)) => Some(Answer::Panicked(msg.to_owned())),
                        _ if line.starts_with("read") => Some(Answer::Read),
                        _ => Some(Answer::Refused),
                    },
                };
                let end = answer.is_none();
                if tx.send(answer).is_err() || end {
                    break;
                }
            }
        });
        Ok(Worker {
            child,
            stdin,
            answers,
            stderr_log,
        })
    }

    fn kill(&mut self) -> String {
        let _ = self.child.kill();
        let status = self.child.wait().map(|s| s.to_string()).unwrap_or_default();
        let log = std::fs::read_to_string(&self.stderr_log).unwrap_or_default();
        let last = log
            .lines()
            .rev()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("");
        format!("{status}; {last}")
    }
}

fn run(name: &str, cfg: &RunConfig) -> Result<Summary, String> {
    let target = targets::find(name).ok_or_else(|| format!("unknown target `{name}`"))?;
    let seeds = (target.seeds)(&cfg.root);
    if seeds.is_empty() {
        return Err(format!(
            "{name}: no seeds found under {}",
            cfg.root.display()
        ));
    }
    let fail_dir = cfg.out.join(name);
    let mut rng = mutate::Rng::new(cfg.seed ^ fnv(name.as_bytes()));
    let mut worker = Worker::spawn(name, cfg)?;
    let mut s = Summary::default();
    let start = Instant::now();
    let mut last_print = Instant::now();
    for i in 0..cfg.execs {
        if cfg
            .max_seconds
            .is_some_and(|m| start.elapsed().as_secs_f64() > m)
        {
            break;
        }
        // The seeds themselves first, then mutations.
        let input = match seeds.get(i as usize) {
            Some(seed) => seed.clone(),
            None => {
                let mut m = mutate::mutate(&mut rng, &seeds, target.text, cfg.max_len);
                if let Some(fix) = target.fixup {
                    fix(&mut m);
                }
                m
            }
        };
        let t0 = Instant::now();
        let sent = worker
            .stdin
            .write_all(&(input.len() as u32).to_le_bytes())
            .and_then(|_| worker.stdin.write_all(&input))
            .and_then(|_| worker.stdin.flush());
        let answer = match sent {
            Ok(()) => worker.answers.recv_timeout(cfg.timeout),
            Err(_) => Ok(None),
        };
        let dt = t0.elapsed();
        s.execs += 1;
        s.slowest = s.slowest.max(dt);
        let failure = match answer {
            Ok(Some(Answer::Read)) => {
                s.read += 1;
                None
            }
            Ok(Some(Answer::Refused)) => {
                s.refused += 1;
                None
            }
            Ok(Some(Answer::Panicked(msg))) => Some(("panic", msg)),
            Ok(None) | Err(mpsc::RecvTimeoutError::Disconnected) => {
                let why = worker.kill();
                worker = Worker::spawn(name, cfg)?;
                Some(("crash", why))
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                let why = worker.kill();
                worker = Worker::spawn(name, cfg)?;
                Some(("hang", format!("no answer in {:?}; {why}", cfg.timeout)))
            }
        };
        if let Some((kind, msg)) = failure {
            s.failures += 1;
            std::fs::create_dir_all(&fail_dir).map_err(|e| e.to_string())?;
            let file = fail_dir.join(format!("{kind}-{:016x}.{}", fnv(&input), target.ext));
            std::fs::write(&file, &input).map_err(|e| e.to_string())?;
            eprintln!("{name}: {kind} on input {i} ({}): {msg}", file.display());
        }
        if last_print.elapsed() > Duration::from_secs(30) {
            last_print = Instant::now();
            eprintln!(
                "{name}: {} of {} inputs, {} failures, {:.0}/s",
                s.execs,
                cfg.execs,
                s.failures,
                s.execs as f64 / start.elapsed().as_secs_f64()
            );
        }
    }
    drop(worker.stdin);
    let _ = worker.child.wait();
    s.wall = start.elapsed();
    let json = serde_json::json!({
        "target": name,
        "seed": cfg.seed,
        "executions": s.execs,
        "read": s.read,
        "refused_with_error": s.refused,
        "failures": s.failures,
        "slowest_input_s": s.slowest.as_secs_f64(),
        "wall_s": s.wall.as_secs_f64(),
        "timeout_s": cfg.timeout.as_secs_f64(),
        "alloc_cap_mib": cfg.alloc_cap_mib,
        "memory_limit_mib": cfg.memory_limit_mib,
    });
    std::fs::write(
        cfg.out.join(format!("{name}.json")),
        serde_json::to_string_pretty(&json).unwrap_or_default(),
    )
    .map_err(|e| e.to_string())?;
    println!(
        "{name:<11} {:>9} inputs  {:>8} read  {:>8} refused  {:>3} failures  slowest {:.3} s  {:.0} s",
        s.execs,
        s.read,
        s.refused,
        s.failures,
        s.slowest.as_secs_f64(),
        s.wall.as_secs_f64()
    );
    Ok(s)
}

/// The child: a work folder with the assets, then one input after another from stdin.
fn child(name: &str, root: &Path, alloc_cap_mib: u64, memory_limit_mib: u64) -> i32 {
    let Some(target) = targets::find(name) else {
        return 2;
    };
    let work = match tempfile::tempdir() {
        Ok(w) => w,
        Err(_) => return 2,
    };
    if let Err(e) = targets::prepare_workdir(root, work.path()) {
        eprintln!("cannot prepare the work folder: {e}");
        return 2;
    }
    weft_synth::memory::set_limit(memory_limit_mib << 20);
    alloc::CAP.store(
        alloc::live() as u64 + (alloc_cap_mib << 20),
        std::sync::atomic::Ordering::Relaxed,
    );
    let message = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
    let m = message.clone();
    std::panic::set_hook(Box::new(move |info| {
        let loc = info
            .location()
            .map(|l| format!(" at {l}"))
            .unwrap_or_default();
        let text = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        if let Ok(mut g) = m.lock() {
            *g = format!("{text}{loc}").replace('\n', " ");
        }
    }));
    let file = work.path().join(format!("input.{}", target.ext));
    let mut stdin = std::io::stdin().lock();
    let mut stdout = std::io::stdout().lock();
    loop {
        let mut len = [0u8; 4];
        if stdin.read_exact(&mut len).is_err() {
            return 0;
        }
        let mut input = vec![0u8; u32::from_le_bytes(len) as usize];
        if stdin.read_exact(&mut input).is_err() || std::fs::write(&file, &input).is_err() {
            return 2;
        }
        drop(input);
        let r = std::panic::catch_unwind(|| (target.run)(&file));
        let line = match r {
            Ok(Ok(())) => "read".to_owned(),
            Ok(Err(_)) => "refused".to_owned(),
            Err(_) => format!(
                "panic {}",
                message.lock().map(|g| g.clone()).unwrap_or_default()
            ),
        };
        if writeln!(stdout, "{line}")
            .and_then(|_| stdout.flush())
            .is_err()
        {
            return 2;
        }
    }
}

fn repro(name: &str, input: &Path, root: &Path) -> i32 {
    let Some(target) = targets::find(name) else {
        eprintln!("weft-fuzz: unknown target `{name}`");
        return 2;
    };
    let work = tempfile::tempdir().expect("temporary folder");
    if let Err(e) = targets::prepare_workdir(root, work.path()) {
        eprintln!("weft-fuzz: cannot prepare the work folder: {e}");
        return 2;
    }
    weft_synth::memory::set_limit(CHILD_MEMORY_LIMIT_MIB << 20);
    alloc::CAP.store(
        alloc::live() as u64 + (1024 << 20),
        std::sync::atomic::Ordering::Relaxed,
    );
    let file = work.path().join(format!("input.{}", target.ext));
    if let Err(e) = std::fs::copy(input, &file) {
        eprintln!("weft-fuzz: {}: {e}", input.display());
        return 2;
    }
    let t = Instant::now();
    match (target.run)(&file) {
        Ok(()) => println!("read ({:.3} s)", t.elapsed().as_secs_f64()),
        Err(e) => println!("refused ({:.3} s): {e}", t.elapsed().as_secs_f64()),
    }
    0
}

/// FNV-1a, for failure file names and per-target mutator seeds.
fn fnv(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf29ce484222325u64, |h, &x| {
        (h ^ x as u64).wrapping_mul(0x100000001b3)
    })
}
