//! Streaming MCAP reader for cosim's records: one message per channel and
//! recorded time, either ROS 2 CDR (one channel `/cosim`, or one per FMU in
//! older records; `time` and every field a little-endian f64, named by the
//! channel's `ros2msg` schema: [`super::cdr`]) or a flat JSON object
//! `{"time": t, "<variable>": value, ...}` (channels `/plant`, `/controller`). Yields the same rows as the CSV of the same run: the
//! column names are the channel's `csv_columns` metadata (cosim writes the
//! CSV header of each field there), else `<topic>.<field>` (`plant.d1_y`,
//! which the column map's prefix rule resolves), plus `time`.
//!
//! The file is read through the mcap crate's sans-io record reader, fed at
//! most [`READ_SIZE`] bytes at a time, chunks decompressed here, so memory is one chunk (decompressed,
//! at most [`RECORD_LIMIT`]) and one message, never the file: a corrupt
//! length field cannot make it allocate more than the bytes actually
//! present. Chunk CRCs are checked before a chunk's records are parsed, and
//! the data-section CRC at its end, so a flipped byte is reported as
//! damage, not read as a different number.

use std::borrow::Cow;
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;
use std::sync::Arc;

use mcap::read::ChannelAccumulator;
use mcap::records::op;
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::{Channel, McapError};

use super::cdr;
use super::columns::ColumnMap;
use super::csv::TimeChecker;
use super::flat_json::{self, Value};
use super::{Row, RowSink, TimeAxis};
use crate::error::{Error, Result};

/// Bytes handed to the MCAP reader per read (larger reads measured slower:
/// the buffer then leaves the CPU's cache between the copy and its use).
pub const READ_SIZE: usize = 1 << 16;
/// Largest record accepted (a message of cosim's is a few kB).
pub const RECORD_LIMIT: usize = 16 << 20;

/// Reads `path` row by row, passing `(t, values of signals)` to `sink`.
pub fn read(
    path: &Path,
    map: &ColumnMap,
    signals: &[String],
    sink: &mut RowSink<'_>,
) -> Result<TimeAxis> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    read_from(
        path,
        std::io::BufReader::with_capacity(READ_SIZE, file),
        map,
        signals,
        sink,
    )
}

/// As [`read`], from any byte source; `path` names it in the errors.
pub fn read_from(
    path: &Path,
    src: impl Read,
    map: &ColumnMap,
    signals: &[String],
    sink: &mut RowSink<'_>,
) -> Result<TimeAxis> {
    let mut messages = Messages::new(path, src);
    let mut rows = Rows::new(path);
    messages.for_each(|m, no| rows.message(m, no, map, signals, sink))?;
    rows.finish(map, signals, sink)
}

/// The mcap crate's sans-io record reader driven by bounded reads; chunks
/// are decompressed here, in one call into one buffer kept from chunk to
/// chunk, and their records walked in place. Messages are handed out
/// borrowed from that buffer and their header is read in place: at a few
/// hundred bytes a message, what a general reader spends per message (a
/// copy, a channel map lookup, a parsed record, a streaming decompressor)
/// is about half of the reading time.
struct Messages<'p, R> {
    src: R,
    reader: LinearReader,
    dec: Decoder<'p>,
    /// The chunk being read, decompressed.
    chunk: Vec<u8>,
    zstd: Option<zstd::bulk::Decompressor<'static>>,
}

/// What the records read so far have set up.
struct Decoder<'p> {
    path: &'p Path,
    channels: ChannelAccumulator<'static>,
    /// Bytes read from the file, messages handed out, and whether the data
    /// end record has gone by (only the summary follows it).
    bytes: u64,
    count: u64,
    past_data_end: bool,
    /// The channel of the last message (cosim's binary records have one).
    last: Option<Arc<Channel<'static>>>,
}

/// A message as read: its channel, log time [ns] and CDR or JSON payload.
struct Msg<'a> {
    channel: Arc<Channel<'static>>,
    log_time: u64,
    data: Cow<'a, [u8]>,
}

/// A message record's fixed part: channel id, sequence, log and publish time.
const MESSAGE_HEADER: usize = 2 + 4 + 8 + 8;

