//! MCAP records of a run, each with a schema Foxglove decodes so it can
//! plot the fields, plus a `cosim` metadata record (scenario, seed, GUIDs,
//! true fault). Chunks are written as they fill, so memory stays constant
//! however long the run.
//!
//! Binary by default (`mcap_encoding = "cdr"`): one channel `/cosim`, one
//! ROS 2 CDR message per recorded time: the 4-byte encapsulation header of
//! little-endian CDR, then `time` and every field as a little-endian f64
//! (all 8-aligned, so no padding). Its `ros2msg` schema nests one message
//! per FMU (`plant`, `controller`: Foxglove plots `/cosim.plant.d1_y`), each
//! field with its description and unit as a comment. One message per time
//! step rather than one per FMU halves what MCAP spends on every message
//! (its index entry, 16 bytes, is not compressed) and the time stamps.
//!
//! `"json"` writes the text records as before: one channel per FMU
//! (`/plant`, `/controller`), one flat JSON object per message with a JSON
//! Schema.
//!
//! Indexes. MCAP's message index costs 16 bytes per message, outside the
//! compressed chunks: 0.57 bytes per value of a 28-signal record, while zstd
//! gets the f64 themselves only to about 7.7 bytes (their low mantissa bytes
//! are noise). The index buys random access, which a reader needs only when
//! the file is too large to load whole. So by default a record is written
//! without chunk and message indexes (the summary keeps schemas, channels,
//! statistics and the metadata index) unless its values would take more
//! than [`INDEX_ABOVE_BYTES`]; `mcap_index = true | false` decides it
//! explicitly. Both kinds of index go together: Foxglove's reader (the
//! `@mcap/core` TypeScript library) reads a file that has chunk indexes
//! through them and refuses a chunk index without message indexes, while a
//! file without chunk indexes it reads from the start, into memory
//! ("unindexed", meant for files well under a gigabyte).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};

use super::csv::number;
use crate::error::{output_io, Result};
use crate::resolve::{Column, Role};
use crate::scenario::{Compression, McapEncoding};

struct Channel {
    id: u16,
    /// (column position, field name: a JSON string literal for JSON).
    fields: Vec<(usize, String)>,
}

pub struct Mcap {
    path: PathBuf,
    w: mcap::Writer<BufWriter<File>>,
    channels: Vec<Channel>,
    sequence: u32,
    encoding: McapEncoding,
    buf: String,
    bytes: Vec<u8>,
}

/// A record whose f64 values take more than this many bytes is written
/// with indexes when the scenario does not say (`mcap_index`): Foxglove
/// reads an unindexed file whole into memory.
pub const INDEX_ABOVE_BYTES: f64 = 256e6;

/// Whether a record of `rows` rows of `values` f64 each gets indexes by default.
pub fn indexed_by_default(rows: f64, values: usize) -> bool {
    rows * values as f64 * 8.0 > INDEX_ABOVE_BYTES
}

/// Little-endian CDR (ROS 2): the encapsulation header of every message.
const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

fn description(c: &Column) -> String {
    let unit = c
        .var
        .unit
        .as_deref()
        .map(|u| format!(" [{u}]"))
        .unwrap_or_default();
    format!(
        "{}{unit}",
        c.var.description.as_deref().unwrap_or(&c.var.name)
    )
}

/// The ROS 2 type of an FMU's part of the record, as a field names it
/// (`cosim/Plant`, package and type, as in a `.msg` file).
fn ros2_type(role: Role) -> &'static str {
    match role {
        Role::Plant => "cosim/Plant",
        Role::Controller => "cosim/Controller",
    }
}

/// The `ros2msg` schema of the one CDR channel: `time`, then one nested
/// message per FMU that has recorded columns (`parts`: role, model name,
/// columns), each a `float64` per field with its description and unit as a
/// comment, in the layout of ROS 2's concatenated message definitions.
fn ros2msg(parts: &[(Role, &str, Vec<&Column>)]) -> String {
    let mut s = String::from("# cosim record of a co-simulation, one message per recorded time\n");
    s.push_str("float64 time  # simulation time [s]\n");
    for (role, model, _) in parts {
        s.push_str(&format!(
            "{} {}  # the {} FMU ({model})\n",
            ros2_type(*role),
            role.name(),
            role.name()
        ));
    }
    for (role, _, cols) in parts {
        s.push_str(&"=".repeat(80));
        // The definition's own header names it in full: `cosim/msg/Plant`.
        s.push_str(&format!(
            "\nMSG: {}\n",
            ros2_type(*role).replace('/', "/msg/")
        ));
        for c in cols {
            let desc = description(c).replace('\n', " ");
            s.push_str(&format!("float64 {}  # {desc}\n", c.var.name));
        }
    }
    s
}

