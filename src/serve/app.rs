//! The routes and the rules every request passes (token, host, headers).

use super::state::{AppState, Config, Failure, Pool, Shared};
use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Path, Request, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use std::sync::Arc;

/// The largest request body read (16 MiB): a clinic's catalogue of 200 000 cushions is 12 MB;
/// anything larger is refused with 413 before it is read whole.
pub const MAX_BODY_BYTES: usize = 16 * 1024 * 1024;

/// The whole application.
pub fn router(config: Config) -> Router {
    let state: AppState = Arc::new(Shared {
        pool: Pool::new(config.workers, config.queue, config.time_limit),
        config,
    });
    Router::new()
        .route("/", get(super::page::index))
        .route("/static/app.js", get(static_js))
        .route("/static/style.css", get(static_css))
        .route("/page/answer", post(super::page::answer))
        .route("/page/catalog", post(super::page::catalog))
        .route("/page/client", post(super::page::load_client))
        .route("/page/download/{what}", post(super::page::download))
        .route("/api/{command}", post(api))
        .fallback(|| async { Failure::NotFound("no such page".into()) })
        .layer(DefaultBodyLimit::max(MAX_BODY_BYTES))
        .layer(middleware::from_fn_with_state(state.clone(), guard))
        .with_state(state)
}

/// The Content-Security-Policy of every response: scripts and styles only from this server's
/// own files (no inline script, no other origin), images only inline SVG/data, nothing framed.
pub const CSP: &str = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; connect-src 'self'; form-action 'self'; frame-ancestors 'none'; base-uri 'none'";

/// The token check (a non-loopback bind), the Host check (loopback: against DNS rebinding) and
/// the security headers of every response.
async fn guard(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let config = &state.config;
    if config.loopback {
        let host = request
            .headers()
            .get(header::HOST)
            .and_then(|h| h.to_str().ok())
            .unwrap_or("");
        if !loopback_host(host) {
            return with_headers(
                (
                    StatusCode::FORBIDDEN,
                    "this server answers only requests for its loopback address",
                )
                    .into_response(),
                None,
            );
        }
    }
    let mut set_cookie = None;
    if let Some(token) = &config.token {
        let given = token_of(&request);
        if !given.as_deref().is_some_and(|g| same(g, token)) {
            return with_headers(
                (
                    StatusCode::UNAUTHORIZED,
                    "this server needs its token: open the address it printed at start (…/?token=…), or send `Authorization: Bearer TOKEN`",
                )
                    .into_response(),
                None,
            );
        }
        // The page's own requests (scripts, styles, its calls) then carry it as a cookie.
        set_cookie = Some(format!(
            "cushionopt_token={token}; Path=/; HttpOnly; SameSite=Strict"
        ));
    }
    with_headers(next.run(request).await, set_cookie)
}

fn with_headers(mut r: Response, cookie: Option<String>) -> Response {
    let h = r.headers_mut();
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(CSP),
    );
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    h.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    if let Some(c) = cookie.and_then(|c| HeaderValue::from_str(&c).ok()) {
        h.insert(header::SET_COOKIE, c);
    }
    r
}

/// Whether a Host header names the loopback interface (`127.0.0.1:8080`, `localhost`, `[::1]`).
fn loopback_host(host: &str) -> bool {
    let name = if let Some(rest) = host.strip_prefix('[') {
        rest.split(']').next().unwrap_or("")
    } else {
        host.rsplit_once(':').map_or(host, |(h, _)| h)
    };
    name.eq_ignore_ascii_case("localhost")
        || name
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

/// The token a request carries: `?token=`, `Authorization: Bearer`, or the page's cookie.
fn token_of(request: &Request) -> Option<String> {
    let headers = request.headers();
    if let Some(b) = headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "))
    {
        return Some(b.trim().to_string());
    }
    if let Some(q) = request.uri().query() {
        for pair in q.split('&') {
            if let Some(t) = pair.strip_prefix("token=") {
                return Some(t.to_string());
            }
        }
    }
    cookie(headers, "cushionopt_token")
}

fn cookie(headers: &HeaderMap, name: &str) -> Option<String> {
    headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .filter_map(|kv| kv.trim().split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v.to_string())
}

/// Compares in time independent of where the strings differ.
fn same(a: &str, b: &str) -> bool {
    a.len() == b.len()
        && a.bytes()
            .zip(b.bytes())
            .fold(0u8, |acc, (x, y)| acc | (x ^ y))
            == 0
}

const APP_JS: &str = include_str!("static/app.js");
const STYLE_CSS: &str = include_str!("static/style.css");

async fn static_js() -> Response {
    (
        [(header::CONTENT_TYPE, "text/javascript; charset=utf-8")],
        APP_JS,
    )
        .into_response()
}

async fn static_css() -> Response {
    (
        [(header::CONTENT_TYPE, "text/css; charset=utf-8")],
        STYLE_CSS,
    )
        .into_response()
}

/// `POST /api/COMMAND`: the command's JSON document ([`super::api`]).
async fn api(
    State(state): State<AppState>,
    Path(command): Path<String>,
    body: Bytes,
) -> Result<Response, Failure> {
    let request = super::api::parse_request(&command, &body)?;
    let (content_type, text) = state.pool.run(move || request.run()).await?;
    Ok(([(header::CONTENT_TYPE, content_type)], text).into_response())
}
