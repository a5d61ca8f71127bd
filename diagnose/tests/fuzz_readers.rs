//! Property tests ("fuzzing") of the two record readers, CSV and MCAP: on
//! any input the reader returns rows or an error naming the file, never
//! panics and never hangs. The kept corpus (tests/corpus/{csv,mcap}/) is
//! replayed first: `ok-*` must read, `bad-*` must be refused, `found-*`
//! (minimized inputs that once failed) must not panic. Then, from a fixed
//! seed (deterministic; `DIAGNOSE_FUZZ_SEED` / `DIAGNOSE_FUZZ_CASES` for a
//! longer session): arbitrary bytes; byte mutations of the corpus
//! (truncation, flips, inserted `NaN`/`inf`/separators, deletions, shuffled
//! lines, header edits); and generated records with edits whose outcome is
//! known: unedited or benign edits (field order, white space) must give back
//! exactly the rows written, harmful ones (NaN, a missing field or message,
//! a repeated message, a shifted time) must be refused.

#[path = "support/mcapgen.rs"]
mod mcapgen;

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use diagnose::data::{csv, mcap, ReadOptions};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Csv,
    Mcap,
}

type Rows = Vec<(u64, Vec<u64>)>;

const SIGNALS: [&str; 3] = ["d1_y", "d2_y", "x_y1_1"];

/// One read, rows as bit patterns.
fn read(kind: Kind, bytes: Vec<u8>) -> Result<Rows, String> {
    let signals: Vec<String> = SIGNALS.iter().map(|s| s.to_string()).collect();
    let read = ReadOptions::default();
    let mut rows = Vec::new();
    let mut sink = |r: diagnose::data::Row<'_>| {
        rows.push((
            r.t.to_bits(),
            r.values.iter().map(|v| v.to_bits()).collect(),
        ));
        Ok(())
    };
    let src = Cursor::new(bytes);
    let got = match kind {
        Kind::Csv => csv::read_from(Path::new("fuzz.csv"), src, &read, &signals, &mut sink),
        Kind::Mcap => mcap::read_from(
            Path::new("fuzz.mcap"),
            src,
            &read.columns,
            &signals,
            &mut sink,
        ),
    };
    got.map(|_| rows).map_err(|e| e.to_string())
}

/// [`read`] on a watchdog thread: a panic or a hang (no answer in 20 s for
/// a few kB, a thousand times the usual) fails the case; an error must
/// name the file.
fn checked(kind: Kind, bytes: &[u8]) -> Result<Result<Rows, String>, TestCaseError> {
    let (tx, rx) = mpsc::channel();
    let bytes = bytes.to_vec();
    let worker = std::thread::spawn(move || {
        let _ = tx.send(read(kind, bytes));
    });
    match rx.recv_timeout(Duration::from_secs(20)) {
        Ok(r) => {
            worker
                .join()
                .map_err(|_| TestCaseError::fail("the reader thread panicked after answering"))?;
            if let Err(m) = &r {
                let name = if kind == Kind::Csv {
                    "fuzz.csv: "
                } else {
                    "fuzz.mcap: "
                };
                prop_assert!(
                    m.starts_with(name) && m.len() > name.len(),
                    "an error names the file and the problem: {m}"
                );
            }
            if let Ok(rows) = &r {
                prop_assert!(rows.len() >= 2, "a record has two rows at least");
                for (t, v) in rows {
                    prop_assert!(
                        f64::from_bits(*t).is_finite()
                            && v.iter().all(|x| f64::from_bits(*x).is_finite()),
                        "rows are finite"
                    );
                }
                prop_assert!(
                    rows.windows(2)
                        .all(|w| f64::from_bits(w[1].0) > f64::from_bits(w[0].0)),
                    "time increases"
                );
            }
            Ok(r)
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            let why = worker
                .join()
                .err()
                .and_then(|p| {
                    p.downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                })
                .unwrap_or_default();
            Err(TestCaseError::fail(format!("the reader panicked: {why}")))
        }
        Err(mpsc::RecvTimeoutError::Timeout) => Err(TestCaseError::fail(
            "the reader did not finish in 20 s (hangs)",
        )),
    }
}

