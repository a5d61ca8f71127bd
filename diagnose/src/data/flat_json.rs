//! Flat JSON objects of numbers, `{"time":0.0002,"d1_y":-6.5e-8}`: the
//! messages of cosim's MCAP channels.
//!
//! Hand-written rather than serde_json so that a number's text goes through
//! `str::parse::<f64>` exactly as in the CSV reader: the same decimal text
//! gives the same f64 bit for bit (serde_json's default float parser is not
//! correctly rounded in every case without its `float_roundtrip` feature,
//! and switching that on would change every crate's serde_json). A flat
//! scanner is also what makes the errors precise (which field, which token).

use std::borrow::Cow;

/// A field's value as written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value<'a> {
    /// A JSON number (grammar checked; parse with [`number`]).
    Number(&'a str),
    /// `null` (how most JSON writers store NaN/Inf), `NaN`, `Infinity`,
    /// `-Infinity`, `inf`: accepted by the scanner so the error can name
    /// the field, refused as a value by the reader.
    NonFinite(&'a str),
}

/// The f64 of a checked JSON number (`1e999` gives inf, like the CSV reader).
pub fn number(text: &str) -> f64 {
    text.parse().unwrap_or(f64::NAN)
}

const NON_FINITE: [&str; 12] = [
    "NaN",
    "-NaN",
    "nan",
    "-nan",
    "Infinity",
    "-Infinity",
    "+Infinity",
    "inf",
    "-inf",
    "+inf",
    "infinity",
    "-infinity",
];

/// Calls `field(key, value)` for each field in order; the first error
/// (the scanner's, with its byte offset, or `field`'s) ends the scan.
pub fn scan<'a>(
    text: &'a [u8],
    mut field: impl FnMut(&str, Value<'a>) -> Result<(), String>,
) -> Result<(), String> {
    let mut s = Scanner { b: text, i: 0 };
    s.ws();
    s.expect(b'{', "`{` (a message is one JSON object)")?;
    s.ws();
    if s.peek() == Some(b'}') {
        s.i += 1;
    } else {
        loop {
            s.ws();
            let key = s.key()?;
            s.ws();
            s.expect(b':', "`:` after a key")?;
            s.ws();
            let value = s.value(&key)?;
            field(&key, value)?;
            s.ws();
            match s.peek() {
                Some(b',') => s.i += 1,
                Some(b'}') => {
                    s.i += 1;
                    break;
                }
                _ => return Err(s.err("`,` or `}`")),
            }
        }
    }
    s.ws();
    if s.i != s.b.len() {
        return Err(format!(
            "not valid JSON: bytes after the object at byte {}",
            s.i
        ));
    }
    Ok(())
}

struct Scanner<'a> {
    b: &'a [u8],
    i: usize,
}

impl<'a> Scanner<'a> {
    fn peek(&self) -> Option<u8> {
        self.b.get(self.i).copied()
    }

