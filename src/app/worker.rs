//! The worker process: `lustre __worker` (hidden) runs pipeline requests read from its standard
//! input and reports events on its standard output ([`super::protocol`]). It keeps one
//! [`Session`] for its life, so a long-lived worker rebuilds incrementally.
//!
//! Why a process: a Lua call that hooks cannot interrupt (a pattern that backtracks without
//! end in `string.find`) can only be stopped by ending the process it runs in. In a worker the
//! script watchdog ([`crate::script::limits`]) ends it soon after the deadline (the grace is
//! `max(limit, 1 s)` instead of ten times the limit) with a message naming the file, line and
//! limit; the supervisor ([`Worker`]) reports that message as the request's error and starts a
//! fresh worker for the next request. A worker also ends when its input closes (its supervisor
//! died, even by SIGKILL), so none is ever left behind.

use super::pipeline::{self, Pass, Sink};
use super::protocol::{self, FromWorker, Job, ToWorker};
use super::session::{LoadInfo, Session};
use crate::film::Image;
use anyhow::{anyhow, Context, Result};
use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

/// The hidden subcommand that starts a worker.
pub const SUBCOMMAND: &str = "__worker";

/// How long past its deadline a worker's script may run before the watchdog ends the worker
/// (at least the limit itself).
pub const GRACE: Duration = Duration::from_secs(1);

/// Cancellation state shared between the input thread and the request loop.
#[derive(Default)]
struct Cancels {
    /// Requests with an id up to this one are cancelled.
    upto: AtomicU64,
    /// The flag of the request running now, with its id.
    current: Mutex<Option<(u64, Arc<AtomicBool>)>>,
}

impl Cancels {
    fn cancel(&self, id: u64) {
        self.upto.fetch_max(id, Ordering::Relaxed);
        if let Some((cur, flag)) = &*self.current.lock().unwrap_or_else(|e| e.into_inner()) {
            if *cur <= id {
                flag.store(true, Ordering::Relaxed);
            }
        }
    }
}

/// Sends events of one request to standard output.
struct Events<'a, W: Write> {
    out: &'a mut W,
    id: u64,
    images: bool,
}

impl<W: Write> Sink for Events<'_, W> {
    fn loaded(&mut self, info: &LoadInfo) -> Result<()> {
        let msg = FromWorker::Loaded {
            id: self.id,
            info: Box::new(info.clone()),
        };
        protocol::send(self.out, &msg, None)
    }

    fn pass(&mut self, p: &Pass) -> Result<()> {
        let msg = FromWorker::Pass {
            id: self.id,
            pass: p.pass,
            spp: p.spp,
            total_spp: p.total_spp,
            seconds: p.seconds,
        };
        protocol::send(self.out, &msg, self.images.then_some(p.image))
    }
}

/// Runs the worker: requests from standard input, events to standard output, until the input
/// closes. `threads` sizes the render pool (default: all cores).
pub fn serve(threads: Option<usize>) -> Result<()> {
    crate::script::limits::set_watchdog_grace(Some(GRACE));
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        pool = pool.num_threads(n.max(1));
    }
    let pool = pool.build().context("cannot start worker threads")?;
    let cancels = Arc::new(Cancels::default());
    let (tx, rx) = mpsc::channel::<Job>();
    let c = cancels.clone();
    std::thread::spawn(move || {
        let mut input = BufReader::new(std::io::stdin());
        loop {
            match protocol::receive::<ToWorker>(&mut input) {
                Ok(Some((ToWorker::Run(job), _))) => {
                    if tx.send(job).is_err() {
                        break;
                    }
                }
                Ok(Some((ToWorker::Cancel(id), _))) => c.cancel(id),
                // The supervisor is gone (or speaks nonsense): nobody wants the results.
                Ok(None) | Err(_) => std::process::exit(0),
            }
        }
    });
    let session = Session::new();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout());
    for job in rx {
        let id = job.id;
        if cancels.upto.load(Ordering::Relaxed) >= id {
            protocol::send(&mut out, &FromWorker::Cancelled { id }, None)?;
            continue;
        }
        let flag = Arc::new(AtomicBool::new(false));
        *cancels.current.lock().unwrap_or_else(|e| e.into_inner()) = Some((id, flag.clone()));
        if cancels.upto.load(Ordering::Relaxed) >= id {
            flag.store(true, Ordering::Relaxed);
        }
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| run_job(&session, &job, &mut out, &flag, pool.current_num_threads()))
        }))
        .unwrap_or_else(|p| {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(anyhow!("internal error (panic: {msg})"))
        });
        *cancels.current.lock().unwrap_or_else(|e| e.into_inner()) = None;
        let msg = match result {
            Ok(Some(msg)) => msg,
            Ok(None) => FromWorker::Cancelled { id },
            Err(e) if super::is_broken_pipe(&e) => return Ok(()),
            Err(e) => FromWorker::Error {
                id,
                message: super::describe(&e),
            },
        };
        protocol::send(&mut out, &msg, None)?;
    }
    Ok(())
}

