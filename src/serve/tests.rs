//! The server in-process: every route, bad uploads, oversized bodies, the budget refusal, the
//! full queue, the token of a non-loopback bind, and that no request reaches a server path.

use super::app::{router, MAX_BODY_BYTES};
use super::page::{self, Form};
use super::state::{Config, Pool};
use axum::body::Body;
use axum::http::{header, Request, StatusCode};
use http_body_util::BodyExt;
use serde_json::{json, Value};
use std::time::Duration;
use tower::ServiceExt;

fn config(token: Option<&str>) -> Config {
    Config {
        token: token.map(String::from),
        loopback: token.is_none(),
        workers: 2,
        queue: 4,
        time_limit: Duration::from_secs(300),
        addr: "127.0.0.1:0".parse().unwrap(),
    }
}

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap()
}

struct Reply {
    status: StatusCode,
    headers: axum::http::HeaderMap,
    body: String,
}

impl Reply {
    fn json(&self) -> Value {
        serde_json::from_str(&self.body).unwrap_or_else(|e| panic!("{e}: {}", self.body))
    }
    fn error_field(&self) -> String {
        self.json()["error"]["field"].as_str().unwrap().to_string()
    }
    fn error_message(&self) -> String {
        self.json()["error"]["message"]
            .as_str()
            .unwrap()
            .to_string()
    }
}

fn send_with(config: Config, request: Request<Body>) -> Reply {
    runtime().block_on(async move {
        let r = router(config).oneshot(request).await.unwrap();
        let status = r.status();
        let headers = r.headers().clone();
        let bytes = r.into_body().collect().await.unwrap().to_bytes();
        Reply {
            status,
            headers,
            body: String::from_utf8_lossy(&bytes).into_owned(),
        }
    })
}

fn request(method: &str, path: &str, body: impl Into<Body>) -> Request<Body> {
    Request::builder()
        .method(method)
        .uri(path)
        .header(header::HOST, "127.0.0.1:8080")
        .header(header::CONTENT_TYPE, "application/json")
        .body(body.into())
        .unwrap()
}

fn get(path: &str) -> Reply {
    send_with(config(None), request("GET", path, Body::empty()))
}

fn post(path: &str, body: &Value) -> Reply {
    send_with(config(None), request("POST", path, body.to_string()))
}

fn form() -> Form {
    Form {
        client_id: "C-0042".into(),
        body_mass: Some(62.0),
        current_cushion: "jay-j2".into(),
        ..Form::default()
    }
}

const CLINIC: &str = "id,name,category,stiffness_n_per_m,damping_n_s_per_m,price_eur\n\
roho-low-profile,Roho Low Profile,air,68600,1015,420\n\
house-foam,House <b>foam</b>,foam,120000,900,60\n\
gel-pad,Gel pad,gel,45000,600,180\n";

#[test]
fn the_page_is_served_with_its_policy_and_no_inline_script() {
    let r = get("/");
    assert_eq!(r.status, StatusCode::OK);
    let csp = r.headers[header::CONTENT_SECURITY_POLICY].to_str().unwrap();
    assert!(
        csp.contains("script-src 'self'") && !csp.contains("unsafe-inline"),
        "{csp}"
    );
    assert_eq!(r.headers[header::X_CONTENT_TYPE_OPTIONS], "nosniff");
    // Every script is a file of this server: no inline script, no other origin.
    assert_eq!(r.body.matches("<script").count(), 1);
    assert!(r
        .body
        .contains("<script src=\"/static/app.js\" defer></script>"));
    assert!(!r.body.contains("http://") && !r.body.contains("https://"));
    // Every control has its label.
    for id in [
        "client-id",
        "body-mass",
        "caster",
        "caster-tyre",
        "rear-tyre",
        "current-cushion",
        "surface",
        "speed",
        "max-sag",
        "budget",
        "catalog-file",
        "client-file",
        "uncertainty",
    ] {
        assert!(r.body.contains(&format!("<label for=\"{id}\"")), "{id}");
        assert!(r.body.contains(&format!("id=\"{id}\"")), "{id}");
    }
    assert!(
        r.body.contains("Vector with Vicair"),
        "the built-in cushions are listed"
    );
    assert!(r.body.contains("worn pavement (ISO 8608 class C)"));
    assert!(r.body.contains("usual (1 m/s)"));
    let js = get("/static/app.js");
    assert_eq!(js.status, StatusCode::OK);
    assert!(js.headers[header::CONTENT_TYPE]
        .to_str()
        .unwrap()
        .starts_with("text/javascript"));
    let css = get("/static/style.css");
    assert!(css.headers[header::CONTENT_TYPE]
        .to_str()
        .unwrap()
        .starts_with("text/css"));
    assert!(
        !css.body.contains("url(") && !css.body.contains("@import"),
        "nothing fetched"
    );
    assert_eq!(get("/static/../Cargo.toml").status, StatusCode::NOT_FOUND);
    assert_eq!(get("/etc/passwd").status, StatusCode::NOT_FOUND);
}