    fn ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.i += 1;
        }
    }

    fn err(&self, wanted: &str) -> String {
        match self.peek() {
            None => format!(
                "not valid JSON: the message ends where {wanted} was expected (byte {})",
                self.i
            ),
            Some(c) if c.is_ascii_graphic() => format!(
                "not valid JSON: `{}` at byte {} where {wanted} was expected",
                c as char, self.i
            ),
            Some(c) => format!(
                "not valid JSON: byte 0x{c:02x} at byte {} where {wanted} was expected",
                self.i
            ),
        }
    }

    fn expect(&mut self, c: u8, wanted: &str) -> Result<(), String> {
        if self.peek() == Some(c) {
            self.i += 1;
            Ok(())
        } else {
            Err(self.err(wanted))
        }
    }

    /// A key: a JSON string, decoded (escapes through serde_json, which is exact for strings).
    fn key(&mut self) -> Result<Cow<'a, str>, String> {
        let start = self.i;
        self.expect(b'"', "a key (a JSON string)")?;
        let mut escaped = false;
        loop {
            match self.peek() {
                None => {
                    return Err(format!(
                        "not valid JSON: the key starting at byte {start} is not closed"
                    ))
                }
                Some(b'"') => break,
                Some(b'\\') => {
                    escaped = true;
                    self.i += 2;
                }
                Some(c) if c < 0x20 => {
                    return Err(format!(
                        "not valid JSON: control byte 0x{c:02x} in the key at byte {}",
                        self.i
                    ))
                }
                Some(_) => self.i += 1,
            }
        }
        self.i += 1;
        let raw = &self.b[start..self.i];
        if escaped {
            serde_json::from_slice::<String>(raw)
                .map(Cow::Owned)
                .map_err(|e| format!("not valid JSON: the key at byte {start}: {e}"))
        } else {
            std::str::from_utf8(&raw[1..raw.len() - 1])
                .map(Cow::Borrowed)
                .map_err(|_| format!("not valid JSON: the key at byte {start} is not UTF-8"))
        }
    }

    fn value(&mut self, key: &str) -> Result<Value<'a>, String> {
        let start = self.i;
        let kind = match self.peek() {
            Some(b'"') => "a string",
            Some(b'{') => "an object",
            Some(b'[') => "an array",
            Some(b't' | b'f')
                if self.b[start..].starts_with(b"true")
                    || self.b[start..].starts_with(b"false") =>
            {
                "a boolean"
            }
            None => return Err(self.err("a value")),
            Some(_) => "",
        };
        if !kind.is_empty() {
            return Err(format!(
                "field `{key}`: {kind} is not a number (diagnose reads flat objects of numbers)"
            ));
        }
        while matches!(self.peek(), Some(c) if c.is_ascii_alphanumeric() || matches!(c, b'+' | b'-' | b'.'))
        {
            self.i += 1;
        }
        if self.i == start {
            return Err(self.err("a value"));
        }
        // Only ASCII bytes were taken.
        let tok = std::str::from_utf8(&self.b[start..self.i]).expect("ASCII");
        if is_json_number(tok.as_bytes()) {
            Ok(Value::Number(tok))
        } else if tok == "null" || NON_FINITE.contains(&tok) {
            Ok(Value::NonFinite(tok))
        } else {
            Err(format!(
                "field `{key}`: `{tok}` is not a number (not valid JSON at byte {start})"
            ))
        }
    }
}

/// `-? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?` (RFC 8259).
fn is_json_number(b: &[u8]) -> bool {
    let mut i = 0;
    let digits = |i: &mut usize| {
        let s = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - s
    };
    if b.first() == Some(&b'-') {
        i += 1;
    }
    match b.get(i) {
        Some(b'0') => i += 1,
        Some(b'1'..=b'9') => {
            digits(&mut i);
        }
        _ => return false,
    }
    if b.get(i) == Some(&b'.') {
        i += 1;
        if digits(&mut i) == 0 {
            return false;
        }
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        if digits(&mut i) == 0 {
            return false;
        }
    }
    i == b.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(text: &str) -> Result<Vec<(String, Value<'_>)>, String> {
        let mut out = Vec::new();
        scan(text.as_bytes(), |k, v| {
            out.push((k.to_string(), v));
            Ok(())
        })?;
        Ok(out)
    }

    #[test]
    fn flat_objects_in_order() {
        let f = fields(
            r#" {"time":0.0002, "d1_y" : -6.51386407895919e-8,"a\"b":1E+3,"n":null,"x":NaN} "#,
        )
        .unwrap();
        let keys: Vec<&str> = f.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, ["time", "d1_y", "a\"b", "n", "x"]);
        assert_eq!(f[1].1, Value::Number("-6.51386407895919e-8"));
        assert_eq!(f[3].1, Value::NonFinite("null"));
        assert_eq!(f[4].1, Value::NonFinite("NaN"));
        assert!(fields("{}").unwrap().is_empty());
    }

    #[test]
    fn json_number_grammar_agrees_with_serde_json() {
        for t in [
            "0", "-0", "1", "10", "1.5", "-0.25e-3", "1E5", "01", "1.", ".5", "-", "1e", "1e+",
            "+1", "0x10", "1.5.2", "--1", "1e5.0",
        ] {
            assert_eq!(
                is_json_number(t.as_bytes()),
                serde_json::from_str::<serde_json::Number>(t).is_ok(),
                "{t}"
            );
        }
    }

    #[test]
    fn errors_say_what_and_where() {
        for (text, needle) in [
            (r#"{"a":1"#, "ends where `,` or `}`"),
            (r#"{"a":"x"}"#, "field `a`: a string is not a number"),
            (r#"{"a":[1]}"#, "an array"),
            (r#"{"a":1x}"#, "`1x` is not a number"),
            (r#"{"a":1}{"#, "bytes after the object"),
            (r#"{"a" 1}"#, "`:` after a key"),
            (r#"{"a":1,}"#, "a key"),
            ("", "a message is one JSON object"),
        ] {
            let e = fields(text).unwrap_err();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}