impl<'p, R: Read> Messages<'p, R> {
    fn new(path: &'p Path, src: R) -> Self {
        let options = LinearReaderOptions::default()
            // Chunks come whole, compressed: their CRC is checked here before any of their
            // records is parsed, so a corrupt length inside one is reported as damage.
            .with_emit_chunks(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true)
            .with_record_length_limit(RECORD_LIMIT);
        Messages {
            src,
            reader: LinearReader::new_with_options(options),
            dec: Decoder {
                path,
                channels: ChannelAccumulator::default(),
                bytes: 0,
                count: 0,
                past_data_end: false,
                last: None,
            },
            chunk: Vec::new(),
            zstd: None,
        }
    }

    /// Calls `f(message, its number from 1)` for every message in file order.
    fn for_each(&mut self, mut f: impl FnMut(Msg<'_>, u64) -> Result<()>) -> Result<()> {
        while let Some(event) = self.reader.next_event() {
            let event = match event {
                Ok(event) => event,
                Err(e) => return Err(mcap_error(self.dec.path, self.dec.bytes, e)),
            };
            match event {
                LinearReadEvent::ReadRequest(need) => {
                    // At least one byte: a zero-length read would mean end of file.
                    let buf = self.reader.insert(need.clamp(1, READ_SIZE));
                    let n = loop {
                        match self.src.read(buf) {
                            Ok(n) => break n,
                            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                            Err(e) => return Err(Error::io(self.dec.path, e)),
                        }
                    };
                    self.dec.bytes += n as u64;
                    self.reader.notify_read(n);
                }
                LinearReadEvent::Record {
                    opcode: op::CHUNK,
                    data,
                } => {
                    let records = self.dec.decompress(data, &mut self.chunk, &mut self.zstd)?;
                    let mut rest = records;
                    while !rest.is_empty() {
                        if rest.len() < 9 {
                            return Err(self.dec.damaged(format!(
                                "a chunk ends {} bytes into a record's opcode and length",
                                rest.len()
                            )));
                        }
                        let len = u64::from_le_bytes(rest[1..9].try_into().expect("8 bytes"));
                        let body = usize::try_from(len).ok().filter(|&l| l <= rest.len() - 9);
                        let Some(body) = body else {
                            return Err(self.dec.damaged(format!(
                                "a record of {len} bytes in a chunk with {} bytes left",
                                rest.len() - 9
                            )));
                        };
                        self.dec.record(rest[0], &rest[9..9 + body], &mut f)?;
                        rest = &rest[9 + body..];
                    }
                }
                LinearReadEvent::Record { opcode, data } => {
                    self.dec.record(opcode, data, &mut f)?
                }
            }
        }
        Ok(())
    }
}

impl Decoder<'_> {
    fn damaged(&self, what: impl std::fmt::Display) -> Error {
        Error::data(
            self.path,
            format!(
                "damaged MCAP (within the first {} bytes): {what}",
                self.bytes
            ),
        )
    }

