//! Writing output files whole or not at all.

use super::CliError;
use cushionopt::error::{InputError, Location};
use std::io::Write;
use std::path::Path;

/// Writes `content` to `path` through a temporary file in the same directory and a rename, so a
/// failure never leaves a partial file. An unwritable place is bad input (exit 2).
pub fn write_whole(path: &str, content: &str, flag: &str) -> Result<(), CliError> {
    let bad = |why: String| -> CliError {
        InputError::new(format!("cannot write `{path}`: {why}"))
            .at(Location::new(flag))
            .hint("give a path in an existing directory you can write to")
            .into()
    };
    let target = Path::new(path);
    if path.is_empty() || target.is_dir() {
        return Err(bad("it is a directory, or empty".into()));
    }
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => Path::new(".").to_path_buf(),
    };
    if !dir.is_dir() {
        return Err(bad(format!(
            "the directory `{}` does not exist",
            dir.display()
        )));
    }
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temporary = dir.join(format!(".{name}.{}.partial", std::process::id()));
    let result = std::fs::File::create(&temporary)
        .and_then(|mut f| f.write_all(content.as_bytes()).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&temporary, target));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&temporary);
        return Err(bad(e.to_string()));
    }
    Ok(())
}
