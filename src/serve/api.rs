//! The JSON API: `POST /api/COMMAND` with the command line's options as a JSON object, answered
//! with the document `cushionopt COMMAND … --format json` prints (docs/serve.md).
//!
//! `{"objective": ["head-weighted", "static-sag"], "speed": "1m/s", "catalog": "clinic.csv",
//!   "files": {"clinic.csv": "id,name,…"}}` is `cushionopt rank --objective head-weighted
//! --objective static-sag --speed 1m/s --catalog clinic.csv` with `clinic.csv` uploaded. Every
//! option is passed as one `--name=value` argument to the command line's own parser, and the
//! command runs sandboxed ([`crate::cli::files::sandboxed`]): a name that is not an upload is
//! refused, so no request reads or writes a file of the server.

use super::state::Failure;
use crate::cli::{self, CliError, Command};
use clap::Parser;
use serde_json::Value;
use std::collections::HashMap;

/// The commands the API runs.
pub const COMMANDS: [&str; 6] = [
    "rank", "optimize", "simulate", "report", "exposure", "whatif",
];

/// A request checked and turned into a command line and its uploads.
#[derive(Debug, Clone)]
pub struct CommandRequest {
    /// The arguments, `cushionopt` first.
    pub argv: Vec<String>,
    /// The uploaded files by name.
    pub uploads: HashMap<String, Vec<u8>>,
}

fn input(message: impl Into<String>, field: &str) -> Failure {
    Failure::Input {
        message: message.into(),
        field: field.to_string(),
    }
}

/// Whether `name` can be an upload's name: a plain file name, no directory, printable.
pub fn upload_name_ok(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 200
        && !name.starts_with('.')
        && !name.starts_with('-')
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || " ._-()+,".contains(c))
}

/// Reads a request body into a command line and its uploads.
pub fn parse_request(command: &str, body: &[u8]) -> Result<CommandRequest, Failure> {
    if !COMMANDS.contains(&command) {
        return Err(Failure::NotFound(format!(
            "no API command `{}`; the commands are {}",
            cushionopt::present::stream::escape_controls(command),
            COMMANDS.join(", ")
        )));
    }
    let body: Value = if body.iter().all(u8::is_ascii_whitespace) {
        Value::Object(Default::default())
    } else {
        serde_json::from_slice(body)
            .map_err(|e| input(format!("the request is not JSON: {e}"), "body"))?
    };
    let Value::Object(map) = body else {
        return Err(input(
            "the request must be a JSON object of the command's options",
            "body",
        ));
    };
    let mut argv = vec!["cushionopt".to_string(), command.to_string()];
    let mut uploads = HashMap::new();
    let mut format = None;
    for (key, value) in &map {
        if key == "files" {
            let Value::Object(files) = value else {
                return Err(input("`files` must be an object of name: text", "files"));
            };
            for (name, text) in files {
                if !upload_name_ok(name) {
                    return Err(input(format!("`{name}` is not a plain file name (letters, digits, spaces and ._-()+, only; no directory)"), "files"));
                }
                let Value::String(text) = text else {
                    return Err(input(
                        format!("the file `{name}` must be given as text"),
                        "files",
                    ));
                };
                uploads.insert(name.clone(), text.clone().into_bytes());
            }
            continue;
        }
        let plain = key
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
        if !plain || key.is_empty() || key.starts_with('-') {
            return Err(input(format!("`{key}` is not an option name"), key));
        }
        match key.as_str() {
            "out" | "help" | "version" | "client" => {
                return Err(input(
                    format!("`{key}` cannot be given to the API (the answer is the response body; a client file's content goes in the options)"),
                    key,
                ))
            }
            "format" => {
                format = Some(match value {
                    Value::String(f) if f == "json" || f == "csv" => f.clone(),
                    _ => return Err(input("`format` is \"json\" (the default) or \"csv\"", key)),
                });
                continue;
            }
            _ => {}
        }
        let values: Vec<&Value> = match value {
            Value::Array(items) => items.iter().collect(),
            v => vec![v],
        };
        for v in values {
            let text = match v {
                Value::String(s) => s.clone(),
                Value::Number(n) => n.to_string(),
                Value::Bool(true) => {
                    argv.push(format!("--{key}"));
                    continue;
                }
                Value::Bool(false) => continue,
                _ => {
                    return Err(input(
                        format!("`{key}` takes text, a number, true, or a list of them"),
                        key,
                    ))
                }
            };
            if command == "exposure" && key == "record" {
                argv.push(text);
            } else {
                argv.push(format!("--{key}={text}"));
            }
        }
    }
    if command != "report" {
        argv.push(format!("--format={}", format.as_deref().unwrap_or("json")));
    } else if format.is_some() {
        return Err(input("a report is HTML; give no `format`", "format"));
    }
    Ok(CommandRequest { argv, uploads })
}

/// The form field (here: the option or upload) an error message is about: the text before its
/// first `: ` names the input (`--catalog`, an upload's name and line).
pub fn field_of(message: &str, uploads: &HashMap<String, Vec<u8>>) -> String {
    let head = message.split(": ").next().unwrap_or("");
    if let Some(flag) = head.strip_prefix("--") {
        return flag
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
            .next()
            .unwrap_or("")
            .to_string();
    }
    uploads
        .keys()
        .find(|name| head.starts_with(name.as_str()))
        .map(|n| format!("files.{n}"))
        .unwrap_or_default()
}

impl CommandRequest {
    /// Runs the command line's parser and command, sandboxed; the response's content type and
    /// body.
    pub fn run(self) -> Result<(&'static str, String), Failure> {
        let uploads = self.uploads.clone();
        let argv = self.argv.clone();
        let result = cli::files::sandboxed(self.uploads, move || run_command(&argv));
        result.map_err(|e| match e {
            CliError::Input(message) => Failure::Input {
                field: field_of(&message, &uploads),
                message,
            },
            CliError::Failure(m) => Failure::Internal(m),
        })
    }
}

/// The command's output, as its command line prints it.
pub fn run_command(argv: &[String]) -> Result<(&'static str, String), CliError> {
    let parsed = cli::Cli::try_parse_from(argv).map_err(|e| {
        let text = e.render().to_string();
        CliError::Input(text.trim_end().to_string())
    })?;
    let csv = argv.iter().any(|a| a == "--format=csv");
    let kind = if csv {
        "text/csv; charset=utf-8"
    } else {
        "application/json"
    };
    let text = match parsed.command {
        Command::Report(a) => {
            let shown = std::iter::once("cushionopt".to_string())
                .chain(argv[1..].iter().cloned())
                .collect::<Vec<_>>()
                .join(" ");
            return Ok((
                "text/html; charset=utf-8",
                cli::report_cmd::html(&a, &shown)?,
            ));
        }
        Command::Simulate(a) => {
            let out = cli::simulate_cmd::run(&a)?;
            let mut bytes = Vec::new();
            out.write_to(&mut bytes)
                .map_err(|e| CliError::Failure(e.to_string()))?;
            String::from_utf8(bytes).map_err(|e| CliError::Failure(e.to_string()))?
        }
        Command::Rank(a) => cli::rank_cmd::run(&a)?,
        Command::Optimize(a) => cli::optimize_cmd::run(&a)?,
        Command::Whatif(a) => cli::whatif_cmd::run(&a)?,
        Command::Exposure(a) => cli::exposure_cmd::run(&a)?,
        _ => return Err(CliError::Failure("not an API command".into())),
    };
    Ok((kind, text))
}