    /// A chunk's records, decompressed into `buf` and checked against the
    /// chunk's size and CRC.
    fn decompress<'b>(
        &self,
        chunk: &'b [u8],
        buf: &'b mut Vec<u8>,
        zstd: &mut Option<zstd::bulk::Decompressor<'static>>,
    ) -> Result<&'b [u8]> {
        let (header, data) = match mcap::parse_record(op::CHUNK, chunk) {
            Ok(Record::Chunk { header, data }) => (header, data),
            Ok(_) => unreachable!("parse_record gives the opcode's record"),
            Err(e) => return Err(mcap_error(self.path, self.bytes, e)),
        };
        let size = usize::try_from(header.uncompressed_size)
            .ok()
            .filter(|&n| n <= RECORD_LIMIT)
            .ok_or_else(|| {
                self.damaged(format!(
                    "a chunk of {} bytes uncompressed (diagnose reads chunks up to {RECORD_LIMIT} bytes; cosim writes 1 MiB)",
                    header.uncompressed_size
                ))
            })?;
        let records: &'b [u8] = match header.compression.as_str() {
            "" => match data {
                Cow::Borrowed(d) => d,
                Cow::Owned(_) => unreachable!("an uncompressed chunk is parsed in place"),
            },
            "zstd" => {
                let z = match zstd {
                    Some(z) => z,
                    None => zstd.insert(
                        zstd::bulk::Decompressor::new()
                            .map_err(|e| self.damaged(format!("zstd: {e}")))?,
                    ),
                };
                buf.clear();
                buf.reserve(size);
                z.decompress_to_buffer(&data, buf).map_err(|e| {
                    self.damaged(format!(
                        "a zstd chunk that does not decompress to its {size} bytes: {e}"
                    ))
                })?;
                buf
            }
            c => {
                let e = McapError::UnsupportedCompression(c.to_string());
                return Err(mcap_error(self.path, self.bytes, e));
            }
        };
        if records.len() != size {
            return Err(self.damaged(format!(
                "a chunk of {} bytes where its header says {size}",
                records.len()
            )));
        }
        let crc = header.uncompressed_crc;
        if crc != 0 && crc32fast::hash(records) != crc {
            return Err(self.damaged(format!(
                "a chunk whose CRC is {:08x} where its header says {crc:08x}",
                crc32fast::hash(records)
            )));
        }
        Ok(records)
    }

    /// One record of the data section, inside a chunk or not.
    fn record(
        &mut self,
        opcode: u8,
        data: &[u8],
        f: &mut impl FnMut(Msg<'_>, u64) -> Result<()>,
    ) -> Result<()> {
        match opcode {
            op::MESSAGE => {
                self.count += 1;
                let count = self.count;
                if self.past_data_end {
                    return Err(self.damaged(format!("message {count} after the data end record")));
                }
                if data.len() < MESSAGE_HEADER {
                    return Err(self.damaged(format!(
                        "message {count}: a record of {} bytes, shorter than its {MESSAGE_HEADER}-byte header",
                        data.len()
                    )));
                }
                let id = u16::from_le_bytes([data[0], data[1]]);
                let channel = match &self.last {
                    Some(c) if c.id == id => c.clone(),
                    _ => {
                        let c = self.channels.get(id).ok_or_else(|| {
                            self.damaged(format!(
                                "message {count}: channel id {id} was not defined before it"
                            ))
                        })?;
                        self.last = Some(c.clone());
                        c
                    }
                };
                let m = Msg {
                    channel,
                    log_time: u64::from_le_bytes(data[6..14].try_into().expect("8 bytes")),
                    data: Cow::Borrowed(&data[MESSAGE_HEADER..]),
                };
                f(m, count)
            }
            op::DATA_END => {
                self.past_data_end = true;
                Ok(())
            }
            // Schemas and channels before their messages; the summary repeats them.
            op::SCHEMA | op::CHANNEL if !self.past_data_end => {
                let added = match mcap::parse_record(opcode, data) {
                    Ok(Record::Schema { header, data }) => {
                        self.channels.add_schema_from_slice(header, &data)
                    }
                    Ok(Record::Channel(c)) => self.channels.add_channel(c),
                    Ok(_) => Ok(()),
                    Err(e) => Err(e),
                };
                added.map_err(|e| mcap_error(self.path, self.bytes, e))
            }
            _ => Ok(()),
        }
    }
}

/// What a reading error of the mcap crate means for a record `n` bytes in.
fn mcap_error(path: &Path, n: u64, e: McapError) -> Error {
    let what = match e {
        _ if n == 0 => "empty file: not an MCAP record".to_string(),
        McapError::BadMagic if n <= 8 => "not an MCAP file: it does not start with the MCAP magic bytes".to_string(),
        McapError::BadMagic => format!("damaged MCAP: bad magic at the end of the file ({n} bytes)"),
        McapError::UnexpectedEof => format!("truncated MCAP: the file ends inside a record or before the footer, after {n} bytes (an interrupted run or an incomplete copy)"),
        McapError::UnsupportedCompression(c) => format!("MCAP chunk compression `{c}` is not supported (zstd or none)"),
        e => format!("damaged MCAP (within the first {n} bytes): {e}"),
    };
    Error::data(path, what)
}

/// One channel of the record.
struct Chan {
    topic: String,
    /// Field names in the order of its first message (without `time`).
    fields: Vec<String>,
    /// Position of each field name in `fields`.
    lookup: HashMap<String, usize>,
    /// Header position of each field.
    column: Vec<usize>,
    /// Message number that last set each field (duplicate and missing fields).
    stamp: Vec<u64>,
    /// A CDR channel: its schema's layout.
    cdr: Option<CdrLayout>,
}

