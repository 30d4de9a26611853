//! Measured accelerometer records: CSV with a `time_s` column and acceleration columns named
//! `NAME_AXIS_UNIT` (AXIS `x`, `y` or `z`; UNIT `m_s2` or `g`), e.g. `seat_z_m_s2,backrest_x_g`.
//!
//! Validation, each with its line (1-based, the header is line 1) and column:
//! * every row has as many fields as the header, every field is a finite number;
//! * time strictly increases (a duplicated or earlier time is refused);
//! * the sampling is uniform: every step within [`STEP_TOLERANCE`] (1 %) of the median step. A step
//!   of more than 1.5 median steps is reported as missing samples, any other deviation as uneven
//!   sampling; both are refused (cushionopt does not invent samples). The rate is then `(n − 1) /
//!   (t_last − t_first)` and the largest deviation is returned as data.
//!
//! Blank lines are allowed only at the end. Columns whose header gives no axis or unit are reported by
//! [`Record::missing_units`] and [`Record::missing_axes`] so that the caller can ask for them.
//! The rows are parsed in parallel, chunk by chunk.

use rayon::prelude::*;

use super::daily::HEALTH_FACTOR_HORIZONTAL;
use super::filter::ChannelWeighting;
use crate::error::{InputError, Location};
use crate::STANDARD_GRAVITY_M_S2;

/// The largest relative deviation of a time step from the median step that counts as uniform.
pub const STEP_TOLERANCE: f64 = 0.01;

/// The axis of an acceleration column (ISO 2631-1 basicentric axes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Fore-and-aft.
    X,
    /// Lateral.
    Y,
    /// Vertical.
    Z,
}

impl Axis {
    /// Parses `x`, `y` or `z` (case-insensitive).
    pub fn parse(text: &str) -> Option<Axis> {
        match text.trim().to_ascii_lowercase().as_str() {
            "x" => Some(Axis::X),
            "y" => Some(Axis::Y),
            "z" => Some(Axis::Z),
            _ => None,
        }
    }

    /// `x`, `y`, `z`.
    pub fn name(&self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }
}

/// The unit of an acceleration column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    /// m/s², written `m_s2` (also accepted: `m/s2`, `m/s^2`, `m/s²`).
    MetresPerSecondSquared,
    /// Standard gravity, 9.80665 m/s².
    G,
}

impl Unit {
    /// Parses a unit name.
    pub fn parse(text: &str) -> Option<Unit> {
        match text.trim().to_ascii_lowercase().as_str() {
            "m_s2" | "m/s2" | "m/s^2" | "m/s²" | "ms2" => Some(Unit::MetresPerSecondSquared),
            "g" => Some(Unit::G),
            _ => None,
        }
    }

    /// The factor to m/s².
    pub fn to_si(&self) -> f64 {
        match self {
            Unit::MetresPerSecondSquared => 1.0,
            Unit::G => STANDARD_GRAVITY_M_S2,
        }
    }

    /// `m_s2` or `g`.
    pub fn name(&self) -> &'static str {
        match self {
            Unit::MetresPerSecondSquared => "m_s2",
            Unit::G => "g",
        }
    }
}

/// An acceleration column's header, split into its parts.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnHeader {
    /// As written.
    pub header: String,
    /// 1-based column number in the file.
    pub column: usize,
    /// The name without axis and unit (`seat`).
    pub name: String,
    /// The axis, when the header gives one.
    pub axis: Option<Axis>,
    /// The unit, when the header gives one.
    pub unit: Option<Unit>,
}

impl ColumnHeader {
    /// Splits `NAME_AXIS_UNIT`, `NAME_AXIS`, `NAME_UNIT` or `NAME`.
    pub fn parse(header: &str, column: usize) -> ColumnHeader {
        let mut rest = header.trim();
        let mut unit = None;
        for (suffix, u) in [("_m_s2", Unit::MetresPerSecondSquared), ("_g", Unit::G)] {
            if rest.len() > suffix.len() && rest.to_ascii_lowercase().ends_with(suffix) {
                unit = Some(u);
                rest = &rest[..rest.len() - suffix.len()];
                break;
            }
        }
        let mut axis = None;
        if rest.len() > 2 && rest.as_bytes()[rest.len() - 2] == b'_' {
            if let Some(a) = Axis::parse(&rest[rest.len() - 1..]) {
                axis = Some(a);
                rest = &rest[..rest.len() - 2];
            }
        }
        ColumnHeader {
            header: header.trim().to_string(),
            column,
            name: rest.to_string(),
            axis,
            unit,
        }
    }
}

