//! MCAP files for the tests, written with the mcap crate in cosim's layout
//! (cosim/src/output/mcap.rs): one JSON channel per FMU with a JSON Schema,
//! `csv_columns` metadata, a `cosim` metadata record, one message
//! `{"time":t,...}` per channel and row, zstd chunks.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::io::Cursor;

use mcap::records::{MessageHeader, Metadata};

#[derive(Debug, Clone)]
pub struct Chan {
    pub topic: String,
    pub schema_encoding: String,
    pub message_encoding: String,
    /// Field names (without `time`).
    pub fields: Vec<String>,
    /// The CSV header of each field (cosim's `csv_columns`), if any.
    pub csv_columns: Option<Vec<String>>,
}

impl Chan {
    pub fn json(topic: &str, fields: &[&str], csv: &[&str]) -> Chan {
        Chan {
            topic: topic.into(),
            schema_encoding: "jsonschema".into(),
            message_encoding: "json".into(),
            fields: fields.iter().map(|s| s.to_string()).collect(),
            csv_columns: Some(csv.iter().map(|s| s.to_string()).collect()),
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub struct Options {
    pub zstd: bool,
    pub chunk_size: Option<u64>,
    pub crcs: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            zstd: true,
            chunk_size: None,
            crcs: true,
        }
    }
}

fn schema(c: &Chan) -> String {
    let mut props = serde_json::Map::new();
    props.insert("time".into(), serde_json::json!({"type": "number"}));
    for f in &c.fields {
        props.insert(f.clone(), serde_json::json!({"type": "number"}));
    }
    let required: Vec<&String> = props.keys().collect();
    serde_json::json!({"type": "object", "title": c.topic, "properties": props, "required": required}).to_string()
}

/// Writes `messages` (channel index, log time [ns], payload) on `chans`.
pub fn write(chans: &[Chan], messages: &[(usize, u64, String)], o: Options) -> Vec<u8> {
    let mut buf = Vec::new();
    {
        let mut w = mcap::WriteOptions::new()
            .profile("")
            .library("diagnose tests")
            .compression(if o.zstd {
                Some(mcap::Compression::Zstd)
            } else {
                None
            })
            .compression_threads(0)
            .chunk_size(o.chunk_size)
            .calculate_chunk_crcs(o.crcs)
            .calculate_data_section_crc(o.crcs)
            .calculate_summary_section_crc(o.crcs)
            .create(Cursor::new(&mut buf))
            .unwrap();
        let mut ids = Vec::new();
        for c in chans {
            let sid = w
                .add_schema(
                    &format!("cosim.{}", c.topic.trim_start_matches('/')),
                    &c.schema_encoding,
                    schema(c).as_bytes(),
                )
                .unwrap();
            let mut meta = BTreeMap::new();
            if let Some(cols) = &c.csv_columns {
                meta.insert(
                    "csv_columns".to_string(),
                    serde_json::json!(cols).to_string(),
                );
            }
            ids.push(
                w.add_channel(sid, &c.topic, &c.message_encoding, &meta)
                    .unwrap(),
            );
        }
        w.write_metadata(&Metadata {
            name: "cosim".into(),
            metadata: BTreeMap::from([("seed".to_string(), "1".to_string())]),
        })
        .unwrap();
        for (seq, (c, ns, payload)) in messages.iter().enumerate() {
            let header = MessageHeader {
                channel_id: ids[*c],
                sequence: seq as u32,
                log_time: *ns,
                publish_time: *ns,
            };
            w.write_to_known_channel(&header, payload.as_bytes())
                .unwrap();
        }
        w.finish().unwrap();
    }
    buf
}

/// One message payload: `{"time":t,"f":v,...}` with numbers as `{:e}`
/// (shortest round-trip digits, another spelling than the CSV's).
pub fn payload(t: f64, fields: &[String], values: &[f64]) -> String {
    let mut s = format!("{{\"time\":{t:e}");
    for (f, v) in fields.iter().zip(values) {
        s.push_str(&format!(",{}:{v:e}", serde_json::Value::from(f.as_str())));
    }
    s.push('}');
    s
}

/// A run in both formats with cosim's layout: `/plant` fields `d1_y`,
/// `d2_y` (CSV `d1_y`, `d2_y`), `/controller` field `x_y1_1` (CSV
/// `controller.x_y1_1`); `n` rows at `dt` of a deterministic AR process.
pub struct Twin {
    pub csv: String,
    pub mcap: Vec<u8>,
    pub chans: Vec<Chan>,
    pub rows: Vec<(f64, Vec<f64>)>,
}

pub fn twin(n: usize, dt: f64, seed: u64, o: Options) -> Twin {
    let chans = vec![
        Chan::json("/plant", &["d1_y", "d2_y"], &["d1_y", "d2_y"]),
        Chan::json("/controller", &["x_y1_1"], &["controller.x_y1_1"]),
    ];
    let mut x = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut u = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut state = [0.0f64; 3];
    let mut rows = Vec::with_capacity(n);
    for k in 0..n {
        state[0] = 0.9 * state[0] + 1e-6 * u();
        state[1] = 0.5 * state[1] + 0.3 * state[0] + 1e-7 * u();
        state[2] = -0.2 * state[2] + 4.0 * state[1] + 1e-3 * u();
        rows.push((k as f64 * dt, state.to_vec()));
    }
    let mut csv = String::from("\"time\",\"d1_y\",\"d2_y\",\"controller.x_y1_1\"\n");
    let mut messages = Vec::new();
    for (t, v) in &rows {
        csv.push_str(&format!("{t:?},{:?},{:?},{:?}\n", v[0], v[1], v[2]));
        let ns = (t * 1e9).round() as u64;
        messages.push((0, ns, payload(*t, &chans[0].fields, &v[..2])));
        messages.push((1, ns, payload(*t, &chans[1].fields, &v[2..])));
    }
    let mcap = write(&chans, &messages, o);
    Twin {
        csv,
        mcap,
        chans,
        rows,
    }
}
