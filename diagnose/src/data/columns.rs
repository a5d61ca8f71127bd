//! Which CSV column holds which signal.
//!
//! Signals are named after the FMU variables (docs/fmu-variables.md):
//! `d1_y`..`d4_y`, `d1_vy`..`d4_vy` (and the z plane), the controller
//! states `x_y1_1`..`x_y1_6`, `x_y4_1`..`x_y4_6` (and `x_z1_*`, `x_z4_*`).
//! A signal `s` is found in a header
//! 1. as the column the column map names for it (exact), else
//! 2. as a column named exactly `s` (our master, fmpy), else
//! 3. as the one column named `<prefix>.s` (SSP masters: `plant.d1_y`,
//!    `controller.x_y1_1`; cosim writes `controller.x_y1_1` for patterns).
//!
//! The map file (TOML) overrides any of them and the time column:
//! ```toml
//! time = "Time"
//! [columns]
//! d1_y = "rotor.disc1.y"
//! x_y1_1 = "ctrl.xc[1]"
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Result};

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnMap {
    /// Name of the time column (default `time`).
    #[serde(default)]
    pub time: Option<String>,
    /// Signal name -> column header.
    #[serde(default)]
    pub columns: BTreeMap<String, String>,
    #[serde(skip)]
    pub source: Option<PathBuf>,
}

impl ColumnMap {
    /// Reads a column map file (TOML); errors name the file and the line.
    pub fn from_file(path: &Path) -> Result<ColumnMap> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let mut map: ColumnMap = toml::from_str(&text)
            .map_err(|e| Error::data(path, format!("column map: {}", e.to_string().trim_end())))?;
        map.source = Some(path.to_path_buf());
        Ok(map)
    }

    /// `--columns FILE` or the defaults.
    pub fn load(path: Option<&Path>) -> Result<ColumnMap> {
        path.map_or_else(|| Ok(ColumnMap::default()), ColumnMap::from_file)
    }

    pub fn time_name(&self) -> &str {
        self.time.as_deref().unwrap_or("time")
    }

    /// Position of the time column and of each signal in `headers`.
    /// Errors name the missing (or ambiguous) signals and list the columns found.
    pub fn resolve(
        &self,
        file: &Path,
        headers: &[String],
        signals: &[String],
    ) -> Result<(usize, Vec<usize>)> {
        let mut problems = Vec::new();
        let time = match self.find(headers, self.time_name(), self.time.is_some()) {
            Ok(i) => Some(i),
            Err(p) => {
                problems.push(format!("time column: {p}"));
                None
            }
        };
        let mut idx = Vec::with_capacity(signals.len());
        for s in signals {
            let (name, exact) = match self.columns.get(s) {
                Some(c) => (c.as_str(), true),
                None => (s.as_str(), false),
            };
            match self.find(headers, name, exact) {
                Ok(i) => idx.push(i),
                Err(p) => problems.push(format!("signal `{s}`: {p}")),
            }
        }
        match (time, problems.is_empty()) {
            (Some(t), true) => Ok((t, idx)),
            _ => {
                let mut shown: Vec<&str> = headers.iter().map(String::as_str).take(60).collect();
                if headers.len() > 60 {
                    shown.push("...");
                }
                let via = self
                    .source
                    .as_ref()
                    .map(|p| format!(" (column map {})", p.display()))
                    .unwrap_or_default();
                Err(Error::data(
                    file,
                    format!(
                        "{}{via}; the {} columns found are: {}",
                        problems.join("; "),
                        headers.len(),
                        shown.join(", ")
                    ),
                ))
            }
        }
    }

    fn find(
        &self,
        headers: &[String],
        name: &str,
        exact_only: bool,
    ) -> std::result::Result<usize, String> {
        if let Some(i) = headers.iter().position(|h| h == name) {
            return Ok(i);
        }
        if exact_only {
            return Err(format!("no column `{name}` (named by the column map)"));
        }
        let suffix = format!(".{name}");
        let hits: Vec<usize> = (0..headers.len())
            .filter(|&i| headers[i].ends_with(&suffix))
            .collect();
        match hits.as_slice() {
            [i] => Ok(*i),
            [] => Err(format!("no column `{name}` or `<prefix>.{name}`")),
            many => Err(format!(
                "ambiguous: {} (name one in a column map, --columns FILE)",
                many.iter()
                    .map(|&i| format!("`{}`", headers[i]))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn exact_prefixed_and_mapped() {
        let m = ColumnMap::default();
        let heads = h(&["time", "plant.d1_y", "d2_y", "controller.x_y1_1"]);
        let sig = h(&["d1_y", "d2_y", "x_y1_1"]);
        assert_eq!(
            m.resolve(Path::new("f"), &heads, &sig).unwrap(),
            (0, vec![1, 2, 3])
        );
        let mut m = ColumnMap::default();
        m.columns.insert("d2_y".into(), "plant.d1_y".into());
        assert_eq!(
            m.resolve(Path::new("f"), &heads, &h(&["d2_y"])).unwrap().1,
            vec![1]
        );
    }

    #[test]
    fn missing_and_ambiguous_are_named() {
        let m = ColumnMap::default();
        let heads = h(&["t", "a.d1_y", "b.d1_y"]);
        let e = m
            .resolve(Path::new("run.csv"), &heads, &h(&["d1_y", "d3_vy"]))
            .unwrap_err()
            .to_string();
        for needle in [
            "run.csv",
            "time column",
            "`d1_y`",
            "ambiguous",
            "`a.d1_y`",
            "`d3_vy`",
            "columns found are: t, a.d1_y, b.d1_y",
        ] {
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }
}