fn corpus(kind: Kind) -> Vec<(String, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/corpus")
        .join(if kind == Kind::Csv { "csv" } else { "mcap" });
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.extension().is_none_or(|e| e != "md"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

fn runner(salt: u64) -> TestRunner {
    let cases = std::env::var("DIAGNOSE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(400);
    let seed: u64 = std::env::var("DIAGNOSE_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_240_601);
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&salt.to_le_bytes());
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &key))
}

fn run(name: &str, mut r: TestRunner, strategy: impl Strategy<Value = Vec<u8>>, kind: Kind) {
    if let Err(e) = r.run(&strategy, |bytes| checked(kind, &bytes).map(|_| ())) {
        panic!("{name}: {e}\n(save the minimal input printed above as tests/corpus/{}/found-<what>.{}, fix, rerun)", if kind == Kind::Csv { "csv" } else { "mcap" }, if kind == Kind::Csv { "csv" } else { "mcap" });
    }
}

#[test]
fn corpus_replays() {
    for kind in [Kind::Csv, Kind::Mcap] {
        let files = corpus(kind);
        assert!(
            files.iter().filter(|(n, _)| n.starts_with("ok-")).count() >= 2,
            "{kind:?}: seeds present"
        );
        for (name, bytes) in files {
            let r = checked(kind, &bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
            if name.starts_with("ok-") {
                assert!(r.is_ok(), "{name} must read: {r:?}");
            } else if name.starts_with("bad-") {
                assert!(r.is_err(), "{name} must be refused");
            }
        }
    }
}

#[test]
fn every_truncation_of_an_mcap_is_refused() {
    for (name, bytes) in corpus(Kind::Mcap)
        .into_iter()
        .filter(|(n, _)| n.starts_with("ok-"))
    {
        for cut in 0..bytes.len() {
            let r = checked(Kind::Mcap, &bytes[..cut])
                .unwrap_or_else(|e| panic!("{name} cut at {cut}: {e}"));
            let m = r.expect_err(&format!("{name} cut at {cut} bytes must be refused"));
            assert!(
                m.contains("truncated MCAP") || (cut == 0 && m.contains("empty file")),
                "{name} cut at {cut}: {m}"
            );
        }
    }
}

/// A CSV cut at any byte (a recorder killed mid-write) reads as the rows
/// whose line ends it holds, bit for bit, and never as a row cut short:
/// `...,3.716119` of `3.716119e-7` must not become a sample. Under
/// `strict` every cut inside a row is refused and names the cut.
#[test]
fn every_cut_of_a_csv_keeps_the_whole_rows_only() {
    let signals: Vec<String> = SIGNALS.iter().map(|s| s.to_string()).collect();
    for (name, bytes) in corpus(Kind::Csv)
        .into_iter()
        .filter(|(n, _)| n.starts_with("ok-"))
    {
        let full = checked(Kind::Csv, &bytes)
            .unwrap()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let header_end = bytes.iter().position(|&b| b == b'\n').unwrap() + 1;
        for cut in header_end..bytes.len() {
            let prefix = &bytes[..cut];
            // Data lines ended inside the prefix (a CRLF cut before its LF is ended).
            let mut ended = prefix[header_end..].iter().filter(|&&b| b == b'\n').count();
            if prefix.last() == Some(&b'\r') {
                ended += 1;
            }
            let got =
                checked(Kind::Csv, prefix).unwrap_or_else(|e| panic!("{name} cut at {cut}: {e}"));
            match got {
                Ok(rows) => {
                    assert_eq!(rows.len(), ended, "{name} cut at {cut}: rows");
                    assert_eq!(rows[..], full[..ended], "{name} cut at {cut}: values");
                }
                // Fewer than two whole rows: too short to be a record.
                Err(e) => assert!(
                    ended < 2 && e.contains("data row"),
                    "{name} cut at {cut}: {e}"
                ),
            }
            let mid_row = !matches!(prefix.last(), Some(b'\n' | b'\r'));
            let mut rows = 0;
            let strict = csv::read_from(
                Path::new("cut.csv"),
                Cursor::new(prefix.to_vec()),
                &ReadOptions {
                    strict: true,
                    ..ReadOptions::default()
                },
                &signals,
                &mut |_| {
                    rows += 1;
                    Ok(())
                },
            );
            if mid_row {
                let e = strict
                    .expect_err(&format!("{name} cut at {cut}: strict"))
                    .to_string();
                assert!(
                    e.contains("cut.csv") && e.contains("cut record"),
                    "{name} cut at {cut}: {e}"
                );
            }
        }
    }
}

#[test]
fn arbitrary_bytes() {
    for kind in [Kind::Csv, Kind::Mcap] {
        let magic = if kind == Kind::Mcap {
            b"\x89MCAP0\r\n".to_vec()
        } else {
            b"time,d1_y,d2_y,x_y1_1\n".to_vec()
        };
        // With the format's opening bytes half the time, so the reader gets past them.
        let s = (any::<bool>(), prop::collection::vec(any::<u8>(), 0..1500))
            .prop_map(move |(head, b)| if head { [magic.clone(), b].concat() } else { b });
        run("arbitrary bytes", runner(kind as u64), s, kind);
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Truncate(prop::sample::Index),
    Flip(prop::sample::Index, u8),
    Insert(prop::sample::Index, Vec<u8>),
    Delete(prop::sample::Index, usize),
    Duplicate(prop::sample::Index, usize),
    SwapLines(prop::sample::Index, prop::sample::Index),
    ShuffleLines(u64),
    Header(prop::sample::Index, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let token = prop_oneof![
        Just(b"NaN".to_vec()),
        Just(b"inf".to_vec()),
        Just(b"-".to_vec()),
        Just(b",".to_vec()),
        Just(b"\n".to_vec()),
        Just(b"\"".to_vec()),
        Just(b"1e999".to_vec()),
        Just(b"null".to_vec()),
        Just(b"}".to_vec()),
        prop::collection::vec(any::<u8>(), 1..9),
    ];
    prop_oneof![
        any::<prop::sample::Index>().prop_map(Mutation::Truncate),
        (any::<prop::sample::Index>(), 1..=255u8).prop_map(|(i, m)| Mutation::Flip(i, m)),
        (any::<prop::sample::Index>(), token).prop_map(|(i, t)| Mutation::Insert(i, t)),
        (any::<prop::sample::Index>(), 1..64usize).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<prop::sample::Index>(), 1..64usize).prop_map(|(i, n)| Mutation::Duplicate(i, n)),
        (any::<prop::sample::Index>(), any::<prop::sample::Index>())
            .prop_map(|(i, j)| Mutation::SwapLines(i, j)),
        any::<u64>().prop_map(Mutation::ShuffleLines),
        (
            any::<prop::sample::Index>(),
            prop::sample::select(vec![
                "time",
                "",
                "d1_y",
                "plant.d1_y",
                "controller.x_y1_1",
                "x",
                "\"q\"\"",
                "d1_y,d1_y"
            ])
        )
            .prop_map(|(i, h)| Mutation::Header(i, h)),
    ]
}

fn apply(mut b: Vec<u8>, m: &Mutation) -> Vec<u8> {
    let at = |i: &prop::sample::Index, len: usize| if len == 0 { 0 } else { i.index(len) };
    match m {
        Mutation::Truncate(i) => b.truncate(at(i, b.len())),
        Mutation::Flip(i, mask) => {
            if !b.is_empty() {
                let k = at(i, b.len());
                b[k] ^= mask;
            }
        }
        Mutation::Insert(i, t) => {
            let k = at(i, b.len() + 1);
            b.splice(k..k, t.iter().copied());
        }
        Mutation::Delete(i, n) => {
            let k = at(i, b.len());
            b.drain(k..(k + n).min(b.len()));
        }
        Mutation::Duplicate(i, n) => {
            let k = at(i, b.len());
            let piece = b[k..(k + n).min(b.len())].to_vec();
            b.splice(k..k, piece);
        }
        Mutation::SwapLines(i, j) => {
            let mut lines: Vec<Vec<u8>> = b.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
            let (x, y) = (at(i, lines.len()), at(j, lines.len()));
            lines.swap(x, y);
            b = lines.join(&b'\n');
        }
        Mutation::ShuffleLines(seed) => {
            let mut lines: Vec<Vec<u8>> = b.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
            let mut x = seed | 1;
            for k in (1..lines.len()).rev() {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                lines.swap(k, (x % (k as u64 + 1)) as usize);
            }
            b = lines.join(&b'\n');
        }
        Mutation::Header(i, h) => {
            let end = b.iter().position(|&c| c == b'\n').unwrap_or(b.len());
            let mut cols: Vec<Vec<u8>> =
                b[..end].split(|&c| c == b',').map(<[u8]>::to_vec).collect();
            let k = at(i, cols.len());
            cols[k] = h.as_bytes().to_vec();
            let head = cols.join(&b',');
            b.splice(..end, head);
        }
    }
    b
}

#[test]
fn mutated_corpus() {
    for kind in [Kind::Csv, Kind::Mcap] {
        let seeds: Vec<Vec<u8>> = corpus(kind)
            .into_iter()
            .filter(|(n, _)| n.starts_with("ok-"))
            .map(|(_, b)| b)
            .collect();
        let s = (
            prop::sample::select(seeds),
            prop::collection::vec(mutation(), 1..5),
        )
            .prop_map(|(seed, ms)| ms.iter().fold(seed, apply));
        run("mutated corpus", runner(10 + kind as u64), s, kind);
    }
}

/// Edits of a generated record whose effect is known.
#[derive(Debug, Clone)]
enum Edit {
    /// Same values: fields in another order (MCAP), white space and CRLF.
    Benign(prop::sample::Index),
    /// A field's value becomes this non-finite token.
    NonFinite(prop::sample::Index, &'static str),
    DropField(prop::sample::Index),
    /// MCAP: a message lost or sent twice. CSV: a row lost is not an error, so: a row's fields swapped with its neighbour's time.
    DropMessage(prop::sample::Index),
    RepeatMessage(prop::sample::Index),
    /// A message's (CSV: a row's) time moved by this many sevenths of the step.
    Shift(prop::sample::Index, i8),
}

impl Edit {
    fn benign(&self) -> bool {
        matches!(self, Edit::Benign(_))
    }
}

/// Up to two benign edits, then at most one harmful (two harmful ones may cancel).
fn edits() -> impl Strategy<Value = Vec<Edit>> {
    (
        prop::collection::vec(any::<prop::sample::Index>().prop_map(Edit::Benign), 0..3),
        prop::option::of(harmful()),
    )
        .prop_map(|(mut e, h)| {
            e.extend(h);
            e
        })
}

fn harmful() -> impl Strategy<Value = Edit> {
    prop_oneof![
        1 => (any::<prop::sample::Index>(), prop::sample::select(vec!["NaN", "null", "inf", "-Infinity", "1e999", "-1e400"])).prop_map(|(i, t)| Edit::NonFinite(i, t)),
        1 => any::<prop::sample::Index>().prop_map(Edit::DropField),
        1 => any::<prop::sample::Index>().prop_map(Edit::DropMessage),
        1 => any::<prop::sample::Index>().prop_map(Edit::RepeatMessage),
        1 => (any::<prop::sample::Index>(), prop_oneof![-20..=-1i8, 1..=20i8]).prop_map(|(i, k)| Edit::Shift(i, k)),
    ]
}

/// A message or CSV row as (time, named values), before it is written.
type Item = (String, Vec<(String, String)>);

fn generated(kind: Kind) -> impl Strategy<Value = (String, Vec<u8>, Option<Rows>)> {
    (3..40usize, any::<u64>(), prop::sample::select(vec![1e-4, 4e-4, 1e-3, 0.01, 0.1, 1.0]), any::<bool>(), prop::option::of(64u64..2048), any::<bool>(), edits()).prop_map(move |(n, seed, dt, zstd, chunk, crcs, edits)| {
        let tw = mcapgen::twin(n, dt, seed, mcapgen::Options { zstd, chunk_size: chunk, crcs });
        let f = |v: f64| format!("{v:e}");
        // Items: MCAP: one per message; CSV: one per row.
        let mut items: Vec<(usize, Item)> = Vec::new();
        for (t, v) in &tw.rows {
            if kind == Kind::Mcap {
                items.push((0, (f(*t), vec![("d1_y".into(), f(v[0])), ("d2_y".into(), f(v[1]))])));
                items.push((1, (f(*t), vec![("x_y1_1".into(), f(v[2]))])));
            } else {
                items.push((0, (f(*t), vec![("d1_y".into(), f(v[0])), ("d2_y".into(), f(v[1])), ("controller.x_y1_1".into(), f(v[2]))])));
            }
        }
        let mut spaced = vec![false; items.len()];
        for e in &edits {
            match e {
                Edit::Benign(i) => {
                    let k = i.index(items.len());
                    items[k].1 .1.reverse();
                    spaced[k] = true;
                }
                Edit::NonFinite(i, tok) => {
                    let k = i.index(items.len());
                    let fields = &mut items[k].1 .1;
                    if !fields.is_empty() {
                        let j = i.index(fields.len());
                        fields[j].1 = tok.to_string();
                    }
                }
                Edit::DropField(i) => {
                    let k = i.index(items.len());
                    if !items[k].1 .1.is_empty() {
                        items[k].1 .1.remove(0);
                    }
                }
                Edit::DropMessage(i) => {
                    let k = i.index(items.len());
                    if kind == Kind::Mcap {
                        items.remove(k);
                    } else {
                        items[k].1 .1.pop();
                    }
                }
                Edit::RepeatMessage(i) => {
                    let k = i.index(items.len());
                    let it = items[k].clone();
                    items.insert(k + 1, it);
                    spaced.insert(k + 1, false);
                }
                Edit::Shift(i, s) => {
                    let k = i.index(items.len());
                    let t: f64 = items[k].1 .0.parse().unwrap();
                    items[k].1 .0 = f(t + dt * f64::from(*s) / 7.0);
                }
            }
        }
        let expect = edits.iter().all(Edit::benign).then(|| tw.rows.iter().map(|(t, v)| (t.to_bits(), v.iter().map(|x| x.to_bits()).collect())).collect());
        let bytes = match kind {
            Kind::Mcap => {
                let messages: Vec<(usize, u64, String)> = items
                    .iter()
                    .zip(&spaced)
                    .map(|((c, (t, fields)), sp)| {
                        let sep = if *sp { " ,\n\t" } else { "," };
                        let mut body = format!("{{\"time\":{t}");
                        for (k, v) in fields {
                            body.push_str(&format!("{sep}\"{k}\"{}:{v}", if *sp { " " } else { "" }));
                        }
                        body.push('}');
                        (*c, 0, body)
                    })
                    .collect();
                mcapgen::write(&tw.chans, &messages, mcapgen::Options { zstd, chunk_size: chunk, crcs })
            }
            Kind::Csv => {
                let mut s = String::from("time,d1_y,d2_y,controller.x_y1_1\n");
                for ((_, (t, fields)), sp) in items.iter().zip(&spaced) {
                    // The CSV's columns are positional: a benign edit adds spaces and CRLF only.
                    let mut fields = fields.clone();
                    if *sp {
                        fields.sort_by_key(|(k, _)| ["d1_y", "d2_y", "controller.x_y1_1"].iter().position(|c| c == k));
                    }
                    let cells: Vec<String> = std::iter::once(t.clone()).chain(fields.into_iter().map(|(_, v)| v)).map(|c| if *sp { format!(" {c} ") } else { c }).collect();
                    s.push_str(&cells.join(","));
                    s.push_str(if *sp { "\r\n" } else { "\n" });
                }
                s.into_bytes()
            }
        };
        (format!("{n} rows, dt {dt} s, zstd {zstd}, chunk {chunk:?}, crcs {crcs}, edits {edits:?}"), bytes, expect)
    })
}

#[test]
fn generated_records_with_known_outcome() {
    for kind in [Kind::Csv, Kind::Mcap] {
        let mut r = runner(20 + kind as u64);
        let result = r.run(&generated(kind), |(what, bytes, expect)| {
            let _ = &what;
            let got = checked(kind, &bytes)?;
            match expect {
                Some(rows) => prop_assert_eq!(
                    got,
                    Ok(rows),
                    "unedited or benignly edited: the rows written"
                ),
                None => prop_assert!(
                    got.is_err(),
                    "a harmful edit must be refused, got {} rows",
                    got.as_ref().map_or(0, Vec::len)
                ),
            }
            Ok(())
        });
        if let Err(e) = result {
            panic!("{kind:?}: {e}");
        }
    }
}

/// Regenerates the synthetic MCAP seeds of the corpus (the `ok-cosim-*`
/// seeds are cosim's own output, see tests/corpus/README.md):
/// `cargo test --release -p diagnose --test fuzz_readers -- --ignored write_seed_corpus`.
#[test]
#[ignore]
fn write_seed_corpus() {
    use mcapgen::{payload, twin, write, Options};
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/mcap");
    // Uncompressed, no CRCs, small chunks: byte flips reach the JSON.
    let plain = Options {
        zstd: false,
        chunk_size: Some(256),
        crcs: false,
    };
    let tw = twin(12, 1e-3, 9, plain);
    std::fs::write(dir.join("ok-plain-nocrc.mcap"), &tw.mcap).unwrap();
    std::fs::write(
        dir.join("ok-zstd-chunks.mcap"),
        twin(
            12,
            1e-3,
            9,
            Options {
                zstd: true,
                chunk_size: Some(512),
                crcs: true,
            },
        )
        .mcap,
    )
    .unwrap();
    std::fs::write(
        dir.join("bad-truncated.mcap"),
        &tw.mcap[..tw.mcap.len() - 20],
    )
    .unwrap();
    let mut m = tw.mcap.clone();
    m[3] ^= 0x20;
    std::fs::write(dir.join("bad-magic.mcap"), &m).unwrap();
    let messages = |nan_at: Option<usize>| -> Vec<(usize, u64, String)> {
        let mut out = Vec::new();
        for (k, (t, v)) in tw.rows.iter().enumerate() {
            let mut p = payload(*t, &tw.chans[0].fields, &v[..2]);
            if nan_at == Some(k) {
                p = p.replacen(",\"d1_y\":", ",\"d1_y\":NaN,\"_\":", 1);
            }
            out.push((0, 0, p));
            out.push((1, 0, payload(*t, &tw.chans[1].fields, &v[2..])));
        }
        out
    };
    let mut chans = tw.chans.clone();
    chans[1].schema_encoding = "protobuf".into();
    std::fs::write(
        dir.join("bad-protobuf.mcap"),
        write(&chans, &messages(None), plain),
    )
    .unwrap();
    std::fs::write(
        dir.join("bad-nan.mcap"),
        write(&tw.chans, &messages(Some(4)), plain),
    )
    .unwrap();
}