#[test]
fn the_api_answers_with_the_command_lines_documents() {
    let rank = post(
        "/api/rank",
        &json!({"objective": ["head-weighted", "static-sag"], "speed": "1m/s"}),
    );
    assert_eq!(rank.status, StatusCode::OK, "{}", rank.body);
    let doc = rank.json();
    assert_eq!(doc["schema"], "cushionopt.rank/1");
    assert_eq!(doc["ranking"].as_array().unwrap().len(), 7);
    // The same document as the command line's, byte for byte (the same function ran).
    let argv: Vec<String> = [
        "cushionopt",
        "rank",
        "--objective=head-weighted",
        "--objective=static-sag",
        "--speed=1m/s",
        "--format=json",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let (_, cli) = super::api::run_command(&argv).unwrap();
    assert_eq!(rank.body, cli);

    let csv = post("/api/rank", &json!({"format": "csv"}));
    assert!(csv.headers[header::CONTENT_TYPE]
        .to_str()
        .unwrap()
        .starts_with("text/csv"));
    assert!(csv.body.starts_with("rank,"), "{}", csv.body);

    let opt = post(
        "/api/optimize",
        &json!({"objective": "head-weighted", "constraint": "static-sag<=10mm"}),
    );
    assert_eq!(opt.status, StatusCode::OK, "{}", opt.body);
    assert_eq!(opt.json()["schema"], "cushionopt.optimize/1");

    let sim = post(
        "/api/simulate",
        &json!({"model": "weerapong2021-wheels", "profile": ["flat:0.5m", "step:-50mm", "flat:1m"], "speed": "1m/s", "output": "seat,head"}),
    );
    assert_eq!(sim.status, StatusCode::OK, "{}", sim.body);
    assert_eq!(sim.json()["schema"], "cushionopt.simulate/1");

    let whatif = post("/api/whatif", &json!({"set": "rear-tires.stiffness=3000"}));
    assert_eq!(whatif.status, StatusCode::OK, "{}", whatif.body);

    let record = "time_s,seat_z_m_s2\n".to_string()
        + &(0..2000)
            .map(|i| format!("{},{}\n", i as f64 / 400.0, (i as f64 * 0.3).sin()))
            .collect::<String>();
    let exposure = post(
        "/api/exposure",
        &json!({"record": "ride.csv", "files": {"ride.csv": record}}),
    );
    assert_eq!(exposure.status, StatusCode::OK, "{}", exposure.body);
    assert_eq!(exposure.json()["schema"], "cushionopt.exposure/1");

    let report = post(
        "/api/report",
        &json!({"objective": ["head-weighted", "static-sag"], "catalog": "clinic.csv", "files": {"clinic.csv": CLINIC}}),
    );
    assert_eq!(report.status, StatusCode::OK, "{}", report.body);
    assert!(report.headers[header::CONTENT_TYPE]
        .to_str()
        .unwrap()
        .starts_with("text/html"));
    assert!(report.body.contains("<section id=\"decision\""));
    // The catalogue's markup is text in the report, never markup.
    assert!(
        report.body.contains("House &lt;b&gt;foam&lt;/b&gt;") && !report.body.contains("<b>foam")
    );

    assert_eq!(
        post("/api/frobnicate", &json!({})).status,
        StatusCode::NOT_FOUND
    );
}

#[test]
fn bad_api_input_is_a_400_naming_the_option_never_a_500() {
    let cases = [
        (
            json!({"objective": "head-weightd"}),
            "objective",
            "head-weighted",
        ),
        (json!({"speed": "1"}), "speed", "m/s"),
        (
            json!({"catalog": "clinic.csv", "files": {"clinic.csv": "id,name\nx,y\n"}}),
            "files.clinic.csv",
            "stiffness",
        ),
        (json!({"out": "/tmp/x.html"}), "out", "cannot be given"),
        (json!({"frobnicate": 1}), "", "frobnicate"),
        (
            json!({"--objective": "x"}),
            "--objective",
            "not an option name",
        ),
        (
            json!({"files": {"../x.csv": "a"}}),
            "files",
            "plain file name",
        ),
        (json!([1, 2]), "body", "JSON object"),
    ];
    for (body, field, says) in cases {
        let r = post("/api/rank", &body);
        assert_eq!(r.status, StatusCode::BAD_REQUEST, "{body}: {}", r.body);
        assert_eq!(r.error_field(), field, "{body}: {}", r.body);
        assert!(r.error_message().contains(says), "{body}: {}", r.body);
    }
    let r = send_with(config(None), request("POST", "/api/rank", "{not json"));
    assert_eq!(r.status, StatusCode::BAD_REQUEST);
    assert!(r.error_message().contains("not JSON"));
}

#[test]
fn no_request_can_name_a_path_on_the_server() {
    // Every file the command would read must be an upload: a real path is refused, not read.
    let cases = [
        json!({"catalog": "/etc/passwd"}),
        json!({"catalog": "catalog/weerapong2021-cushions.toml"}),
        json!({"model": "Cargo.toml"}),
        json!({"surface": "psd:/etc/hostname"}),
        json!({"route": "examples/routes/clinic.toml", "objective": "seat-vdv"}),
    ];
    for body in cases {
        let r = post("/api/rank", &body);
        assert_eq!(r.status, StatusCode::BAD_REQUEST, "{body}: {}", r.body);
        assert!(!r.body.contains("root:x:0"), "{}", r.body);
    }
    let sim = post(
        "/api/simulate",
        &json!({"profile": "file:/etc/hostname", "speed": "1m/s"}),
    );
    assert_eq!(sim.status, StatusCode::BAD_REQUEST, "{}", sim.body);
    assert!(
        sim.body.contains("reads no files on the server"),
        "{}",
        sim.body
    );
    let exp = post("/api/exposure", &json!({"record": "examples/ride.csv"}));
    assert_eq!(exp.status, StatusCode::BAD_REQUEST, "{}", exp.body);
    assert!(
        exp.body.contains("reads no files on the server"),
        "{}",
        exp.body
    );
    // A report is returned, never written where a request says.
    let out = std::env::temp_dir().join(format!("cushionopt-serve-{}.html", std::process::id()));
    let r = post("/api/report", &json!({"out": out.to_string_lossy()}));
    assert_eq!(r.status, StatusCode::BAD_REQUEST);
    assert!(!out.exists());
}

#[test]
fn oversized_bodies_are_refused_before_they_are_read() {
    let big = vec![b' '; MAX_BODY_BYTES + 1];
    for path in ["/api/rank", "/page/answer", "/page/catalog"] {
        let r = send_with(config(None), request("POST", path, big.clone()));
        assert_eq!(r.status, StatusCode::PAYLOAD_TOO_LARGE, "{path}");
    }
}

#[test]
fn work_beyond_the_budget_is_refused_at_once_with_its_estimate() {
    let r = post(
        "/api/whatif",
        &json!({"sweep": "rear-tires.stiffness=0..1e6:10000"}),
    );
    assert_eq!(r.status, StatusCode::BAD_REQUEST, "{}", r.body);
    assert_eq!(r.error_field(), "sweep");
    let m = r.error_message();
    assert!(m.contains("budget") && m.contains("about"), "{m}");
    let r = post(
        "/api/rank",
        &json!({"uncertainty": "occupant=10%", "samples": 100000000}),
    );
    assert_eq!(r.status, StatusCode::BAD_REQUEST, "{}", r.body);
}

#[test]
fn a_full_queue_answers_503_with_retry_after() {
    let rt = runtime();
    rt.block_on(async {
        let pool = std::sync::Arc::new(Pool::new(1, 1, Duration::from_secs(30)));
        let (release, wait) = std::sync::mpsc::channel::<()>();
        let wait = std::sync::Arc::new(std::sync::Mutex::new(wait));
        let mut held = Vec::new();
        for _ in 0..2 {
            let p = pool.clone();
            let w = wait.clone();
            held.push(tokio::spawn(async move {
                p.run(move || {
                    let _ = w.lock().unwrap().recv();
                    Ok(())
                })
                .await
            }));
        }
        // Let both be admitted (one runs, one waits), then a third finds no room.
        tokio::time::sleep(Duration::from_millis(200)).await;
        let third = pool.run(|| Ok(())).await;
        let response = axum::response::IntoResponse::into_response(third.unwrap_err());
        assert_eq!(response.status(), StatusCode::SERVICE_UNAVAILABLE);
        assert_eq!(response.headers()[header::RETRY_AFTER], "5");
        release.send(()).unwrap();
        release.send(()).unwrap();
        for h in held {
            h.await.unwrap().unwrap();
        }
    });
}

#[test]
fn a_computation_past_the_time_limit_is_a_503() {
    let rt = runtime();
    rt.block_on(async {
        let pool = Pool::new(1, 1, Duration::from_millis(50));
        let (tx, rx) = std::sync::mpsc::channel::<()>();
        let r = pool.run(move || {
            let _ = rx.recv_timeout(Duration::from_secs(5));
            Ok(())
        });
        let response = axum::response::IntoResponse::into_response(r.await.unwrap_err());
        assert_eq!(response.status(), StatusCode::SERVICE_UNAVAILABLE);
        drop(tx);
    });
}

#[test]
fn a_non_loopback_server_needs_its_token_on_every_request() {
    let token = "0123456789abcdef0123456789abcdef";
    let bare = |path: &str| send_with(config(Some(token)), request("GET", path, Body::empty()));
    for path in ["/", "/static/app.js", "/static/style.css", "/nowhere"] {
        assert_eq!(bare(path).status, StatusCode::UNAUTHORIZED, "{path}");
    }
    let wrong = send_with(
        config(Some(token)),
        request(
            "GET",
            "/?token=0123456789abcdef0123456789abcdee",
            Body::empty(),
        ),
    );
    assert_eq!(wrong.status, StatusCode::UNAUTHORIZED);
    let api = send_with(config(Some(token)), request("POST", "/api/rank", "{}"));
    assert_eq!(api.status, StatusCode::UNAUTHORIZED);
    // The link printed at start opens the page and gives the page its cookie ...
    let page = send_with(
        config(Some(token)),
        request("GET", &format!("/?token={token}"), Body::empty()),
    );
    assert_eq!(page.status, StatusCode::OK);
    let cookie = page.headers[header::SET_COOKIE]
        .to_str()
        .unwrap()
        .to_string();
    assert!(cookie.contains("HttpOnly") && cookie.contains("SameSite=Strict"));
    // ... which its own requests then carry; the API takes a bearer token.
    let mut with_cookie = request("GET", "/static/app.js", Body::empty());
    with_cookie.headers_mut().insert(
        header::COOKIE,
        cookie.split(';').next().unwrap().parse().unwrap(),
    );
    assert_eq!(
        send_with(config(Some(token)), with_cookie).status,
        StatusCode::OK
    );
    let mut bearer = request("POST", "/api/rank", "{}");
    bearer.headers_mut().insert(
        header::AUTHORIZATION,
        format!("Bearer {token}").parse().unwrap(),
    );
    assert_eq!(
        send_with(config(Some(token)), bearer).status,
        StatusCode::OK
    );
    // The bind itself: non-loopback only with --allow-remote, and then with a fresh token.
    let args = |bind: &str, allow: bool| super::ServeArgs {
        port: 0,
        bind: bind.into(),
        allow_remote: allow,
        open: false,
        workers: None,
        queue: 64,
        time_limit_s: 120,
    };
    assert!(super::config(&args("0.0.0.0", false)).is_err());
    let c = super::config(&args("0.0.0.0", true)).unwrap();
    assert_eq!(c.token.as_ref().map(String::len), Some(32));
    assert_ne!(
        c.token,
        super::config(&args("0.0.0.0", true)).unwrap().token
    );
    assert!(super::config(&args("127.0.0.1", false))
        .unwrap()
        .token
        .is_none());
    assert!(super::config(&args("::1", false)).unwrap().token.is_none());
}

#[test]
fn a_loopback_server_answers_only_for_its_own_name() {
    let mut r = request("GET", "/", Body::empty());
    r.headers_mut()
        .insert(header::HOST, "attacker.example:8080".parse().unwrap());
    assert_eq!(send_with(config(None), r).status, StatusCode::FORBIDDEN);
    for host in ["localhost:8080", "[::1]:8080", "127.0.0.1"] {
        let mut r = request("GET", "/", Body::empty());
        r.headers_mut().insert(header::HOST, host.parse().unwrap());
        assert_eq!(send_with(config(None), r).status, StatusCode::OK, "{host}");
    }
}

#[test]
fn the_answer_is_the_reports_decision_with_the_body_mass_sweep() {
    let mut f = form();
    f.catalog_name = "clinic.csv".into();
    f.catalog_text = CLINIC.into();
    f.budget_column = "price_eur".into();
    f.budget = Some(300.0);
    f.current_cushion = "roho-low-profile".into();
    let r = post("/page/answer", &serde_json::to_value(&f).unwrap());
    assert_eq!(r.status, StatusCode::OK, "{}", r.body);
    let html = r.json()["html"].as_str().unwrap().to_string();
    for id in ["decision", "sweep", "figures", "ranking"] {
        assert!(html.contains(&format!("<section id=\"{id}\"")), "{id}");
    }
    assert!(
        html.contains("For client C-0042 (62 kg)"),
        "the client's sentence"
    );
    assert!(
        html.contains("Excluded by the limits or as implausible: Roho Low Profile"),
        "the budget applies"
    );
    assert!(html.contains("House &lt;b&gt;foam&lt;/b&gt;") && !html.contains("<b>foam"));
    assert!(html.contains("<svg"), "inline figures");
    // The same decision as the report of the same inputs, word for word.
    let i = page::inputs(&f).unwrap();
    let report = crate::cli::files::sandboxed(i.uploads.clone(), || {
        super::api::run_command(&page::report_argv(&i, false))
    })
    .unwrap()
    .1;
    assert!(html.contains(page::section(&report, "decision").unwrap()));
    // A heavier client: the answer changes.
    f.body_mass = Some(120.0);
    let heavier = post("/page/answer", &serde_json::to_value(&f).unwrap());
    let heavier = heavier.json()["html"].as_str().unwrap().to_string();
    assert!(heavier.contains("For client C-0042 (120 kg)"));
    assert_ne!(
        page::section(&heavier, "decision"),
        page::section(&html, "decision")
    );
}

#[test]
fn form_errors_are_returned_at_their_field() {
    type Change = Box<dyn Fn(&mut Form)>;
    let cases: Vec<(Change, &str, &str)> = vec![
        (
            Box::new(|f| f.client_id = "Jane Doe".into()),
            "client-id",
            "pseudonymous",
        ),
        (
            Box::new(|f| f.client_id = String::new()),
            "client-id",
            "pseudonymous id",
        ),
        (
            Box::new(|f| f.body_mass = Some(301.0)),
            "body-mass",
            "body_mass_kg",
        ),
        (
            Box::new(|f| f.objectives.clear()),
            "objectives",
            "at least one",
        ),
        (
            Box::new(|f| f.objectives[0].name = "seat-vdv-daily".into()),
            "objective-seat-vdv-daily",
            "route",
        ),
        (
            Box::new(|f| {
                f.budget = Some(100.0);
            }),
            "budget-column",
            "price column",
        ),
        (
            Box::new(|f| {
                f.budget = Some(100.0);
                f.budget_column = "price_usd".into();
            }),
            "budget",
            "price_usd",
        ),
        (
            Box::new(|f| {
                f.catalog_name = "clinic.csv".into();
                f.catalog_text =
                    "id,name,stiffness_n_per_m,damping_n_s_per_m\nfoam,Foam,abc,900\n".into();
            }),
            "catalog-file",
            "clinic.csv:2",
        ),
        (
            Box::new(|f| {
                f.route = vec![
                    page::Segment {
                        kind: "surface".into(),
                        surface: "good".into(),
                        length_m: Some(20.0),
                        ..Default::default()
                    },
                    page::Segment {
                        kind: "curb".into(),
                        ..Default::default()
                    },
                ];
            }),
            "route-1",
            "leg 2",
        ),
        (
            Box::new(|f| {
                f.route = vec![
                    page::Segment {
                        kind: "surface".into(),
                        surface: "good".into(),
                        length_m: Some(20.0),
                        ..Default::default()
                    },
                    page::Segment {
                        kind: "surface".into(),
                        surface: "good".into(),
                        length_m: Some(-5.0),
                        ..Default::default()
                    },
                ];
            }),
            "route-1",
            "route.toml:11",
        ),
        (
            Box::new(|f| f.current_cushion = "jay-j3".into()),
            "current-cushion",
            "jay-j3",
        ),
    ];
    for (change, field, says) in cases {
        let mut f = form();
        change(&mut f);
        let r = post("/page/answer", &serde_json::to_value(&f).unwrap());
        assert_eq!(r.status, StatusCode::BAD_REQUEST, "{field}: {}", r.body);
        assert_eq!(r.error_field(), field, "{}", r.body);
        assert!(r.error_message().contains(says), "{field}: {}", r.body);
    }
    let r = post(
        "/page/answer",
        &json!({"client_id": "C-1", "colour": "red"}),
    );
    assert_eq!(r.status, StatusCode::BAD_REQUEST);
    assert_eq!(r.error_field(), "form");
}

#[test]
fn an_uploaded_catalogue_is_checked_with_row_column_and_fix() {
    let ok = post(
        "/page/catalog",
        &json!({"name": "clinic.csv", "text": CLINIC}),
    );
    assert_eq!(ok.status, StatusCode::OK, "{}", ok.body);
    assert_eq!(ok.json()["count"], 3);
    assert_eq!(ok.json()["numeric_columns"], json!(["price_eur"]));
    let built_in = post("/page/catalog", &json!({"name": "", "text": ""}));
    assert_eq!(built_in.json()["count"], 7);
    let broken = [
        (
            "clinic.csv",
            "id,name,stiffness_n_per_m,damping_n_s_per_m\nfoam,Foam,12x,900\n",
            "clinic.csv:2",
        ),
        (
            "clinic.csv",
            "id;name;stiffness_n_per_m;damping_n_s_per_m\n",
            "has no cushions",
        ),
        ("clinic.toml", "[[cushion]]\nid = 1\n", "clinic.toml"),
        ("../../etc/clinic.csv", "id,name\n", "clinic.csv"),
    ];
    for (name, text, says) in broken {
        let r = post("/page/catalog", &json!({"name": name, "text": text}));
        assert_eq!(r.status, StatusCode::BAD_REQUEST, "{text}: {}", r.body);
        assert_eq!(r.error_field(), "catalog-file");
        let m = r.error_message();
        assert!(m.contains(says) && m.contains("hint"), "{says}: {m}");
    }
}

/// A file's bytes in base64, as the page sends an upload.
fn b64(bytes: &[u8]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn clinic_xlsx() -> Vec<u8> {
    std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/workbooks/clinic.xlsx"
    ))
    .unwrap()
}

