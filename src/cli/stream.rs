//! What a command prints, and how it reaches stdout: text written whole, or a numeric CSV table
//! formatted and written batch by batch.
//!
//! A command validates everything before it returns its [`Output`]: the run either fails (and
//! nothing is written) or gives a value whose writing can fail only on I/O. A [`NumericCsv`] is
//! checked when it is made (every column the header's, all of one length, every number finite),
//! so streaming it cannot stop half-way on a bad value: a bad input still leaves stdout empty
//! (exit 2), and only a failing write (a full disk, a closed pipe) can leave part of a table.

use super::output::{csv, SampleClock};
use super::CliError;
use std::io::{self, Write};
use std::ops::Range;

/// A command's output, ready to be written.
#[derive(Debug)]
pub enum Output {
    /// Text, written as it is.
    Text(String),
    /// A numeric CSV table, formatted as it is written.
    Csv(NumericCsv),
}

impl Output {
    /// Writes the output and flushes `out`.
    pub fn write_to(&self, out: &mut dyn Write) -> io::Result<()> {
        match self {
            Output::Text(text) => out.write_all(text.as_bytes())?,
            Output::Csv(table) => table.write_to(out)?,
        }
        out.flush()
    }
}

/// Rows formatted by one thread per batch. 16 384 rows of a two-column record are about 0.5 MB:
/// two such buffers per thread (one written while the other is filled) stay in the caches and,
/// reused from batch to batch, touch no fresh page after the first batch.
const ROWS_PER_PART: usize = 16_384;

/// A CSV table of numbers (`columns[k][i]` is column k of row i), written with zmij's shortest
/// round-trip representation of each number under a header quoted as [`csv`] quotes it.
///
/// Writing formats the rows in batches into a few buffers that are reused (one part of a batch
/// per thread, in parallel), and formats batch i + 1 while batch i is written, so memory does not
/// grow with the table and the text of a million rows is never held at once.
#[derive(Debug)]
pub struct NumericCsv {
    header: Vec<String>,
    columns: Vec<Vec<f64>>,
    clock: Option<SampleClock>,
}

impl NumericCsv {
    /// A table of these columns under this header. Refused (an internal error, exit 1) unless
    /// there is one column per header cell, all of one length, and every number is finite: the
    /// checks a streamed table cannot make once its first row is out.
    pub fn new(header: Vec<String>, columns: Vec<Vec<f64>>) -> Result<NumericCsv, CliError> {
        let rows = columns.first().map_or(0, Vec::len);
        if header.len() != columns.len() || columns.iter().any(|c| c.len() != rows) {
            return Err(CliError::Failure(format!(
                "internal error: a table of {} headings and {} columns of {:?} rows; please report it with the command you ran",
                header.len(),
                columns.len(),
                columns.iter().map(Vec::len).collect::<Vec<_>>()
            )));
        }
        // In blocks on every thread: a million-row column is read in about a millisecond.
        use rayon::prelude::*;
        let finite = columns
            .iter()
            .all(|c| c.par_chunks(1 << 16).all(super::output::all_finite));
        if !finite {
            return Err(super::output::non_finite("a table"));
        }
        Ok(NumericCsv {
            header,
            columns,
            clock: None,
        })
    }

    /// The same table for a record sampled at `sample_rate_hz` whose first column is the time
    /// of row k (k/fs to rounding): the same text, the time column formatted faster where it
    /// can be ([`SampleClock`]).
    pub fn sampled(mut self, sample_rate_hz: f64) -> NumericCsv {
        self.clock = SampleClock::new(sample_rate_hz);
        self
    }

    /// The number of rows (the header aside).
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Writes the header and every row to `out` (not flushed).
    pub fn write_to(&self, out: &mut dyn Write) -> io::Result<()> {
        self.write_in_batches(out, ROWS_PER_PART)
    }