/// A validated record: uniformly sampled columns in their own units.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Where it came from (a path), for messages.
    pub source: String,
    /// The acceleration columns' headers.
    pub columns: Vec<ColumnHeader>,
    /// The values, `values[c][i]` for column c and row i, in the column's unit.
    pub values: Vec<Vec<f64>>,
    /// The first time (s).
    pub start_time_s: f64,
    /// The rate (Hz).
    pub sample_rate_hz: f64,
    /// The largest relative deviation of a step from the median step (within [`STEP_TOLERANCE`]).
    pub max_step_deviation: f64,
    /// Samples per column (kept when [`Record::take_channels`] moves the values out).
    pub samples: usize,
}

/// A column ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Name without axis and unit.
    pub name: String,
    /// Its axis.
    pub axis: Axis,
    /// The weighting for that axis (see [`weighting_for`]).
    pub weighting: ChannelWeighting,
    /// ISO 2631-1 §7.2.3 health factor k (1.4 for seat x and y, 1 otherwise).
    pub health_factor: f64,
    /// Acceleration (m/s²).
    pub values_m_s2: Vec<f64>,
}

/// The weighting ISO 2631-1 Table 1 gives a seated person's axis: z → Wk, x and y → Wd, and the
/// seat-back x axis → Wc (a column named `back…`, such as `backrest`).
pub fn weighting_for(name: &str, axis: Axis) -> ChannelWeighting {
    match axis {
        Axis::Z => ChannelWeighting::Wk,
        Axis::X if name.to_ascii_lowercase().starts_with("back") => ChannelWeighting::Wc,
        Axis::X | Axis::Y => ChannelWeighting::Wd,
    }
}

/// What went wrong in one chunk of rows: local line (0-based within the chunk) and the kind.
enum RowError {
    Fields {
        line: usize,
        found: usize,
    },
    Number {
        line: usize,
        field: usize,
        text: String,
    },
    BlankInside {
        line: usize,
    },
}

struct Chunk {
    lines: usize,
    rows: usize,
    first_blank: Option<usize>,
    error: Option<RowError>,
}

/// Powers of ten exactly representable in an f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A decimal number, correctly rounded: Clinger's fast path (a mantissa of at most 2^53 times an
/// exactly representable power of ten is one correctly rounded operation) for the ordinary numbers
/// of a logger's CSV, and the standard library's parser for everything else (long mantissas, large
/// exponents, `nan`, `inf`, malformed text). `None` when the text is not a number at all.
fn parse_number(field: &[u8]) -> Option<f64> {
    let s = field.trim_ascii();
    match fast_number(s) {
        Some((v, used)) if used == s.len() => Some(v),
        _ => std::str::from_utf8(s).ok()?.parse::<f64>().ok(),
    }
}

/// Eight ASCII digits `s[..8]` as their value, or `None` if any byte is not a digit (eight at once:
/// the SWAR method of Lemire's fast_float; `s[0]` is the most significant digit).
#[inline]
fn eight_digits(s: &[u8]) -> Option<u64> {
    let v = u64::from_le_bytes(s.get(..8)?.try_into().ok()?);
    if (v.wrapping_add(0x4646_4646_4646_4646) | v.wrapping_sub(0x3030_3030_3030_3030))
        & 0x8080_8080_8080_8080
        != 0
    {
        return None;
    }
    let mut x = v.wrapping_sub(0x3030_3030_3030_3030);
    x = x.wrapping_mul(10).wrapping_add(x >> 8);
    x = (x & 0x0000_00FF_0000_00FF)
        .wrapping_mul(100 + (1_000_000 << 32))
        .wrapping_add(((x >> 16) & 0x0000_00FF_0000_00FF).wrapping_mul(1 + (10_000 << 32)))
        >> 32;
    Some(x & 0xFFFF_FFFF)
}

