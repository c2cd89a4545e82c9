//! Streaming CSV output of a simulation: a header, then one row per sample, each row written
//! whole and flushed so that a run that fails (or is killed) leaves every row computed so far
//! complete and readable.
//!
//! Numbers are written in Rust's shortest round-trip form (`format!("{}", x)`: `0.01`,
//! `393.78638170141573`, `2.77e-5` as `0.0000277`, ...), so that parsing a cell gives back the
//! exact `f64`. Non-finite values are written as `NaN`, `inf`, `-inf`.
//!
//! [`CsvWriter`] is the format; [`SimCsv`] is an [`Observer`] of
//! [`appell::simulation::simulate`] writing the columns of `mta simulate`:
//! `t`, `q.<name>` for every coordinate ([`Model::q_names`]), `v.<name>` for every joint
//! velocity ([`Model::u_names`]), `energy` (kinetic plus gravitational potential).
//!
//! This lives in the command-line package, not in `appell`: the core does not write files.
//!
//! ```
//! use mta::csv_out::CsvWriter;
//! let mut out = Vec::new();
//! let mut w = CsvWriter::new(&mut out, ["t", "x"]).unwrap();
//! w.write_row(&[0.0, 1.5]).unwrap();
//! w.write_row(&[0.01, -2e-20]).unwrap();
//! drop(w);
//! assert_eq!(String::from_utf8(out).unwrap(), "t,x\n0,1.5\n0.01,-0.00000000000000000002\n");
//! ```

use std::fmt::Write as _;
use std::io::{self, BufWriter, Write};
use std::ops::ControlFlow;

use appell::dynamics::{kinetic_energy, potential_energy};
use appell::simulation::Observer;
use appell::{Model, Workspace};

/// A CSV file written row by row through a [`BufWriter`], flushed every `flush_every` rows
/// (default: every row), on [`flush`](Self::flush), on [`finish`](Self::finish) and on drop.
///
/// Each row is formatted into a line buffer first and handed to the buffered writer with one
/// `write_all`, so a flushed file never ends in the middle of a line (short of an I/O error
/// during that very write).
#[derive(Debug)]
pub struct CsvWriter<W: Write> {
    out: BufWriter<W>,
    columns: usize,
    line: String,
    flush_every: usize,
    pending: usize,
    rows: usize,
}

impl<W: Write> CsvWriter<W> {
    /// Writes the header (column names joined by commas) and flushes it.
    ///
    /// Column names must not contain commas, quotes or line breaks (names of the model's
    /// joints never do; this is not checked).
    pub fn new<I, S>(out: W, columns: I) -> io::Result<Self>
    where
        I: IntoIterator<Item = S>,
        S: AsRef<str>,
    {
        let mut line = String::new();
        let mut n = 0;
        for c in columns {
            if n > 0 {
                line.push(',');
            }
            line.push_str(c.as_ref());
            n += 1;
        }
        line.push('\n');
        let mut out = BufWriter::new(out);
        out.write_all(line.as_bytes())?;
        out.flush()?;
        Ok(Self {
            out,
            columns: n,
            line,
            flush_every: 1,
            pending: 0,
            rows: 0,
        })
    }

    /// Flushes after every `n` rows (`n >= 1`; 1, the default, is the safest).
    pub fn flush_every(mut self, n: usize) -> Self {
        self.flush_every = n.max(1);
        self
    }

    /// Number of columns of the header.
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// Number of data rows written.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Writes one row. Its length must equal [`columns`](Self::columns), otherwise an error
    /// of kind [`io::ErrorKind::InvalidInput`] is returned and nothing is written.
    pub fn write_row(&mut self, values: &[f64]) -> io::Result<()> {
        self.start_row();
        for &x in values {
            self.push(x);
        }
        self.end_row(values.len())
    }

    /// Starts a row assembled with [`push`](Self::push) and ended with
    /// [`end_row`](Self::end_row) (avoids collecting the values first).
    pub fn start_row(&mut self) {
        self.line.clear();
    }

    /// Appends one value to the row being assembled.
    pub fn push(&mut self, x: f64) {
        if !self.line.is_empty() {
            self.line.push(',');
        }
        write!(self.line, "{x}").expect("formatting into a String cannot fail");
    }

