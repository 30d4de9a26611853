//! `cushionopt serve`: the seating clinic's page and a JSON API, from the same binary.
//!
//! A front end like the command line, and no more: every answer is a command of [`crate::cli`]
//! run on the request's inputs (its options as arguments, its uploads as in-memory files), so
//! the page's numbers, the API's documents and the command line's are the same computation. The
//! command runs inside [`crate::cli::files::sandboxed`]: it reads only what the request
//! uploaded and writes nothing, so no request can name a path on the server.
//!
//! Conduct: heavy work runs on a bounded pool ([`state::Pool`]: as many at once as cores, a
//! bounded queue, then 503 with Retry-After), each request within a time limit, bodies at most
//! [`app::MAX_BODY_BYTES`]. A bind to anything but loopback needs `--allow-remote` and then a
//! token, printed at start, on every request.

pub mod api;
pub mod app;
pub mod page;
pub mod state;
#[cfg(test)]
mod tests;

use crate::cli::CliError;
use clap::Args;
use std::net::{IpAddr, SocketAddr};

#[derive(Args, Debug, Clone)]
pub struct ServeArgs {
    /// Port to listen on (0: any free port, printed at start).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// Address to listen on. Anything but loopback (127.0.0.1, ::1) needs --allow-remote, and
    /// then every request must carry the token printed at start.
    #[arg(long, default_value = "127.0.0.1", value_name = "ADDRESS")]
    pub bind: String,
    /// Allow a bind to a non-loopback address (other machines can reach the page); a token is
    /// then required on every request.
    #[arg(long = "allow-remote")]
    pub allow_remote: bool,
    /// Open the page in the default browser once the server listens.
    #[arg(long)]
    pub open: bool,
    /// Computations run at once [default: the number of cores].
    #[arg(long, value_name = "N")]
    pub workers: Option<usize>,
    /// Requests waiting for a worker beyond which the server answers 503 (Retry-After).
    #[arg(long, default_value_t = 64, value_name = "N")]
    pub queue: usize,
    /// Time limit of one request, seconds.
    #[arg(long = "time-limit", default_value_t = 120, value_name = "S")]
    pub time_limit_s: u64,
}

fn bad(message: String, flag: &str, hint: &str) -> CliError {
    cushionopt::error::InputError::new(message)
        .at(cushionopt::error::Location::new(flag))
        .hint(hint)
        .into()
}

/// The server's configuration from its options, checked.
pub fn config(a: &ServeArgs) -> Result<state::Config, CliError> {
    let ip: IpAddr = a.bind.trim().parse().map_err(|_| {
        bad(
            format!("`{}` is not an IP address", a.bind),
            "--bind",
            "give an address such as 127.0.0.1 (this machine only) or 0.0.0.0 (every interface, with --allow-remote)",
        )
    })?;
    if !ip.is_loopback() && !a.allow_remote {
        return Err(bad(
            format!("{ip} is not a loopback address: other machines could reach the page"),
            "--bind",
            "add --allow-remote to mean it (a token is then required on every request), or bind to 127.0.0.1",
        ));
    }
    let workers = a.workers.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(2)
    });
    if workers == 0 || workers > 256 {
        return Err(bad(
            format!("{workers} workers"),
            "--workers",
            "give 1 to 256 workers",
        ));
    }
    if a.queue > 100_000 {
        return Err(bad(
            format!("a queue of {}", a.queue),
            "--queue",
            "give at most 100000",
        ));
    }
    if a.time_limit_s == 0 || a.time_limit_s > 3600 {
        return Err(bad(
            format!("{} s", a.time_limit_s),
            "--time-limit",
            "give 1 to 3600 seconds",
        ));
    }
    Ok(state::Config {
        token: (!ip.is_loopback()).then(new_token),
        loopback: ip.is_loopback(),
        workers,
        queue: a.queue,
        time_limit: std::time::Duration::from_secs(a.time_limit_s),
        addr: SocketAddr::new(ip, a.port),
    })
}

/// A 128-bit random token, hex: from the kernel's generator, or (where it cannot be read) from
/// the standard library's randomly keyed hasher.
pub fn new_token() -> String {
    use std::io::Read;
    let mut bytes = [0u8; 16];
    let read = std::fs::File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut bytes));
    if read.is_err() {
        use std::hash::{BuildHasher, Hasher};
        for chunk in bytes.chunks_mut(8) {
            let mut h = std::collections::hash_map::RandomState::new().build_hasher();
            h.write_u64(std::process::id() as u64);
            chunk.copy_from_slice(&h.finish().to_le_bytes());
        }
    }
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Runs the server until it is stopped (Ctrl-C).
pub fn run(a: &ServeArgs) -> Result<String, CliError> {
    let config = config(a)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .max_blocking_threads(config.workers + 2)
        .enable_io()
        .enable_time()
        .build()
        .map_err(|e| CliError::Failure(format!("cannot start the server: {e}")))?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(config.addr)
            .await
            .map_err(|e| {
                bad(
                    format!("cannot listen on {}: {e}", config.addr),
                    "--port",
                    "choose another --port (or 0 for any free one), or stop what listens there",
                )
            })?;
        let addr = listener
            .local_addr()
            .map_err(|e| CliError::Failure(e.to_string()))?;
        let shown = if addr.ip().is_unspecified() {
            "this machine's address".to_string()
        } else {
            addr.ip().to_string()
        };
        let url = match &config.token {
            Some(t) => format!("http://{shown}:{}/?token={t}", addr.port()),
            None => format!("http://{shown}:{}/", addr.port()),
        };
        eprintln!("cushionopt serve: the page is at {url}");
        if let Some(t) = &config.token {
            eprintln!("  every request needs the token {t} (the link above carries it; the API takes `Authorization: Bearer {t}`)");
        }
        eprintln!("  {} workers, queue {}, {} s a request; Ctrl-C stops", config.workers, config.queue, config.time_limit.as_secs());
        if a.open {
            open_browser(&url);
        }
        let app = app::router(config);
        axum::serve(listener, app)
            .with_graceful_shutdown(async {
                let _ = tokio::signal::ctrl_c().await;
            })
            .await
            .map_err(|e| CliError::Failure(format!("the server stopped: {e}")))
    })?;
    Ok(String::new())
}

/// Asks the desktop to open `url` (xdg-open, open, start); a failure is only reported.
fn open_browser(url: &str) {
    let program = if cfg!(target_os = "macos") {
        "open"
    } else if cfg!(windows) {
        "explorer"
    } else {
        "xdg-open"
    };
    if let Err(e) = std::process::Command::new(program).arg(url).spawn() {
        eprintln!("  could not open a browser ({program}: {e}); open the address above");
    }
}
