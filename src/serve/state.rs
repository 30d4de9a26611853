//! What every handler of the server shares: how it runs ([`Config`]), the bounded worker pool
//! its computations wait for ([`Pool`]), and a failed request as the page and the API answer it
//! ([`Failure`]).

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde_json::json;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::Semaphore;

/// How the server runs.
#[derive(Debug, Clone)]
pub struct Config {
    /// The token every request must carry (a non-loopback bind), or none (loopback).
    pub token: Option<String>,
    /// Whether the server listens on loopback only (then the Host header must name it).
    pub loopback: bool,
    /// Computations at once.
    pub workers: usize,
    /// Requests that may wait for a worker.
    pub queue: usize,
    /// Time limit of one request.
    pub time_limit: Duration,
    /// Where it listens.
    pub addr: std::net::SocketAddr,
}

/// The bounded worker pool: `running` permits for the computations at once, `admitted` for
/// those plus the queue. A request that finds no admission is refused at once (503).
pub struct Pool {
    running: Arc<Semaphore>,
    admitted: Arc<Semaphore>,
    time_limit: Duration,
}

/// A failed request, as the page and the API show it.
#[derive(Debug)]
pub enum Failure {
    /// Bad input (400): the message, and the form field it belongs to when known.
    Input { message: String, field: String },
    /// The queue is full (503, Retry-After).
    Busy,
    /// The time limit passed (503).
    Timeout(Duration),
    /// Not found (404).
    NotFound(String),
    /// Anything else (500): a failure of ours, said without a trace.
    Internal(String),
}

impl IntoResponse for Failure {
    fn into_response(self) -> Response {
        let (status, message, field) = match self {
            Failure::Input { message, field } => (StatusCode::BAD_REQUEST, message, field),
            Failure::Busy => (
                StatusCode::SERVICE_UNAVAILABLE,
                "every worker is busy and the queue is full; try again in a few seconds"
                    .to_string(),
                String::new(),
            ),
            Failure::Timeout(d) => (
                StatusCode::SERVICE_UNAVAILABLE,
                format!(
                    "the computation took longer than the server's limit of {} s; ask for less (a smaller catalogue, fewer samples)",
                    d.as_secs()
                ),
                String::new(),
            ),
            Failure::NotFound(what) => (StatusCode::NOT_FOUND, what, String::new()),
            Failure::Internal(m) => (StatusCode::INTERNAL_SERVER_ERROR, m, String::new()),
        };
        let mut r = (
            status,
            axum::Json(json!({"error": {"message": message, "field": field}})),
        )
            .into_response();
        if status == StatusCode::SERVICE_UNAVAILABLE {
            r.headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from_static("5"));
        }
        r
    }
}

impl Pool {
    pub fn new(workers: usize, queue: usize, time_limit: Duration) -> Pool {
        Pool {
            running: Arc::new(Semaphore::new(workers)),
            admitted: Arc::new(Semaphore::new(workers + queue)),
            time_limit,
        }
    }

    /// Runs `work` on a blocking thread once a worker is free, within the time limit. A
    /// computation past the limit is answered 503 and finishes in the background, still holding
    /// its worker, so the pool stays bounded.
    pub async fn run<T: Send + 'static>(
        &self,
        work: impl FnOnce() -> Result<T, Failure> + Send + 'static,
    ) -> Result<T, Failure> {
        let ticket = self
            .admitted
            .clone()
            .try_acquire_owned()
            .map_err(|_| Failure::Busy)?;
        let limit = self.time_limit;
        let running = self.running.clone();
        let job = async move {
            let permit = running
                .acquire_owned()
                .await
                .map_err(|_| Failure::Internal("the worker pool is closed".into()))?;
            tokio::task::spawn_blocking(move || {
                let _held = (permit, ticket);
                work()
            })
            .await
            .map_err(|_| Failure::Internal("the computation failed unexpectedly".into()))?
        };
        tokio::time::timeout(limit, job)
            .await
            .map_err(|_| Failure::Timeout(limit))?
    }
}

/// What every handler shares.
pub struct Shared {
    pub config: Config,
    pub pool: Pool,
}

pub type AppState = Arc<Shared>;