fn schema(title: &str, cols: &[&Column]) -> String {
    let mut props = serde_json::Map::new();
    props.insert(
        "time".into(),
        serde_json::json!({"type": "number", "description": "simulation time [s]"}),
    );
    for c in cols {
        props.insert(
            c.var.name.clone(),
            serde_json::json!({"type": "number", "description": description(c)}),
        );
    }
    let required: Vec<&String> = props.keys().collect();
    serde_json::json!({"type": "object", "title": title, "properties": props, "required": required})
        .to_string()
}

/// Which CSV column each field is (bare names are ambiguous across FMUs).
fn csv_columns(cols: &[&Column]) -> BTreeMap<String, String> {
    let headers: Vec<&str> = cols.iter().map(|c| c.header.as_str()).collect();
    BTreeMap::from([(
        "csv_columns".to_string(),
        serde_json::json!(headers).to_string(),
    )])
}

impl Mcap {
    /// `models` are the model names of plant and controller (schema names);
    /// `indexed`: write chunk and message indexes (see the module's doc).
    pub fn create(
        path: &Path,
        columns: &[Column],
        models: [&str; 2],
        compression: Compression,
        encoding: McapEncoding,
        indexed: bool,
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
            .emit_chunk_indexes(indexed)
            .emit_message_indexes(indexed)
            // Cases already run in parallel: compress in the writing thread.
            .compression_threads(0);
        let mut w = opts
            .create(BufWriter::with_capacity(1 << 16, file))
            .map_err(io)?;
        let mut channels = Vec::new();
        let parts: Vec<(Role, &str, Vec<&Column>)> = Role::BOTH
            .into_iter()
            .map(|role| {
                let cols: Vec<&Column> = columns.iter().filter(|c| c.role == role).collect();
                (role, models[role.index()], cols)
            })
            .filter(|(_, _, cols)| !cols.is_empty())
            .collect();
        // Field positions in the row, in message order (by FMU, as the schema nests them).
        let position = |role: Role| {
            columns
                .iter()
                .enumerate()
                .filter(move |(_, c)| c.role == role)
        };
        match encoding {
            McapEncoding::Json => {
                for (role, model, cols) in &parts {
                    let sid = w
                        .add_schema(
                            &format!("cosim.{model}"),
                            "jsonschema",
                            schema(&format!("{} ({model})", role.name()), cols).as_bytes(),
                        )
                        .map_err(io)?;
                    let id = w
                        .add_channel(
                            sid,
                            &format!("/{}", role.name()),
                            "json",
                            &csv_columns(cols),
                        )
                        .map_err(io)?;
                    let fields = position(*role)
                        .map(|(i, c)| (i, serde_json::Value::from(c.var.name.as_str()).to_string()))
                        .collect();
                    channels.push(Channel { id, fields });
                }
            }
            McapEncoding::Cdr => {
                let sid = w
                    .add_schema("cosim/msg/Record", "ros2msg", ros2msg(&parts).as_bytes())
                    .map_err(io)?;
                let cols: Vec<&Column> = parts
                    .iter()
                    .flat_map(|(_, _, c)| c.iter().copied())
                    .collect();
                let id = w
                    .add_channel(sid, "/cosim", "cdr", &csv_columns(&cols))
                    .map_err(io)?;
                let fields = parts
                    .iter()
                    .flat_map(|(role, _, _)| position(*role))
                    .map(|(i, c)| (i, c.var.name.clone()))
                    .collect();
                channels.push(Channel { id, fields });
            }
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
            encoding,
            buf: String::with_capacity(1024),
            bytes: Vec::with_capacity(1024),
        })
    }

    pub fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        // Nanoseconds; exact for the usual steps (1e-4 s = 100000 ns).
        let ns = (t * 1e9).round() as u64;
        for ch in &self.channels {
            let data: &[u8] = match self.encoding {
                McapEncoding::Json => {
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
                    self.buf.as_bytes()
                }
                McapEncoding::Cdr => {
                    self.bytes.clear();
                    self.bytes.extend_from_slice(&CDR_LE);
                    self.bytes.extend_from_slice(&t.to_le_bytes());
                    for (pos, _) in &ch.fields {
                        self.bytes.extend_from_slice(&values[*pos].to_le_bytes());
                    }
                    &self.bytes
                }
            };
            let header = MessageHeader {
                channel_id: ch.id,
                sequence: self.sequence,
                log_time: ns,
                publish_time: ns,
            };
            self.w
                .write_to_known_channel(&header, data)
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