/// Digits from `s[i]` on, accumulated into `mantissa` (wrapping: the caller refuses more than 19
/// digits, where it could): the new position.
#[inline]
fn digits(s: &[u8], mut i: usize, mantissa: &mut u64) -> usize {
    while let Some(d8) = eight_digits(&s[i..]) {
        *mantissa = mantissa.wrapping_mul(100_000_000).wrapping_add(d8);
        i += 8;
    }
    while let Some(&c) = s.get(i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        *mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    i
}

/// The fast path of [`parse_number`] on a prefix of `s`: the value and the bytes it took, or `None`
/// where the fast path does not apply (the caller then falls back to the standard library).
fn fast_number(s: &[u8]) -> Option<(f64, usize)> {
    let (mut i, negative) = match s.first() {
        Some(b'-') => (1, true),
        Some(b'+') => (1, false),
        _ => (0, false),
    };
    let mut mantissa = 0u64;
    let start = i;
    i = digits(s, i, &mut mantissa);
    let mut count = i - start;
    let mut exp10 = 0i32;
    if s.get(i) == Some(&b'.') {
        let fraction = i + 1;
        i = digits(s, fraction, &mut mantissa);
        count += i - fraction;
        exp10 = -((i - fraction) as i32);
    }
    // At most 19 digits cannot have wrapped (10^19 < 2^64).
    if count == 0 || count > 19 {
        return None;
    }
    if i < s.len() && (s[i] == b'e' || s[i] == b'E') {
        i += 1;
        let sign = match s.get(i) {
            Some(b'-') => {
                i += 1;
                -1
            }
            Some(b'+') => {
                i += 1;
                1
            }
            _ => 1,
        };
        let (mut e, mut n) = (0i32, 0usize);
        while i < s.len() && s[i].is_ascii_digit() {
            if n == 4 {
                return None;
            }
            e = e * 10 + i32::from(s[i] - b'0');
            n += 1;
            i += 1;
        }
        if n == 0 {
            return None;
        }
        exp10 += sign * e;
    }
    if mantissa > (1u64 << 53) || exp10.unsigned_abs() as usize >= POW10.len() {
        return None;
    }
    let m = mantissa as f64;
    let v = if exp10 >= 0 {
        m * POW10[exp10 as usize]
    } else {
        m / POW10[(-exp10) as usize]
    };
    Some((if negative { -v } else { v }, i))
}

/// Parses the rows of one chunk into `columns[k][row]` (one slice per field, as long as the chunk
/// has lines).
fn parse_chunk(bytes: &[u8], fields: usize, columns: &mut [&mut [f64]]) -> Chunk {
    let (mut lines, mut rows, mut first_blank) = (0usize, 0usize, None);
    let mut pos = 0;
    while pos < bytes.len() {
        let local = lines;
        lines += 1;
        let end = memchr::memchr(b'\n', &bytes[pos..]).map_or(bytes.len(), |k| pos + k);
        let mut line = &bytes[pos..end];
        pos = end + 1;
        if let Some(stripped) = line.strip_suffix(b"\r") {
            line = stripped;
        }
        if line.trim_ascii().is_empty() {
            first_blank.get_or_insert(local);
            continue;
        }
        if let Some(b) = first_blank {
            let error = Some(RowError::BlankInside { line: b });
            return Chunk {
                lines,
                rows,
                first_blank,
                error,
            };
        }
        let (mut count, mut start) = (0usize, 0usize);
        loop {
            // The fast path reads the number and lands on the comma; anything else (spaces, `nan`,
            // long mantissas) is cut at the comma and parsed in full.
            let fast = fast_number(&line[start..])
                .filter(|(_, used)| matches!(line.get(start + used), None | Some(b',')));
            let stop = match fast {
                Some((_, used)) => start + used,
                None => memchr::memchr(b',', &line[start..]).map_or(line.len(), |k| start + k),
            };
            if count < fields {
                let value = match fast {
                    Some((v, _)) => Some(v),
                    None => parse_number(&line[start..stop]),
                };
                match value {
                    Some(v) if v.is_finite() => columns[count][rows] = v,
                    _ => {
                        let error = Some(RowError::Number {
                            line: local,
                            field: count,
                            text: String::from_utf8_lossy(line[start..stop].trim_ascii())
                                .into_owned(),
                        });
                        return Chunk {
                            lines,
                            rows,
                            first_blank,
                            error,
                        };
                    }
                }
            }
            count += 1;
            if stop == line.len() {
                break;
            }
            start = stop + 1;
        }
        if count != fields {
            let error = Some(RowError::Fields {
                line: local,
                found: count,
            });
            return Chunk {
                lines,
                rows,
                first_blank,
                error,
            };
        }
        rows += 1;
    }
    Chunk {
        lines,
        rows,
        first_blank,
        error: None,
    }
}

/// `bytes` split after newlines into about `n` pieces.
fn split_chunks(bytes: &[u8], n: usize) -> Vec<&[u8]> {
    let target = (bytes.len() / n.max(1)).max(1 << 16);
    let mut out = Vec::new();
    let mut start = 0;
    while start < bytes.len() {
        let end = (start + target).min(bytes.len());
        let end = match memchr::memchr(b'\n', &bytes[end - 1..]) {
            Some(k) => end + k,
            None => bytes.len(),
        };
        out.push(&bytes[start..end]);
        start = end;
    }
    out
}

/// The header's column names (`time_s` first) and the acceleration columns they declare;
/// refused when the header is not UTF-8, the first column is not `time_s`, no acceleration
/// follows, or a name is empty or repeated.
fn header_columns<'a>(
    header_bytes: &'a [u8],
    source: &str,
) -> Result<(Vec<&'a str>, Vec<ColumnHeader>), InputError> {
    let at = |line: usize| Location::new(source).line(line);
    let header_line = std::str::from_utf8(header_bytes).map_err(|e| {
        InputError::new(format!(
            "the header is not UTF-8 text (byte {} of line 1)",
            e.valid_up_to() + 1
        ))
        .at(at(1))
        .hint("save the record as plain UTF-8 (or ASCII) text")
    })?;
    let names: Vec<&str> = header_line
        .strip_suffix('\r')
        .unwrap_or(header_line)
        .split(',')
        .map(str::trim)
        .collect();
    if names.first().copied() != Some("time_s") {
        return Err(InputError::new(format!(
            "the first column is `{}`, not `time_s`",
            names.first().copied().unwrap_or("")
        ))
        .at(at(1).field(names.first().copied().unwrap_or("").to_string()))
        .hint("a record's first column is the time in seconds, named `time_s`, then one column per acceleration named NAME_AXIS_UNIT, e.g. `time_s,seat_z_m_s2`"));
    }
    if names.len() < 2 {
        return Err(InputError::new("the record has a time column and no acceleration")
            .at(at(1))
            .hint("add one or more columns named NAME_AXIS_UNIT, e.g. `seat_z_m_s2` or `backrest_x_g`"));
    }
    let mut columns = Vec::new();
    for (k, name) in names.iter().enumerate().skip(1) {
        if name.is_empty() {
            return Err(InputError::new(format!("column {} has no name", k + 1))
                .at(at(1))
                .hint("name every column, e.g. `seat_z_m_s2`"));
        }
        if names[..k].contains(name) {
            return Err(InputError::new(format!("column `{name}` appears twice"))
                .at(at(1).field(name.to_string()))
                .hint("give every column its own name"));
        }
        columns.push(ColumnHeader::parse(name, k + 1));
    }
    Ok((names, columns))
}