/// Runs one job; its `done` message, or `None` if cancelled.
fn run_job(
    session: &Session,
    job: &Job,
    out: &mut impl Write,
    cancel: &AtomicBool,
    threads: usize,
) -> Result<Option<FromWorker>> {
    let t0 = Instant::now();
    let mut sink = Events {
        out,
        id: job.id,
        images: job.images,
    };
    let Some((info, rendered)) = pipeline::run(session, &job.request, &mut sink, cancel)? else {
        return Ok(None);
    };
    if let Some(path) = &job.output {
        pipeline::write(&rendered.image, path)?;
    }
    let record = pipeline::record(&info, &rendered, t0.elapsed().as_secs_f64(), threads);
    Ok(Some(FromWorker::Done {
        id: job.id,
        record,
        dependencies: info.dependencies,
    }))
}

/// What a supervisor hears from its worker.
pub enum Heard {
    /// A message, with its image if it carried one.
    Message(FromWorker, Option<Image>),
    /// The worker ended; the message says why (the watchdog's, naming the file, line and limit,
    /// or how the process ended).
    Died(String),
}

/// A worker process seen from its supervisor.
pub struct Worker {
    child: Child,
    stdin: ChildStdin,
    /// Serial number of this worker among those a supervisor started (events carry it).
    pub serial: u64,
}

impl Worker {
    /// Starts `lustre __worker` (this same executable); every message it sends is passed to
    /// `heard` with this worker's `serial`, from a reader thread, ending with [`Heard::Died`].
    pub fn start(
        threads: Option<usize>,
        serial: u64,
        heard: impl Fn(u64, Heard) + Send + 'static,
    ) -> Result<Worker> {
        let exe = std::env::current_exe().context("cannot find the lustre executable")?;
        let mut cmd = Command::new(exe);
        cmd.arg(SUBCOMMAND);
        if let Some(n) = threads {
            cmd.args(["--threads", &n.to_string()]);
        }
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .context("cannot start a worker process")?;
        let stdin = child.stdin.take().context("worker stdin")?;
        let stdout = child.stdout.take().context("worker stdout")?;
        let stderr = child.stderr.take().context("worker stderr")?;
        // Its stderr goes on to ours (Lua `print`, warnings); the last line is kept, since a
        // worker the watchdog ended says why there.
        let last_err = Arc::new(Mutex::new(None::<String>));
        let keep = last_err.clone();
        let errors = std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                // Drained even when our own stderr is closed, so the worker never blocks on it.
                let _ = writeln!(std::io::stderr(), "{line}");
                if !line.trim().is_empty() {
                    *keep.lock().unwrap_or_else(|e| e.into_inner()) = Some(line);
                }
            }
        });
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            while let Ok(Some((msg, image))) = protocol::receive::<FromWorker>(&mut r) {
                heard(serial, Heard::Message(msg, image));
            }
            let _ = errors.join();
            let last = last_err.lock().unwrap_or_else(|e| e.into_inner()).take();
            heard(serial, Heard::Died(death_message(last)));
        });
        Ok(Worker {
            child,
            stdin,
            serial,
        })
    }

    /// Sends a message; `false` if the worker is gone.
    pub fn send(&mut self, msg: &ToWorker) -> bool {
        protocol::send(&mut self.stdin, msg, None).is_ok()
    }

    /// Ends the worker now.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// The process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.kill();
    }
}

/// The message for a worker that ended: its last words on stderr without the `lustre: ` prefix
/// and the `; exiting` suffix, or a generic one.
fn death_message(last: Option<String>) -> String {
    match last {
        Some(l) if l.starts_with("lustre: ") => {
            let l = l.trim_start_matches("lustre: ");
            l.strip_suffix("; exiting").unwrap_or(l).to_string()
        }
        _ => "the worker process ended unexpectedly (crashed or killed); starting a new one".into(),
    }
}