#[test]
fn an_uploaded_workbook_is_read_by_its_bytes_and_a_bad_upload_is_a_400_at_the_field() {
    let book = clinic_xlsx();
    // A workbook by its name, and by its bytes under a name that says CSV; a CSV as bytes too.
    for (name, bytes) in [
        ("clinic.xlsx", book.clone()),
        ("clinic.csv", book.clone()),
        ("clinic.csv", CLINIC.as_bytes().to_vec()),
    ] {
        let r = post(
            "/page/catalog",
            &json!({"name": name, "base64": b64(&bytes)}),
        );
        assert_eq!(r.status, StatusCode::OK, "{name}: {}", r.body);
        assert_eq!(r.json()["count"], 3, "{name}");
        assert_eq!(r.json()["numeric_columns"], json!(["price_eur"]), "{name}");
    }
    // The answer ranks the workbook's cushions.
    let mut f = form();
    f.current_cushion = String::new();
    f.catalog_name = "clinic.xlsx".into();
    f.catalog_base64 = b64(&book);
    let r = post("/page/answer", &serde_json::to_value(&f).unwrap());
    assert_eq!(r.status, StatusCode::OK, "{}", r.body);
    let html = r.json()["html"].as_str().unwrap().to_string();
    let ranking = page::section(&html, "ranking").unwrap();
    for name in [
        "Roho Low Profile",
        "House foam",
        "Jay J2 &quot;Deep Contour&quot;",
    ] {
        assert!(ranking.contains(name), "{name}: {ranking}");
    }
    // The saved client file keeps the workbook's bytes, and a CSV's text as text.
    let i = page::inputs(&f).unwrap();
    let loaded = page::client_form(&i.client_toml, "client.toml").unwrap();
    assert_eq!(loaded.catalog_base64, f.catalog_base64);
    f.catalog_name = "clinic.csv".into();
    f.catalog_base64 = b64(CLINIC.as_bytes());
    let i = page::inputs(&f).unwrap();
    let loaded = page::client_form(&i.client_toml, "client.toml").unwrap();
    assert_eq!(
        (loaded.catalog_text.as_str(), loaded.catalog_base64.as_str()),
        (CLINIC, "")
    );
    // Bad uploads: 400, at the upload's field, naming the file and the fix.
    let mut not_text = vec![0xff, 0xfe, 0x00, 0x81];
    not_text.extend_from_slice(b"id,name");
    let bad: [(&str, Value, &str); 4] = [
        ("clinic.xlsx", json!("not base64!"), "not base64"),
        ("clinic.csv", json!(b64(&not_text)), "neither text"),
        (
            "clinic.xlsx",
            json!(b64(CLINIC.as_bytes())),
            "cannot read the workbook",
        ),
        (
            "clinic.xlsx",
            json!(b64(&book[..book.len() / 2])),
            "cannot read the workbook",
        ),
    ];
    for (name, base64, says) in bad {
        let r = post("/page/catalog", &json!({"name": name, "base64": base64}));
        assert_eq!(r.status, StatusCode::BAD_REQUEST, "{says}: {}", r.body);
        assert_eq!(r.error_field(), "catalog-file", "{says}");
        let m = r.error_message();
        assert!(
            m.contains(name) && m.contains(says) && m.contains("hint"),
            "{says}: {m}"
        );
        // The same upload in the form: the answer is refused at the same field.
        let mut f = form();
        f.catalog_name = name.into();
        f.catalog_base64 = base64.as_str().unwrap().into();
        let r = post("/page/answer", &serde_json::to_value(&f).unwrap());
        assert_eq!(r.status, StatusCode::BAD_REQUEST, "{says}: {}", r.body);
        assert_eq!(r.error_field(), "catalog-file", "{says}: {}", r.body);
    }
}