/// The rows' values column by column (the time first), read in parallel chunks, and how many
/// rows there are; refused at the line of the first row that is not one, and when there are
/// fewer than two.
fn row_values(
    body: &[u8],
    names: &[&str],
    source: &str,
) -> Result<(Vec<Vec<f64>>, usize), InputError> {
    let at = |line: usize| Location::new(source).line(line);
    let fields = names.len();
    let pieces = split_chunks(body, 4 * rayon::current_num_threads());
    // Each chunk writes its rows straight into the columns, at the offset of its first line
    // (blank lines are allowed only at the end, so line and row offsets agree).
    let line_counts: Vec<usize> = pieces
        .par_iter()
        .map(|p| memchr::memchr_iter(b'\n', p).count() + usize::from(!p.ends_with(b"\n")))
        .collect();
    let total_lines: usize = line_counts.iter().sum();
    let mut all_columns = vec![vec![0.0f64; total_lines]; fields];
    let mut per_chunk: Vec<Vec<&mut [f64]>> = (0..pieces.len()).map(|_| Vec::new()).collect();
    for column in all_columns.iter_mut() {
        let mut rest: &mut [f64] = column;
        for (k, &count) in line_counts.iter().enumerate() {
            let (head, tail) = rest.split_at_mut(count);
            per_chunk[k].push(head);
            rest = tail;
        }
    }
    let chunks: Vec<Chunk> = pieces
        .par_iter()
        .zip(per_chunk.par_iter_mut())
        .map(|(p, cols)| parse_chunk(p, fields, cols))
        .collect();
    drop(per_chunk);
    // Line of the first row of each chunk (the header is line 1).
    let mut first_line = Vec::with_capacity(chunks.len());
    let mut line = 2;
    for c in &chunks {
        first_line.push(line);
        line += c.lines;
    }
    let mut seen_blank: Option<usize> = None;
    for (c, start) in chunks.iter().zip(&first_line) {
        if let (Some(blank), true) = (seen_blank, c.rows > 0) {
            return Err(blank_error(at(blank)));
        }
        if let Some(e) = &c.error {
            return Err(row_error(e, *start, names, source));
        }
        if seen_blank.is_none() {
            seen_blank = c.first_blank.map(|b| start + b);
        }
    }
    let n: usize = chunks.iter().map(|c| c.rows).sum();
    if n < 2 {
        return Err(
            InputError::new(format!("the record has {n} rows of samples"))
                .at(Location::new(source))
                .hint("a record needs two or more samples (rows after the header)"),
        );
    }
    // Rows are lines 2, 3, … (blank lines only at the end).
    for column in all_columns.iter_mut() {
        column.truncate(n);
    }
    Ok((all_columns, n))
}