/// Every field of a CDR channel's schema in order, `time` included, and
/// where `time` is.
struct CdrLayout {
    fields: Vec<String>,
    time: usize,
    /// `(schema index, signal)` of the fields read, written straight into the
    /// row (set once the header is resolved).
    wanted: Vec<(usize, usize)>,
}

/// Channel id -> position, without hashing (ids are small numbers).
#[derive(Default)]
struct ChannelIndex(Vec<Option<usize>>);

impl ChannelIndex {
    fn get(&self, id: u16) -> Option<usize> {
        self.0.get(usize::from(id)).copied().flatten()
    }

    fn insert(&mut self, id: u16, pos: usize) {
        let i = usize::from(id);
        if self.0.len() <= i {
            self.0.resize(i + 1, None);
        }
        self.0[i] = Some(pos);
    }
}

/// Turns messages into rows: one message per channel and time.
struct Rows<'p> {
    path: &'p Path,
    /// Messages of the first row, kept until the channel set is known.
    first: Vec<(Msg<'static>, u64, f64)>,
    chans: Vec<Chan>,
    /// Channel id -> position in `chans`.
    by_id: ChannelIndex,
    /// Time column and signal columns in the header (after the first row).
    resolved: Option<(usize, Vec<usize>)>,
    needed: Vec<bool>,
    cells: Vec<f64>,
    values: Vec<f64>,
    /// `(signal, cell)` of the signals a JSON channel fills (through the cells).
    gather: Vec<(usize, usize)>,
    /// Channels that have published for the row being assembled, and its time.
    have: Vec<bool>,
    filled: usize,
    row_t: f64,
    axis: TimeChecker,
}

impl<'p> Rows<'p> {
    fn new(path: &'p Path) -> Self {
        Rows {
            path,
            first: Vec::new(),
            chans: Vec::new(),
            by_id: ChannelIndex::default(),
            resolved: None,
            needed: Vec::new(),
            cells: Vec::new(),
            values: Vec::new(),
            gather: Vec::new(),
            have: Vec::new(),
            filled: 0,
            row_t: 0.0,
            axis: TimeChecker::default(),
        }
    }

    fn err(&self, m: &Msg<'_>, no: u64, t: Option<f64>, what: impl std::fmt::Display) -> Error {
        let at = t.map_or_else(
            || format!("log time {} ns", m.log_time),
            |t| format!("t = {t} s"),
        );
        Error::data(
            self.path,
            format!("message {no} (channel `{}`, {at}): {what}", m.channel.topic),
        )
    }

    fn message(
        &mut self,
        m: Msg<'_>,
        no: u64,
        map: &ColumnMap,
        signals: &[String],
        sink: &mut RowSink<'_>,
    ) -> Result<()> {
        if self.resolved.is_none() {
            check_encoding(&m.channel).map_err(|w| self.err(&m, no, None, w))?;
            let t = message_time(&m).map_err(|w| self.err(&m, no, None, w))?;
            let repeats = self.by_id.get(m.channel.id).is_some();
            let later = self
                .first
                .first()
                .is_some_and(|(_, _, t0)| t0.to_bits() != t.to_bits());
            if !(repeats || later) {
                self.by_id.insert(m.channel.id, self.first.len());
                let owned = Msg {
                    data: Cow::Owned(m.data.into_owned()),
                    ..m
                };
                self.first.push((owned, no, t));
                return Ok(());
            }
            self.setup(map, signals, sink)?;
        }
        self.publish(&m, no, sink)
    }