#[test]
fn the_client_file_restores_the_whole_form_and_the_command_line_reads_it() {
    let mut f = form();
    f.mass_unit = "lb".into();
    f.body_mass = Some(137.0);
    f.caster = "5in".into();
    f.caster_tyre = "solid".into();
    f.surface = "rough".into();
    f.speed = "brisk".into();
    f.route = vec![
        page::Segment {
            kind: "surface".into(),
            surface: "good".into(),
            length_m: Some(30.0),
            ..Default::default()
        },
        page::Segment {
            kind: "curb".into(),
            height_mm: Some(50.0),
            ..Default::default()
        },
        page::Segment {
            kind: "gaps".into(),
            width_mm: Some(10.0),
            spacing_mm: Some(100.0),
            length_m: Some(2.0),
            ..Default::default()
        },
    ];
    f.trips_per_day = Some(3.0);
    f.objectives = vec![
        page::Weighted {
            name: "seat-vdv-daily".into(),
            weight: 2.0,
        },
        page::Weighted {
            name: "static-sag".into(),
            weight: 1.0,
        },
    ];
    f.max_sag_mm = Some(15.0);
    f.catalog_name = "clinic.csv".into();
    f.catalog_text = CLINIC.into();
    f.budget_column = "price_eur".into();
    f.budget = Some(500.0);
    f.current_cushion = "gel-pad".into();
    f.uncertainty = true;
    let saved = send_with(
        config(None),
        request(
            "POST",
            "/page/download/client",
            serde_json::to_value(&f).unwrap().to_string(),
        ),
    );
    assert_eq!(saved.status, StatusCode::OK, "{}", saved.body);
    assert!(saved.headers[header::CONTENT_DISPOSITION]
        .to_str()
        .unwrap()
        .contains("cushionopt-C-0042.toml"));
    let back = post(
        "/page/client",
        &json!({"name": "cushionopt-C-0042.toml", "text": saved.body}),
    );
    assert_eq!(back.status, StatusCode::OK, "{}", back.body);
    let restored: Form = serde_json::from_value(back.json()).unwrap();
    assert_eq!(restored, f);
    // The client's part is a client file as the command line reads it: 137 lb in kg, the chair.
    let (client, page_part) = crate::cli::client_args::split_page(&saved.body);
    assert!(page_part.is_some());
    let c = cushionopt::study::client::ClientFile::from_toml_str(client, "c.toml").unwrap();
    assert!((c.body_mass_kg.unwrap() - 137.0 * 0.453_592_37).abs() < 1e-12);
    assert_eq!(
        c.chair.iter().map(|x| x.value.as_str()).collect::<Vec<_>>(),
        [
            "front-tires.radius=2.5in",
            "front-tires.stiffness=90000N/m",
            "rear-tires.stiffness=6000N/m"
        ]
    );
    assert_eq!(
        c.constraints
            .iter()
            .map(|x| x.value.as_str())
            .collect::<Vec<_>>(),
        ["static-sag<=15mm", "price_eur<=500"]
    );
    // A client file written by hand fills what it says.
    let hand = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/client-C-0042.toml"
    ))
    .unwrap();
    let r = post(
        "/page/client",
        &json!({"name": "client-C-0042.toml", "text": hand}),
    );
    let h: Form = serde_json::from_value(r.json()).unwrap();
    assert_eq!(
        (
            h.client_id.as_str(),
            h.body_mass,
            h.current_cushion.as_str(),
            h.max_sag_mm
        ),
        ("C-0042", Some(62.0), "jay-j2", Some(15.0))
    );
    // A broken client file is refused at the upload, with line and field.
    let r = post(
        "/page/client",
        &json!({"name": "x.toml", "text": "id = \"C-1\"\nname = \"Jane\"\n"}),
    );
    assert_eq!(r.status, StatusCode::BAD_REQUEST);
    assert_eq!(r.error_field(), "client-file");
    assert!(r.error_message().contains("x.toml:2"), "{}", r.body);
}