/// The refusal of a chunk's bad row `e`, at its line in the file (the chunk's first row is
/// line `start`).
fn row_error(e: &RowError, start: usize, names: &[&str], source: &str) -> InputError {
    let at = |line: usize| Location::new(source).line(line);
    let fields = names.len();
    match e {
        RowError::Fields { line, found } => InputError::new(format!(
            "this row has {found} fields, the header {fields}"
        ))
        .at(at(start + line))
        .hint("every row needs a time and one value per acceleration column, separated by commas"),
        RowError::Number { line, field, text } => InputError::new(format!(
            "`{text}` in column {} is not a finite number",
            field + 1
        ))
        .at(at(start + line).field(names[*field].to_string()))
        .hint(if *field == 0 {
            "give the time of every sample in seconds".to_string()
        } else {
            "every sample needs a finite value; cushionopt does not interpolate over missing or NaN samples: fill them or cut the record".to_string()
        }),
        RowError::BlankInside { line } => blank_error(at(start + line)),
    }
}

/// The median time step of a record, s; refused where the time does not increase from row to
/// row.
fn median_step(time: &[f64], source: &str) -> Result<f64, InputError> {
    let at = |line: usize| Location::new(source).line(line);
    let n = time.len();
    let mut sorted = Vec::with_capacity(n - 1);
    for i in 1..n {
        let dt = time[i] - time[i - 1];
        if dt <= 0.0 {
            let what = if dt == 0.0 {
                "repeats"
            } else {
                "goes back from"
            };
            return Err(InputError::new(format!(
                "time {} {what} {} at line {}: time must increase from row to row",
                time[i],
                time[i - 1],
                i + 1
            ))
            .at(at(i + 2).field("time_s"))
            .hint(if dt == 0.0 {
                "remove the duplicated row"
            } else {
                "sort the rows by time, or split the record where the clock was reset"
            }));
        }
        sorted.push(dt);
    }
    let mid = sorted.len() / 2;
    let median = *sorted.select_nth_unstable_by(mid, f64::total_cmp).1;
    Ok(median)
}

/// The largest relative deviation of a time step from the `median`; refused where a step is
/// off by more than [`STEP_TOLERANCE`] (samples missing, or uneven sampling).
fn worst_step_deviation(time: &[f64], median: f64, source: &str) -> Result<f64, InputError> {
    let at = |line: usize| Location::new(source).line(line);
    let mut worst = 0.0f64;
    for (i, pair) in time.windows(2).enumerate() {
        let dt = pair[1] - pair[0];
        let deviation = (dt - median).abs() / median;
        if deviation > STEP_TOLERANCE {
            let location = at(i + 3).field("time_s");
            return Err(if dt > 1.5 * median {
                InputError::new(format!(
                    "samples are missing: a gap of {dt} s between {} and {} (lines {} and {}), where the record steps by {median} s",
                    time[i], time[i + 1], i + 2, i + 3
                ))
                .at(location)
                .hint("cushionopt needs a uniformly sampled record: fill the gap, or split the record at it and evaluate the parts")
            } else {
                InputError::new(format!(
                    "uneven sampling: a step of {dt} s between {} and {} (lines {} and {}), {:.1} % from the record's {median} s",
                    time[i], time[i + 1], i + 2, i + 3, 100.0 * deviation
                ))
                .at(location)
                .hint(format!("every step must be within {} % of the others: resample the record uniformly, or write the time with more digits", 100.0 * STEP_TOLERANCE))
            });
        }
        worst = worst.max(deviation);
    }
    Ok(worst)
}

impl Record {
    /// Parses and validates a record's text (see the module docs).
    pub fn parse(text: &str, source: &str) -> Result<Record, InputError> {
        Record::parse_bytes(text.as_bytes(), source)
    }