    /// [`NumericCsv::write_to`] with `rows_per_part` rows per thread and batch.
    fn write_in_batches(&self, out: &mut dyn Write, rows_per_part: usize) -> io::Result<()> {
        out.write_all(csv(&self.header, &[]).as_bytes())?;
        let rows = self.rows();
        let parts = rayon::current_num_threads().max(1);
        let batch = parts * rows_per_part.max(1);
        let mut ready: Vec<Part> = (0..parts).map(|_| Part::default()).collect();
        let mut spare: Vec<Part> = (0..parts).map(|_| Part::default()).collect();
        let mut done = batch.min(rows);
        self.format_batch(0..done, &mut ready);
        loop {
            let next = done..(done + batch).min(rows);
            // The next batch is formatted on the pool while this thread writes the ready one;
            // the scope ends when both are done.
            let written = rayon::in_place_scope(|scope| {
                for (buffer, part) in spare.iter_mut().zip(split(next.clone(), parts)) {
                    scope.spawn(move |_| self.format_rows(part, buffer));
                }
                ready.iter().try_for_each(|p| out.write_all(p.text()))
            });
            written?;
            if next.is_empty() {
                return Ok(());
            }
            std::mem::swap(&mut ready, &mut spare);
            done = next.end;
        }
    }

    /// Formats `rows` into `buffers`, one part each, in parallel.
    fn format_batch(&self, rows: Range<usize>, buffers: &mut [Part]) {
        let parts = buffers.len();
        rayon::in_place_scope(|scope| {
            for (buffer, part) in buffers.iter_mut().zip(split(rows, parts)) {
                scope.spawn(move |_| self.format_rows(part, buffer));
            }
        });
    }

    /// The text of `rows` in `part` (its earlier text dropped, its memory kept).
    fn format_rows(&self, rows: Range<usize>, part: &mut Part) {
        part.len = 0;
        let Some((first, rest)) = self.columns.split_first() else {
            return;
        };
        // A number's text is at most MAX_NUMBER bytes, one comma or newline after each.
        let room = rows.len() * self.columns.len() * (MAX_NUMBER + 1);
        if part.bytes.len() < room {
            part.bytes.resize(room, 0);
        }
        let out = &mut part.bytes[..room];
        let mut at = 0;
        let mut number = zmij::Buffer::new();
        let mut time = [0u8; 40];
        for i in rows {
            let v = first[i];
            let text = match &self.clock {
                Some(clock) => clock.format(i, v, &mut time),
                None => None,
            };
            at = put(out, at, text.unwrap_or_else(|| number.format(v).as_bytes()));
            for column in rest {
                out[at] = b',';
                at = put(out, at + 1, number.format(column[i]).as_bytes());
            }
            out[at] = b'\n';
            at += 1;
        }
        part.len = at;
    }
}

/// The longest text of an f64 in zmij's shortest form ("-2.2250738585072014e-308"), and of the
/// sample clock's times (at most 15 digits and a point).
const MAX_NUMBER: usize = 24;

/// A thread's buffer of formatted rows: `bytes[..len]` is the text. The bytes beyond stay
/// allocated (and their pages mapped) for the next batch.
#[derive(Default)]
struct Part {
    bytes: Vec<u8>,
    len: usize,
}

impl Part {
    fn text(&self) -> &[u8] {
        &self.bytes[..self.len]
    }
}

/// Copies `text` (at most 32 bytes) into `out` at `at` and returns the end: two fixed-size,
/// overlapping copies instead of a call to `memcpy` for each number (which took as long as
/// zmij's own formatting).
#[inline(always)]
fn put(out: &mut [u8], at: usize, text: &[u8]) -> usize {
    // Both ranges are N long whatever `at` and `from`, so the copy is N bytes, inlined.
    fn copy<const N: usize>(out: &mut [u8], at: usize, text: &[u8], from: usize) {
        out[at..at + N].copy_from_slice(&text[from..from + N]);
    }
    let n = text.len();
    let end = at + n;
    match n {
        16..=32 => {
            copy::<16>(out, at, text, 0);
            copy::<16>(out, end - 16, text, n - 16);
        }
        8..=15 => {
            copy::<8>(out, at, text, 0);
            copy::<8>(out, end - 8, text, n - 8);
        }
        4..=7 => {
            copy::<4>(out, at, text, 0);
            copy::<4>(out, end - 4, text, n - 4);
        }
        _ => out[at..end].copy_from_slice(text),
    }
    end
}