#[test]
fn the_downloads_are_the_report_and_ranks_json_and_csv() {
    let f = serde_json::to_value(form()).unwrap().to_string();
    let report = send_with(
        config(None),
        request("POST", "/page/download/report", f.clone()),
    );
    assert_eq!(report.status, StatusCode::OK, "{}", report.body);
    assert!(report.body.starts_with("<!DOCTYPE html>"));
    assert!(report.headers[header::CONTENT_DISPOSITION]
        .to_str()
        .unwrap()
        .contains("cushionopt-C-0042.report.html"));
    let j = send_with(
        config(None),
        request("POST", "/page/download/json", f.clone()),
    );
    assert_eq!(j.json()["schema"], "cushionopt.rank/1");
    assert_eq!(j.json()["inputs"]["occupant_mass_kg"], 62.0);
    let c = send_with(
        config(None),
        request("POST", "/page/download/csv", f.clone()),
    );
    assert!(c.body.starts_with("rank,"));
    assert_eq!(
        send_with(config(None), request("POST", "/page/download/passwd", f)).status,
        StatusCode::NOT_FOUND
    );
}

#[test]
fn the_plain_choices_map_to_the_models_parameters() {
    let f = form();
    let chair = page::chair(&f).unwrap();
    // 8 in casters: the model's own radius (4 in = 0.1016 m); pneumatic: the paper's k1f and k1r.
    assert_eq!(
        chair,
        [
            "front-tires.radius=4in",
            "front-tires.stiffness=60000N/m",
            "rear-tires.stiffness=6000N/m"
        ]
    );
    let m = cushionopt::model::Model::built_in(page::MODEL).unwrap();
    let scenario = cushionopt::study::Scenario::new(
        m.clone(),
        cushionopt::design::catalog::Catalog::built_in(),
        None,
        &chair,
    )
    .unwrap();
    // The default choices change nothing of the model's.
    let plain = cushionopt::study::Scenario::new(
        m,
        cushionopt::design::catalog::Catalog::built_in(),
        None,
        &[],
    )
    .unwrap();
    assert_eq!(scenario.model, plain.model);
    let i = page::inputs(&f).unwrap();
    assert!(i.common.contains(&"--surface=iso8608:C".to_string()));
    assert!(i.common.contains(&"--speed=1m/s".to_string()));
}