    /// The channel set and the header from the first row's messages; then the first row.
    fn setup(&mut self, map: &ColumnMap, signals: &[String], sink: &mut RowSink<'_>) -> Result<()> {
        let first = std::mem::take(&mut self.first);
        let mut headers = vec!["time".to_string()];
        for (m, no, t) in &first {
            let mut fields = Vec::new();
            let mut lookup = HashMap::new();
            let cdr = cdr_fields(&m.channel).map_err(|w| self.err(m, *no, Some(*t), w))?;
            scan(m, cdr.as_deref(), |k, _| {
                if k != "time" {
                    if lookup.insert(k.to_string(), fields.len()).is_some() {
                        return Err(format!("field `{k}` twice"));
                    }
                    fields.push(k.to_string());
                }
                Ok(())
            })
            .map_err(|w| self.err(m, *no, Some(*t), w))?;
            let names = column_names(&m.channel, &fields);
            let column = (headers.len()..headers.len() + names.len()).collect();
            headers.extend(names);
            self.chans.push(Chan {
                topic: m.channel.topic.clone(),
                stamp: vec![0; fields.len()],
                fields,
                lookup,
                column,
                // `time` is there: `message_time` found it in this message.
                cdr: cdr.map(|fields| CdrLayout {
                    time: fields.iter().position(|f| f == "time").expect("checked"),
                    fields,
                    wanted: Vec::new(),
                }),
            });
        }
        let (ti, idx) = map.resolve(self.path, &headers, signals)?;
        self.needed = vec![false; headers.len()];
        self.needed[ti] = true;
        for &i in &idx {
            self.needed[i] = true;
        }
        // A CDR channel writes its signals into the row; the others' go through the cells.
        let mut by_cdr = vec![false; headers.len()];
        for ch in &mut self.chans {
            if let Some(cdr) = &mut ch.cdr {
                let ti = cdr.time;
                cdr.wanted.clear();
                for (j, &cell) in idx.iter().enumerate() {
                    if let Some(pos) = ch.column.iter().position(|&c| c == cell) {
                        cdr.wanted.push((pos + usize::from(pos >= ti), j));
                        by_cdr[cell] = true;
                    }
                }
            }
        }
        self.gather = idx
            .iter()
            .enumerate()
            .filter(|&(_, &cell)| !by_cdr[cell])
            .map(|(j, &cell)| (j, cell))
            .collect();
        self.cells = vec![f64::NAN; headers.len()];
        self.values = vec![0.0; signals.len()];
        self.have = vec![false; self.chans.len()];
        self.resolved = Some((ti, idx));
        for (m, no, _) in &first {
            self.publish(m, *no, sink)?;
        }
        Ok(())
    }

    fn publish(&mut self, m: &Msg<'_>, no: u64, sink: &mut RowSink<'_>) -> Result<()> {
        let Some(c) = self.by_id.get(m.channel.id) else {
            check_encoding(&m.channel).map_err(|w| self.err(m, no, None, w))?;
            let channels: Vec<String> = self
                .chans
                .iter()
                .map(|c| format!("`{}`", c.topic))
                .collect();
            return Err(self.err(m, no, None, format!("this channel did not publish at the first time step (channels {}): every channel must publish once per time step", channels.join(", "))));
        };
        let t = self.fill(c, m, no)?;
        if self.have[c] {
            let missing: Vec<String> = self
                .chans
                .iter()
                .zip(&self.have)
                .filter(|(_, h)| !**h)
                .map(|(c, _)| format!("`{}`", c.topic))
                .collect();
            return Err(self.err(m, no, Some(t), format!("a second message on this channel before {} published for t = {} s (every channel must publish once per time step)", missing.join(", "), self.row_t)));
        }
        if self.filled == 0 {
            self.row_t = t;
        } else if t.to_bits() != self.row_t.to_bits() {
            return Err(self.err(m, no, Some(t), format!("the other channels published t = {} s for this row (the channels' times must agree)", self.row_t)));
        }
        self.have[c] = true;
        self.filled += 1;
        if self.filled == self.chans.len() {
            self.have.iter_mut().for_each(|h| *h = false);
            self.filled = 0;
            let (ti, _) = self.resolved.as_ref().expect("set up");
            let row_time = self.cells[*ti];
            for &(j, cell) in &self.gather {
                self.values[j] = self.cells[cell];
            }
            self.axis
                .push(row_time)
                .map_err(|w| self.err(m, no, Some(t), w))?;
            sink(Row {
                t: row_time,
                values: &self.values,
                at: no,
            })?;
        }
        Ok(())
    }