    /// [`Record::parse`] of a file's bytes as read (or mapped): the header must be UTF-8; the rows
    /// are read as ASCII numbers, and a field that is not one (whatever its bytes) is refused
    /// with its line and column.
    pub fn parse_bytes(bytes: &[u8], source: &str) -> Result<Record, InputError> {
        let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        let (header_bytes, body) = match memchr::memchr(b'\n', bytes) {
            Some(i) => (&bytes[..i], &bytes[i + 1..]),
            None => (bytes, &[][..]),
        };
        let (names, columns) = header_columns(header_bytes, source)?;
        let (mut all_columns, n) = row_values(body, &names, source)?;
        let time = all_columns.remove(0);
        let values = all_columns;
        let median = median_step(&time, source)?;
        let worst = worst_step_deviation(&time, median, source)?;
        let rate = (n - 1) as f64 / (time[n - 1] - time[0]);
        if rate.is_nan() || rate > crate::model::ranges::MAX_RECORD_RATE_HZ {
            return Err(InputError::new(format!(
                "the record steps by {median} s ({} Hz), faster than the {} Hz cushionopt evaluates",
                crate::units::significant(rate, 4),
                crate::units::significant(crate::model::ranges::MAX_RECORD_RATE_HZ, 4)
            ))
            .at(Location::new(source).line(3).field("time_s"))
            .hint("check the unit of the time column (seconds), or resample the record to at most 1 MHz (ISO 2631-1 needs 400 Hz for its full band)"));
        }
        Ok(Record {
            source: source.to_string(),
            columns,
            values,
            start_time_s: time[0],
            sample_rate_hz: rate,
            max_step_deviation: worst,
            samples: n,
        })
    }

    /// Samples per column.
    pub fn len(&self) -> usize {
        self.samples
    }

    /// Whether the record has no samples (never, once parsed).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The columns whose header names no unit.
    pub fn missing_units(&self) -> Vec<&ColumnHeader> {
        self.columns.iter().filter(|c| c.unit.is_none()).collect()
    }

    /// The columns whose header names no axis.
    pub fn missing_axes(&self) -> Vec<&ColumnHeader> {
        self.columns.iter().filter(|c| c.axis.is_none()).collect()
    }

    /// The channels in m/s², with `unit` for columns without one and `axes[k]` for the k-th column
    /// without an axis (a single axis serves them all). The header's own unit and axis win.
    pub fn channels(&self, unit: Option<Unit>, axes: &[Axis]) -> Result<Vec<Channel>, InputError> {
        self.clone().take_channels(unit, axes)
    }

    /// [`Record::channels`], moving the values out of the record (converted in place); the record
    /// keeps its description and [`Record::samples`].
    pub fn take_channels(
        &mut self,
        unit: Option<Unit>,
        axes: &[Axis],
    ) -> Result<Vec<Channel>, InputError> {
        let mut without_axis = 0;
        let mut resolved = Vec::with_capacity(self.columns.len());
        for c in &self.columns {
            let u = c.unit.or(unit).ok_or_else(|| {
                InputError::new(format!("column `{}` names no unit", c.header))
                    .at(Location::new(&self.source).line(1).field(c.header.clone()))
                    .hint("name it NAME_AXIS_UNIT with UNIT m_s2 or g, or state the unit")
            })?;
            let axis = match c.axis {
                Some(a) => a,
                None => {
                    let a = if axes.len() == 1 {
                        axes.first()
                    } else {
                        axes.get(without_axis)
                    };
                    without_axis += 1;
                    *a.ok_or_else(|| {
                        InputError::new(format!("column `{}` names no axis", c.header))
                            .at(Location::new(&self.source).line(1).field(c.header.clone()))
                            .hint("name it NAME_AXIS_UNIT with AXIS x, y or z, or state the axis")
                    })?
                }
            };
            resolved.push((u, axis));
        }
        let values = std::mem::take(&mut self.values);
        Ok(self
            .columns
            .iter()
            .zip(values)
            .zip(resolved)
            .map(|((c, mut v), (u, axis))| {
                let k = u.to_si();
                if k != 1.0 {
                    v.iter_mut().for_each(|x| *x *= k);
                }
                let weighting = weighting_for(&c.name, axis);
                Channel {
                    name: c.name.clone(),
                    axis,
                    weighting,
                    health_factor: match axis {
                        Axis::X | Axis::Y if weighting != ChannelWeighting::Wc => {
                            HEALTH_FACTOR_HORIZONTAL
                        }
                        _ => 1.0,
                    },
                    values_m_s2: v,
                }
            })
            .collect())
    }
}

