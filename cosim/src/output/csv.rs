//! CSV in fmpy's convention: a header `"time","name",...`, then one row per
//! recorded communication point, each number in the shortest form that
//! reads back to the same f64 (so CSV and MCAP carry identical values).

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{output_io, Result};

pub struct Csv {
    path: PathBuf,
    w: BufWriter<File>,
    line: String,
}

/// Shortest decimal form that reads back to the same f64 (e.g. `1e-5`,
/// `0.0001`), as serde_json writes it; several times faster than `{:?}`.
/// Non-finite values (never written: the loop stops first) become `NaN`/`inf`.
pub fn number(out: &mut String, v: f64) {
    if v.is_finite() {
        out.push_str(zmij::Buffer::new().format_finite(v));
    } else {
        let _ = write!(out, "{v}");
    }
}

impl Csv {
    pub fn create(path: &Path, headers: &[String]) -> Result<Csv> {
        let file = File::create(path).map_err(|e| output_io(path, e))?;
        let mut w = BufWriter::with_capacity(1 << 16, file);
        let mut head = String::from("\"time\"");
        for h in headers {
            let _ = write!(head, ",\"{}\"", h.replace('"', "\"\""));
        }
        head.push('\n');
        w.write_all(head.as_bytes())
            .map_err(|e| output_io(path, e))?;
        Ok(Csv {
            path: path.to_path_buf(),
            w,
            line: String::with_capacity(32 * (headers.len() + 1)),
        })
    }

    pub fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        self.line.clear();
        number(&mut self.line, t);
        for &v in values {
            self.line.push(',');
            number(&mut self.line, v);
        }
        self.line.push('\n');
        self.w
            .write_all(self.line.as_bytes())
            .map_err(|e| output_io(&self.path, e))
    }

    /// Flushes and syncs: after this the file is complete on disk.
    pub fn finish(self) -> Result<()> {
        let path = self.path.clone();
        let file = self
            .w
            .into_inner()
            .map_err(|e| output_io(&path, e.error()))?;
        file.sync_all().map_err(|e| output_io(&path, e))
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_read_back_exactly() {
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for i in 0..20000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = if i < 10 {
                [
                    0.0, -0.0, 1.0, 1e-5, 0.0001, 1e300, 5e-324, 0.1, 1e16, 123456.0,
                ][i]
            } else {
                f64::from_bits(x)
            };
            if !v.is_finite() {
                continue;
            }
            let mut s = String::new();
            super::number(&mut s, v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
    }
}