    /// Parses one message into the cells of its channel; returns its time.
    fn fill(&mut self, c: usize, m: &Msg<'_>, no: u64) -> Result<f64> {
        if self.chans[c].cdr.is_some() {
            return self.fill_cdr(c, m, no);
        }
        let ch = &mut self.chans[c];
        let (cells, needed) = (&mut self.cells, &self.needed);
        let mut time = None;
        let mut next = 0;
        let scanned = flat_json::scan(&m.data, |k, v| {
            let v = Field::Json(v);
            if k == "time" {
                if time.is_some() {
                    return Err("field `time` twice".to_string());
                }
                time = Some(finite(k, v)?);
                return Ok(());
            }
            // Fields come in the first message's order; look further only when they do not.
            let pos = if ch.fields.get(next).is_some_and(|f| f == k) {
                next
            } else {
                ch.lookup.get(k).copied().ok_or_else(|| {
                    format!(
                        "field `{k}` is not in the channel's first message (fields: {})",
                        list(&ch.fields)
                    )
                })?
            };
            next = pos + 1;
            if ch.stamp[pos] == no {
                return Err(format!("field `{k}` twice"));
            }
            ch.stamp[pos] = no;
            if needed[ch.column[pos]] {
                cells[ch.column[pos]] = finite(k, v)?;
            }
            Ok(())
        });
        if let Err(w) = scanned {
            return Err(self.err(m, no, time, w));
        }
        let Some(t) = time else {
            return Err(self.err(
                m,
                no,
                None,
                "misses field `time` (the simulation time [s], in every message cosim writes)",
            ));
        };
        let ch = &self.chans[c];
        if let Some(p) = ch.stamp.iter().position(|&s| s != no) {
            return Err(self.err(m, no, Some(t), format!("misses field `{}`", ch.fields[p])));
        }
        self.cells[0] = t;
        Ok(t)
    }

    /// [`Self::fill`] for a CDR channel: the schema fixes every field's
    /// place, so no name is looked at (and none can be missing or twice).
    fn fill_cdr(&mut self, c: usize, m: &Msg<'_>, no: u64) -> Result<f64> {
        let ch = &self.chans[c];
        let CdrLayout {
            fields,
            time: ti,
            wanted,
        } = ch.cdr.as_ref().expect("a CDR channel");
        let values = cdr::values(fields.len(), &m.data).map_err(|w| self.err(m, no, None, w))?;
        let t = values.get(*ti);
        if !t.is_finite() {
            return Err(self.err(
                m,
                no,
                None,
                format!("field `time`: value {t} is not finite"),
            ));
        }
        // Branch-free copy; a non-finite value is looked for only when there is one.
        let mut finite = true;
        for &(i, j) in wanted {
            let x = values.get(i);
            finite &= x.is_finite();
            self.values[j] = x;
        }
        if !finite {
            let (i, x) = wanted
                .iter()
                .map(|&(i, _)| (i, values.get(i)))
                .find(|(_, x)| !x.is_finite())
                .expect("a non-finite field");
            let w = format!(
                "field `{}`: value {x} is not finite (NaN/Inf rows cannot be correlated)",
                fields[i]
            );
            return Err(self.err(m, no, Some(t), w));
        }
        self.cells[0] = t;
        Ok(t)
    }

    fn finish(
        mut self,
        map: &ColumnMap,
        signals: &[String],
        sink: &mut RowSink<'_>,
    ) -> Result<TimeAxis> {
        if self.resolved.is_none() {
            if self.first.is_empty() {
                return Err(Error::data(
                    self.path,
                    "no message in the file: the MCAP holds no rows",
                ));
            }
            self.setup(map, signals, sink)?;
        }
        if self.filled > 0 {
            let missing: Vec<String> = self
                .chans
                .iter()
                .zip(&self.have)
                .filter(|(_, h)| !**h)
                .map(|(c, _)| format!("`{}`", c.topic))
                .collect();
            return Err(Error::data(
                self.path,
                format!(
                    "the last time step (t = {} s) has no message on {}",
                    self.row_t,
                    missing.join(", ")
                ),
            ));
        }
        self.axis.finish().map_err(|m| Error::data(self.path, m))
    }
}

/// A field's value: JSON text, or a CDR f64.
#[derive(Debug, Clone, Copy)]
enum Field<'a> {
    Json(Value<'a>),
    Binary(f64),
}

/// The fields of a message, by its channel's encoding (`cdr`: the schema's fields).
fn scan<'a>(
    m: &'a Msg<'_>,
    cdr: Option<&[String]>,
    mut field: impl FnMut(&str, Field<'a>) -> std::result::Result<(), String>,
) -> std::result::Result<(), String> {
    match cdr {
        Some(fields) => cdr::scan(fields, &m.data, |k, x| field(k, Field::Binary(x))),
        None => flat_json::scan(&m.data, |k, v| field(k, Field::Json(v))),
    }
}