    /// Ends the row assembled with [`push`](Self::push): `pushed` is the number of values
    /// pushed, checked against the header.
    pub fn end_row(&mut self, pushed: usize) -> io::Result<()> {
        if pushed != self.columns {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("row of {pushed} values for {} columns", self.columns),
            ));
        }
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())?;
        self.rows += 1;
        self.pending += 1;
        if self.pending >= self.flush_every {
            self.flush()?;
        }
        Ok(())
    }

    /// Flushes the rows written so far to the underlying writer.
    pub fn flush(&mut self) -> io::Result<()> {
        self.pending = 0;
        self.out.flush()
    }

    /// Flushes and returns the underlying writer.
    pub fn finish(self) -> io::Result<W> {
        self.out.into_inner().map_err(|e| e.into_error())
    }
}

/// The column names of `mta simulate` for `model`: `t`, `q.<name>`…, `v.<name>`…, `energy`.
pub fn simulation_columns(model: &Model) -> Vec<String> {
    std::iter::once("t".to_string())
        .chain(model.q_names().iter().map(|n| format!("q.{n}")))
        .chain(model.u_names().iter().map(|n| format!("v.{n}")))
        .chain(std::iter::once("energy".to_string()))
        .collect()
}

/// An [`Observer`] writing every sample as a row of [`simulation_columns`]: the time, the
/// coordinates, the joint velocities (the full `u`) and the energy
/// [`kinetic_energy`] + [`potential_energy`] of the workspace evaluated at the sample.
///
/// A write error stops the run ([`ControlFlow::Break`]) and is kept in
/// [`error`](Self::error) / returned by [`finish`](Self::finish).
#[derive(Debug)]
pub struct SimCsv<W: Write> {
    csv: CsvWriter<W>,
    error: Option<io::Error>,
    last_t: Option<f64>,
}

impl<W: Write> SimCsv<W> {
    /// Writes the header for `model` to `out`.
    pub fn new(model: &Model, out: W) -> io::Result<Self> {
        Ok(Self {
            csv: CsvWriter::new(out, simulation_columns(model))?,
            error: None,
            last_t: None,
        })
    }

    /// Uses an already configured writer (its header must be [`simulation_columns`]).
    pub fn from_writer(csv: CsvWriter<W>) -> Self {
        Self {
            csv,
            error: None,
            last_t: None,
        }
    }

    /// Number of rows written.
    pub fn rows(&self) -> usize {
        self.csv.rows()
    }

    /// Time of the last row written.
    pub fn last_time(&self) -> Option<f64> {
        self.last_t
    }

    /// The write error that stopped the run, if any.
    pub fn error(&self) -> Option<&io::Error> {
        self.error.as_ref()
    }

    /// Flushes; returns the first write error, or the underlying writer.
    pub fn finish(self) -> io::Result<W> {
        if let Some(e) = self.error {
            return Err(e);
        }
        self.csv.finish()
    }
}

impl<W: Write> Observer for SimCsv<W> {
    fn observe(
        &mut self,
        model: &Model,
        ws: &Workspace,
        t: f64,
        q: &[f64],
        u: &[f64],
        _v: &[f64],
    ) -> ControlFlow<()> {
        let csv = &mut self.csv;
        csv.start_row();
        csv.push(t);
        for &x in q.iter().chain(u) {
            csv.push(x);
        }
        csv.push(kinetic_energy(model, ws) + potential_energy(model, ws));
        match csv.end_row(2 + q.len() + u.len()) {
            Ok(()) => {
                self.last_t = Some(t);
                ControlFlow::Continue(())
            }
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_arity() {
        let mut buf = Vec::new();
        let mut w = CsvWriter::new(&mut buf, ["a", "b", "c"]).unwrap();
        let xs = [0.1 + 0.2, -1.0 / 3.0, 6.02214076e23];
        w.write_row(&xs).unwrap();
        assert!(w.write_row(&[1.0]).is_err());
        assert_eq!(w.rows(), 1);
        drop(w);
        let text = String::from_utf8(buf).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("a,b,c"));
        let back: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(back, xs);
        assert_eq!(lines.next(), None);
    }

    /// A writer that counts flushes.
    struct Flushes<'a>(&'a mut Vec<u8>, &'a mut usize);
    impl Write for Flushes<'_> {
        fn write(&mut self, b: &[u8]) -> io::Result<usize> {
            self.0.write(b)
        }
        fn flush(&mut self) -> io::Result<()> {
            *self.1 += 1;
            Ok(())
        }
    }

    #[test]
    fn every_row_reaches_the_writer() {
        let (mut buf, mut n) = (Vec::new(), 0);
        let mut w = CsvWriter::new(Flushes(&mut buf, &mut n), ["x"]).unwrap();
        for k in 0..5 {
            w.write_row(&[k as f64]).unwrap();
        }
        drop(w);
        assert!(n >= 6, "{n} flushes");
        assert_eq!(String::from_utf8(buf).unwrap(), "x\n0\n1\n2\n3\n4\n");
    }
}