/// `rows` cut into `parts` consecutive ranges of nearly equal length (some empty when there
/// are fewer rows than parts).
fn split(rows: Range<usize>, parts: usize) -> impl Iterator<Item = Range<usize>> {
    let each = rows.len().div_ceil(parts.max(1));
    (0..parts).map(move |p| {
        let start = (rows.start + p * each).min(rows.end);
        start..(start + each).min(rows.end)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The formatter this module replaced (numeric_csv_with of output.rs, as it was): the
    /// header by the csv crate, then each number's zmij text, the time column through the
    /// sample clock where it applies, rows in order — run sequentially here.
    fn reference(header: &[String], columns: &[Vec<f64>], clock: Option<SampleClock>) -> Vec<u8> {
        let mut s = csv(header, &[]).into_bytes();
        let rows = columns.first().map_or(0, |c| c.len());
        let mut buffer = zmij::Buffer::new();
        let mut time = [0u8; 40];
        for i in 0..rows {
            for (k, column) in columns.iter().enumerate() {
                if k > 0 {
                    s.push(b',');
                }
                let v = column[i];
                match clock
                    .as_ref()
                    .filter(|_| k == 0)
                    .and_then(|c| c.format(i, v, &mut time))
                {
                    Some(text) => s.extend_from_slice(text),
                    None => s.extend_from_slice(buffer.format(v).as_bytes()),
                }
            }
            s.push(b'\n');
        }
        s
    }

    /// Numbers of every kind zmij writes differently: zeros of both signs, subnormals, the
    /// extremes, exact and inexact decimals, integers beyond 2^53.
    const ODD: [f64; 22] = [
        0.0,
        -0.0,
        5e-324,
        -4.9e-322,
        2.2250738585072014e-308,
        f64::MIN_POSITIVE,
        1e-300,
        -1e-300,
        1e300,
        f64::MAX,
        -f64::MAX,
        123456789.0,
        -123456789.0,
        0.1 + 0.2,
        1e-5,
        9.999e-6,
        1e16,
        9.999999999999998e15,
        1e21,
        12345678901234567890.0,
        -1.5,
        1.0 / 3.0,
    ];

    /// Columns of `rows` rows: a time column (on the grid of `rate_hz`, with some times off
    /// it) and value columns mixing the odd numbers with smooth ones.
    fn columns(rows: usize, values: usize, rate_hz: f64) -> Vec<Vec<f64>> {
        let mut time: Vec<f64> = (0..rows).map(|k| k as f64 / rate_hz).collect();
        for (j, t) in time.iter_mut().enumerate() {
            if j % 97 == 13 {
                *t = ODD[(j / 97) % ODD.len()];
            } else if j % 89 == 5 {
                // Off the grid by one ulp, and a step on another grid.
                *t = f64::from_bits(t.to_bits() + 1);
            } else if j % 83 == 7 {
                *t = j as f64 / (rate_hz * 3.0);
            }
        }
        let mut out = vec![time];
        for c in 0..values {
            out.push(
                (0..rows)
                    .map(|k| match (k + c) % 5 {
                        0 => ODD[(k * 7 + c) % ODD.len()],
                        1 => -((k as f64) * 1.37e-3).sin() * 10f64.powi((k % 40) as i32 - 20),
                        2 => (k as f64).powi(3) * 1e-290,
                        3 => -1e-310 * (k % 1000) as f64,
                        _ => (k as f64 * 0.001).exp() / 7.0,
                    })
                    .collect(),
            );
        }
        out
    }

    fn header(n: usize) -> Vec<String> {
        (0..n)
            .map(|k| match k {
                0 => "time_s".to_string(),
                // A heading the csv crate quotes.
                1 => "head, \"acceleration\"".to_string(),
                _ => format!("v{k}_m"),
            })
            .collect()
    }

    fn streamed(table: &NumericCsv, rows_per_part: usize) -> Vec<u8> {
        let mut out = Vec::new();
        table.write_in_batches(&mut out, rows_per_part).unwrap();
        out
    }

    #[test]
    fn the_streamed_csv_is_the_previous_formatter_byte_for_byte() {
        let parts = rayon::current_num_threads().max(1);
        let batch = parts * ROWS_PER_PART;
        // Empty, tiny, and around the boundaries of a part, a batch and two batches.
        let mut counts = vec![0, 1, 2, 3, 7];
        for edge in [ROWS_PER_PART, batch, 2 * batch, 3 * batch + ROWS_PER_PART] {
            counts.extend([edge - 1, edge, edge + 1]);
        }
        // Rates with a sample clock, and without one (its step is no exact decimal).
        for (rate, sampled) in [(2000.0, true), (1024.0, true), (3000.0, true), (0.0, false)] {
            let grid = if rate > 0.0 { rate } else { 2000.0 };
            for &rows in &counts {
                for values in [0, 1, 3] {
                    let cols = columns(rows, values, grid);
                    let head = header(cols.len());
                    let clock = if sampled {
                        SampleClock::new(rate)
                    } else {
                        None
                    };
                    let expected = reference(&head, &cols, clock);
                    let mut table = NumericCsv::new(head, cols).unwrap();
                    if sampled {
                        table = table.sampled(rate);
                    }
                    assert_eq!(table.clock, clock);
                    assert_eq!(streamed(&table, ROWS_PER_PART), expected, "{rows} rows");
                    // Tiny batches: every row count above crosses many of them.
                    if rows < 100 || rows == batch + 1 {
                        for per_part in [1, 2, 5] {
                            assert_eq!(streamed(&table, per_part), expected, "{rows}/{per_part}");
                        }
                    }
                    // The public path, through Output, is the same text.
                    let mut out = Vec::new();
                    Output::Csv(table).write_to(&mut out).unwrap();
                    assert_eq!(out, expected);
                }
            }
        }
    }

    #[test]
    fn the_previous_formatter_was_plain_zmij_text() {
        // The reference itself against the simplest statement of the format.
        let cols = columns(5000, 2, 2000.0);
        let head = header(3);
        let mut plain = String::from("time_s,\"head, \"\"acceleration\"\"\",v2_m\n");
        for i in 0..5000 {
            let texts: Vec<String> = cols
                .iter()
                .map(|c| zmij::Buffer::new().format(c[i]).to_string())
                .collect();
            plain.push_str(&texts.join(","));
            plain.push('\n');
        }
        assert_eq!(
            reference(&head, &cols, SampleClock::new(2000.0)),
            plain.as_bytes()
        );
        assert_eq!(reference(&head, &cols, None), plain.as_bytes());
    }

    #[test]
    fn a_table_that_cannot_be_written_whole_is_refused_before_any_byte() {
        let finite = vec![0.0, 1.0];
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = NumericCsv::new(
                vec!["t".into(), "v".into()],
                vec![finite.clone(), vec![1.0, bad]],
            )
            .unwrap_err();
            assert!(matches!(e, CliError::Failure(m) if m.contains("non-finite")));
        }
        // A short column, a missing heading.
        for (head, cols) in [
            (vec!["t", "v"], vec![finite.clone(), vec![1.0]]),
            (vec!["t"], vec![finite.clone(), finite.clone()]),
        ] {
            let head = head.into_iter().map(String::from).collect();
            assert!(matches!(
                NumericCsv::new(head, cols),
                Err(CliError::Failure(m)) if m.contains("internal error")
            ));
        }
    }

    /// A writer that takes `limit` bytes and then fails as a full disk does.
    struct Full {
        taken: Vec<u8>,
        limit: usize,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            let room = self.limit - self.taken.len();
            if room == 0 {
                return Err(io::Error::from_raw_os_error(28));
            }
            let n = room.min(buf.len());
            self.taken.extend_from_slice(&buf[..n]);
            Ok(n)
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_failing_write_stops_the_stream_with_its_error() {
        let cols = columns(100_000, 1, 2000.0);
        let table = NumericCsv::new(header(2), cols).unwrap().sampled(2000.0);
        let whole = streamed(&table, ROWS_PER_PART);
        let mut full = Full {
            taken: Vec::new(),
            limit: 1_000_000,
        };
        let e = Output::Csv(table).write_to(&mut full).unwrap_err();
        assert_eq!(e.raw_os_error(), Some(28));
        // What got out is the start of the table.
        assert_eq!(full.taken[..], whole[..1_000_000]);
    }

    #[test]
    fn put_copies_every_length_whole_and_nothing_else() {
        let text: Vec<u8> = (b'a'..=b'z').chain(b'0'..=b'9').collect();
        for n in 0..=32 {
            for at in [0, 1, 7, 40] {
                let mut out = vec![b'#'; 80];
                assert_eq!(put(&mut out, at, &text[..n]), at + n);
                let mut expected = vec![b'#'; 80];
                expected[at..at + n].copy_from_slice(&text[..n]);
                assert_eq!(out, expected, "{n} bytes at {at}");
            }
        }
    }

    #[test]
    fn split_covers_the_rows_in_order() {
        for rows in [0usize, 1, 2, 5, 16, 17] {
            for parts in [1usize, 2, 3, 8] {
                let pieces: Vec<Range<usize>> = split(10..10 + rows, parts).collect();
                assert_eq!(pieces.len(), parts);
                let flat: Vec<usize> = pieces.into_iter().flatten().collect();
                assert_eq!(flat, (10..10 + rows).collect::<Vec<_>>());
            }
        }
    }
}
