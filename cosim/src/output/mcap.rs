//! MCAP with one JSON channel per FMU (`/plant`, `/controller`), each with
//! a JSON Schema so Foxglove can plot the fields, plus a `cosim` metadata
//! record (scenario, seed, GUIDs, true fault). Chunks are written as they
//! fill, so memory stays constant however long the run.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};

use super::csv::number;
use crate::error::{output_io, Result};
use crate::resolve::{Column, Role};
use crate::scenario::Compression;

struct Channel {
    id: u16,
    /// (column position, field name as a JSON string literal).
    fields: Vec<(usize, String)>,
}

pub struct Mcap {
    path: PathBuf,
    w: mcap::Writer<BufWriter<File>>,
    channels: Vec<Channel>,
    sequence: u32,
    buf: String,
}

fn schema(title: &str, cols: &[&Column]) -> String {
    let mut props = serde_json::Map::new();
    props.insert(
        "time".into(),
        serde_json::json!({"type": "number", "description": "simulation time [s]"}),
    );
    for c in cols {
        let unit = c
            .var
            .unit
            .as_deref()
            .map(|u| format!(" [{u}]"))
            .unwrap_or_default();
        let desc = format!(
            "{}{unit}",
            c.var.description.as_deref().unwrap_or(&c.var.name)
        );
        props.insert(
            c.var.name.clone(),
            serde_json::json!({"type": "number", "description": desc}),
        );
    }
    let required: Vec<&String> = props.keys().collect();
    serde_json::json!({"type": "object", "title": title, "properties": props, "required": required})
        .to_string()
}

impl Mcap {
    /// `models` are the model names of plant and controller (schema names).
    pub fn create(
        path: &Path,
        columns: &[Column],
        models: [&str; 2],
        compression: Compression,
        metadata: BTreeMap<String, String>,
    ) -> Result<Mcap> {
        let io = |e: mcap::McapError| output_io(path, e);
        let file = File::create(path).map_err(|e| output_io(path, e))?;
        let opts = mcap::WriteOptions::new()
            .profile("")
            .library(format!("cosim {}", env!("CARGO_PKG_VERSION")))
            .compression(match compression {
                Compression::Zstd => Some(mcap::Compression::Zstd),
                Compression::None => None,
            })
            // Cases already run in parallel: compress in the writing thread.
            .compression_threads(0);
        let mut w = opts
            .create(BufWriter::with_capacity(1 << 16, file))
            .map_err(io)?;
        let mut channels = Vec::new();
        for role in Role::BOTH {
            let cols: Vec<&Column> = columns.iter().filter(|c| c.role == role).collect();
            if cols.is_empty() {
                continue;
            }
            let model = models[role.index()];
            let sid = w
                .add_schema(
                    &format!("cosim.{model}"),
                    "jsonschema",
                    schema(&format!("{} ({model})", role.name()), &cols).as_bytes(),
                )
                .map_err(io)?;
            // Which CSV column each field is (bare names are ambiguous across channels).
            let headers: Vec<&str> = cols.iter().map(|c| c.header.as_str()).collect();
            let meta = BTreeMap::from([(
                "csv_columns".to_string(),
                serde_json::json!(headers).to_string(),
            )]);
            let id = w
                .add_channel(sid, &format!("/{}", role.name()), "json", &meta)
                .map_err(io)?;
            let fields = columns
                .iter()
                .enumerate()
                .filter(|(_, c)| c.role == role)
                .map(|(i, c)| (i, serde_json::Value::from(c.var.name.as_str()).to_string()))
                .collect();
            channels.push(Channel { id, fields });
        }
        w.write_metadata(&Metadata {
            name: "cosim".into(),
            metadata,
        })
        .map_err(io)?;
        Ok(Mcap {
            path: path.to_path_buf(),
            w,
            channels,
            sequence: 0,
            buf: String::with_capacity(1024),
        })
    }

    pub fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        // Nanoseconds; exact for the usual steps (1e-4 s = 100000 ns).
        let ns = (t * 1e9).round() as u64;
        for ch in &self.channels {
            self.buf.clear();
            self.buf.push_str("{\"time\":");
            number(&mut self.buf, t);
            for (pos, name) in &ch.fields {
                self.buf.push(',');
                self.buf.push_str(name);
                self.buf.push(':');
                number(&mut self.buf, values[*pos]);
            }
            self.buf.push('}');
            let header = MessageHeader {
                channel_id: ch.id,
                sequence: self.sequence,
                log_time: ns,
                publish_time: ns,
            };
            self.w
                .write_to_known_channel(&header, self.buf.as_bytes())
                .map_err(|e| output_io(&self.path, e))?;
        }
        self.sequence = self.sequence.wrapping_add(1);
        Ok(())
    }

    /// Writes the summary and syncs: after this the file is complete on disk.
    pub fn finish(mut self) -> Result<()> {
        let path = self.path.clone();
        self.w.finish().map_err(|e| output_io(&path, e))?;
        let file = self
            .w
            .into_inner()
            .into_inner()
            .map_err(|e| output_io(&path, e.error()))?;
        file.sync_all().map_err(|e| output_io(&path, e))
    }
}