/// The schema's fields of a CDR channel; `None` for JSON.
fn cdr_fields(ch: &Channel<'_>) -> std::result::Result<Option<Vec<String>>, String> {
    if ch.message_encoding != "cdr" {
        return Ok(None);
    }
    let Some(schema) = ch.schema.as_ref() else {
        return Err(
            "a CDR channel without a schema (its fields are named by a `ros2msg` schema)".into(),
        );
    };
    let text = std::str::from_utf8(&schema.data)
        .map_err(|_| format!("schema `{}` is not UTF-8 text", schema.name))?;
    cdr::schema_fields(text)
        .map(Some)
        .map_err(|e| format!("schema `{}`: {e}", schema.name))
}

fn finite(key: &str, v: Field<'_>) -> std::result::Result<f64, String> {
    let v = match v {
        Field::Binary(x) if x.is_finite() => return Ok(x),
        Field::Binary(x) => {
            return Err(format!(
                "field `{key}`: value {x} is not finite (NaN/Inf rows cannot be correlated)"
            ))
        }
        Field::Json(v) => v,
    };
    match v {
        Value::Number(text) => {
            let x = flat_json::number(text);
            if x.is_finite() {
                Ok(x)
            } else {
                Err(format!("field `{key}`: value `{text}` is not finite (NaN/Inf rows cannot be correlated)"))
            }
        }
        Value::NonFinite(tok) => Err(format!(
            "field `{key}`: value `{tok}` is not finite (NaN/Inf rows cannot be correlated)"
        )),
    }
}

/// The `time` field of a message (the first row is grouped by it).
fn message_time(m: &Msg<'_>) -> std::result::Result<f64, String> {
    let mut time = None;
    let cdr = cdr_fields(&m.channel)?;
    scan(m, cdr.as_deref(), |k, v| {
        if k == "time" {
            time = Some(finite(k, v)?);
        }
        Ok(())
    })?;
    time.ok_or_else(|| {
        "misses field `time` (the simulation time [s], in every message cosim writes)".to_string()
    })
}

/// JSON messages with a JSON Schema or none, or CDR messages with a
/// `ros2msg` schema.
fn check_encoding(ch: &Channel<'_>) -> std::result::Result<(), String> {
    match (ch.message_encoding.as_str(), &ch.schema) {
        ("json", Some(s)) if s.encoding != "jsonschema" => Err(format!("schema `{}` has encoding `{}`; diagnose reads JSON channels with schema encoding `jsonschema` (or no schema)", s.name, s.encoding)),
        ("json", _) => Ok(()),
        ("cdr", Some(s)) if s.encoding != "ros2msg" => Err(format!("schema `{}` has encoding `{}`; diagnose reads CDR channels with a `ros2msg` schema of float64 fields", s.name, s.encoding)),
        ("cdr", _) => Ok(()),
        (other, _) => Err(format!("message encoding `{other}` is not supported (diagnose reads CDR and JSON channels, as cosim writes them)")),
    }
}

/// cosim's `csv_columns` (one CSV header per field, in field order) when it
/// fits the fields, else `<topic>.<field>` (a nested field as it is named:
/// `plant.d1_y`).
fn column_names(ch: &Arc<Channel<'_>>, fields: &[String]) -> Vec<String> {
    let listed: Option<Vec<String>> = ch
        .metadata
        .get("csv_columns")
        .and_then(|s| serde_json::from_str(s).ok());
    if let Some(cols) = listed {
        // A nested field (`plant.d1_y`) fits by its own name.
        let fits = cols.len() == fields.len()
            && cols.iter().zip(fields).all(|(c, f)| {
                let leaf = f.rsplit('.').next().unwrap_or(f);
                c == leaf || c.strip_suffix(leaf).is_some_and(|p| p.ends_with('.'))
            });
        if fits {
            return cols;
        }
    }
    let topic = ch.topic.trim_start_matches('/');
    fields
        .iter()
        .map(|f| {
            if topic.is_empty() || f.contains('.') {
                f.clone()
            } else {
                format!("{topic}.{f}")
            }
        })
        .collect()
}

/// At most 20 names, for a message.
fn list(names: &[String]) -> String {
    let mut s = names
        .iter()
        .take(20)
        .map(String::as_str)
        .collect::<Vec<_>>()
        .join(", ");
    if names.len() > 20 {
        s.push_str(", ...");
    }
    s
}