fn blank_error(location: Location) -> InputError {
    InputError::new("an empty line among the samples")
        .at(location)
        .hint("remove the empty line; if samples are missing there, fill them or split the record")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> InputError {
        Record::parse(text, "r.csv").unwrap_err()
    }

    #[test]
    fn headers_split_into_name_axis_unit() {
        let h = ColumnHeader::parse("seat_z_m_s2", 2);
        assert_eq!(
            (h.name.as_str(), h.axis, h.unit),
            ("seat", Some(Axis::Z), Some(Unit::MetresPerSecondSquared))
        );
        let h = ColumnHeader::parse("backrest_x_g", 3);
        assert_eq!(
            (h.name.as_str(), h.axis, h.unit),
            ("backrest", Some(Axis::X), Some(Unit::G))
        );
        let h = ColumnHeader::parse("seat_pad_y", 2);
        assert_eq!(
            (h.name.as_str(), h.axis, h.unit),
            ("seat_pad", Some(Axis::Y), None)
        );
        let h = ColumnHeader::parse("accel", 2);
        assert_eq!((h.name.as_str(), h.axis, h.unit), ("accel", None, None));
        assert_eq!(weighting_for("backrest", Axis::X), ChannelWeighting::Wc);
        assert_eq!(weighting_for("seat", Axis::X), ChannelWeighting::Wd);
        assert_eq!(weighting_for("seat", Axis::Z), ChannelWeighting::Wk);
    }

    #[test]
    fn a_good_record_and_its_rate() {
        let mut text = String::from("time_s,seat_z_g,seat_x_m_s2\n");
        for i in 0..500 {
            text.push_str(&format!(
                "{},{},{}\n",
                10.0 + i as f64 * 0.004,
                0.5,
                i as f64
            ));
        }
        text.push('\n');
        let r = Record::parse(&text, "r.csv").unwrap();
        assert_eq!(r.len(), 500);
        assert!((r.sample_rate_hz - 250.0).abs() < 1e-9);
        assert_eq!(r.start_time_s, 10.0);
        let ch = r.channels(None, &[]).unwrap();
        assert!((ch[0].values_m_s2[3] - 0.5 * 9.80665).abs() < 1e-12);
        assert_eq!(ch[1].values_m_s2[7], 7.0);
        assert_eq!(ch[1].health_factor, 1.4);
    }

    #[test]
    fn row_and_column_of_each_fault() {
        let e = err("time_s,seat_z_m_s2\n0,1\n0.01,nan\n0.02,1\n");
        assert_eq!(e.location.as_ref().unwrap().line, Some(3));
        assert_eq!(
            e.location.as_ref().unwrap().field.as_deref(),
            Some("seat_z_m_s2")
        );
        let e = err("time_s,seat_z_m_s2\n0,1\n0.01,2\n0.01,1\n");
        assert!(e.message.contains("repeats"), "{e}");
        assert_eq!(e.location.as_ref().unwrap().line, Some(4));
        let e = err("time_s,seat_z_m_s2\n0,1\n0.02,2\n0.01,1\n");
        assert!(e.message.contains("goes back"), "{e}");
        let e = err("time_s,seat_z_m_s2\n0,1\n0.01,2\n0.04,1\n0.05,1\n");
        assert!(e.message.contains("missing"), "{e}");
        assert_eq!(e.location.as_ref().unwrap().line, Some(4));
        let e = err("time_s,seat_z_m_s2\n0,1\n0.01,2\n0.0105,1\n0.0205,1\n0.0305,1\n");
        assert!(e.message.contains("uneven"), "{e}");
        let e = err("time_s,seat_z_m_s2\n0,1\n0.01\n");
        assert!(e.message.contains("1 fields"), "{e}");
        let e = err("t,seat_z_m_s2\n0,1\n");
        assert!(e.message.contains("time_s"), "{e}");
        let e = err("time_s,a_z_g\n0,1\n\n0.01,1\n");
        assert!(e.message.contains("empty line"), "{e}");
        assert_eq!(e.location.as_ref().unwrap().line, Some(3));
    }

    #[test]
    fn missing_units_and_axes_are_reported() {
        let r = Record::parse("time_s,seat,back_x\n0,1,2\n0.5,1,2\n", "r.csv").unwrap();
        assert_eq!(r.missing_units().len(), 2);
        assert_eq!(r.missing_axes().len(), 1);
        assert!(r.channels(None, &[Axis::Z]).is_err());
        let ch = r.channels(Some(Unit::G), &[Axis::Z]).unwrap();
        assert_eq!(ch[0].weighting, ChannelWeighting::Wk);
        assert_eq!(ch[1].weighting, ChannelWeighting::Wc);
        assert!(r.channels(Some(Unit::G), &[]).is_err());
    }

    #[test]
    fn numbers_parse_exactly_as_the_standard_library_does() {
        for text in [
            "0",
            "-0",
            "1",
            "+2.5",
            "0.001",
            "-1.234567e-3",
            "9.80665",
            "1e22",
            "1e23",
            "123456789.123456789",
            "0.30000000000000004",
            "4.9e-324",
            "1.7976931348623157e308",
            "  3.25 ",
            "1E5",
            "2.",
            ".5",
            "00012.5000",
            "-9.999999999999999e21",
        ] {
            let expected: f64 = text.trim().parse().unwrap();
            let got = parse_number(text.as_bytes()).unwrap();
            assert_eq!(got.to_bits(), expected.to_bits(), "{text}");
        }
        // Every 9-significant-digit value of a sweep, as np.savetxt's %.9g writes them.
        let mut x = 1.234_567_89e-7;
        while x < 1e7 {
            for v in [x, -x] {
                let text = format!("{v:e}");
                let expected: f64 = text.parse().unwrap();
                assert_eq!(
                    parse_number(text.as_bytes()).unwrap().to_bits(),
                    expected.to_bits()
                );
            }
            x *= 1.000_37;
        }
        for bad in ["", "-", "abc", "1.2.3", "1e", "0x10", "1,5"] {
            assert!(parse_number(bad.as_bytes()).is_none(), "{bad}");
        }
        assert!(parse_number(b"nan").unwrap().is_nan());
        assert!(parse_number(b"inf").unwrap().is_infinite());
    }

    #[test]
    fn the_eight_digit_fast_path_parses_as_the_standard_library_does() {
        // The formats loggers and np.savetxt write (%.6f, %.9g, %.17g, %e), with digit runs of
        // every length around the eight-at-once step (7, 8, 9, 16, 17, 19, 20 digits), against
        // str::parse to the bit; a simple generator, no crate.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut texts: Vec<String> = [
            "12345678",
            "123456789",
            "1234567.8",
            "0.12345678",
            "0.123456789",
            "-0.00000000",
            "99999999.99999999",
            "1234567890123456789",
            "12345678901234567890",
            "0.1234567890123456789",
            "1.2345678e-05",
            "00000000.00000001",
            "4503599627370497",
            "9007199254740993",
            "12345678.",
            ".12345678",
            "1234567a",
            "12345678a",
            "1.23456789x",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for _ in 0..20_000 {
            let bits = next();
            let magnitude = 10f64.powi((bits % 13) as i32 - 6);
            let v = (bits >> 11) as f64 / (1u64 << 53) as f64
                * magnitude
                * if bits & 1 == 1 { -1.0 } else { 1.0 };
            texts.push(format!("{v:.6}"));
            texts.push(format!("{v:.9e}"));
            texts.push(format!("{v}"));
            texts.push(format!("{:.*}", (bits % 20) as usize, v));
        }
        for text in &texts {
            let expected = text.parse::<f64>().ok();
            let got = parse_number(text.as_bytes());
            assert_eq!(got.map(f64::to_bits), expected.map(f64::to_bits), "{text}");
        }
    }

    #[test]
    fn bytes_that_are_not_numbers_are_refused_with_their_line() {
        let e =
            Record::parse_bytes(b"time_s,seat_z_m_s2\n0,1\n0.5,\xff1\n1,1\n", "r.csv").unwrap_err();
        let location = e.location.clone().unwrap();
        assert_eq!(
            (location.line, location.field.as_deref()),
            (Some(3), Some("seat_z_m_s2"))
        );
        let e = Record::parse_bytes(b"time_s,seat_\xff\n0,1\n", "r.csv").unwrap_err();
        assert!(e.message.contains("UTF-8"), "{e}");
        // The byte-order mark is skipped.
        let r = Record::parse_bytes(b"\xEF\xBB\xBFtime_s,seat_z_m_s2\n0,1\n0.5,2\n", "r.csv");
        assert_eq!(r.unwrap().values[0], vec![1.0, 2.0]);
    }

    #[test]
    fn chunked_parsing_keeps_line_numbers() {
        // Large enough for several chunks; the bad value is deep inside.
        let mut text = String::from("time_s,seat_z_m_s2\n");
        for i in 0..60_000 {
            let v = if i == 45_678 {
                "x".to_string()
            } else {
                "0.25".to_string()
            };
            text.push_str(&format!("{},{v}\n", i as f64 * 0.001));
        }
        let e = err(&text);
        assert_eq!(e.location.unwrap().line, Some(45_678 + 2));
    }
}
