//! ROS 2 CDR messages of float64 fields, as cosim writes its binary MCAP
//! channels: a `ros2msg` schema lists the fields (`float64 d1_y  # ...`),
//! a message is the 4-byte encapsulation header of little-endian CDR and
//! one little-endian f64 per field in the schema's order (8-aligned from
//! the start of the payload, so without padding).
//!
//! Only that layout is read: another field type, a constant, big-endian
//! CDR or a message of another length is refused with what it is, never
//! read as other numbers.

/// The encapsulation header of little-endian plain CDR.
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// The field names of a `ros2msg` schema of float64 fields, in order.
pub fn schema_fields(text: &str) -> Result<Vec<String>, String> {
    let mut fields: Vec<String> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with("===") || line.starts_with("MSG:") {
            return Err(format!("schema line {}: `{line}`: nested message definitions are not read (cosim's schemas are float64 fields only)", k + 1));
        }
        let mut parts = line.split_whitespace();
        let (ty, name) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
        if ty != "float64" {
            return Err(format!("schema line {}: `{line}`: field type `{ty}` (diagnose reads float64 fields, as cosim writes them)", k + 1));
        }
        let ident = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ident || parts.next().is_some() || name.contains('=') {
            return Err(format!(
                "schema line {}: `{line}`: not a `float64 name` field",
                k + 1
            ));
        }
        if fields.iter().any(|f| f == name) {
            return Err(format!("schema line {}: field `{name}` twice", k + 1));
        }
        fields.push(name.to_string());
    }
    if fields.is_empty() {
        return Err("the schema has no fields".into());
    }
    Ok(fields)
}

/// The f64 fields of a message of `n` fields, header and length checked.
pub fn values(n: usize, data: &[u8]) -> Result<Values<'_>, String> {
    check(n, data)?;
    Ok(Values(&data[4..]))
}

/// A checked message's fields.
#[derive(Debug, Clone, Copy)]
pub struct Values<'a>(&'a [u8]);

impl<'a> Values<'a> {
    /// Field `i` of the schema (`i` below the `n` checked).
    pub fn get(self, i: usize) -> f64 {
        f64::from_le_bytes(self.0[8 * i..8 * i + 8].try_into().expect("8 bytes"))
    }

    /// `(schema index, value)` in schema order.
    pub fn enumerate_fields(self) -> impl Iterator<Item = (usize, f64)> + 'a {
        self.0
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
            .enumerate()
    }
}

/// Calls `field(name, value)` for each field of `data` in schema order.
pub fn scan(
    fields: &[String],
    data: &[u8],
    mut field: impl FnMut(&str, f64) -> Result<(), String>,
) -> Result<(), String> {
    check(fields.len(), data)?;
    for (name, b) in fields.iter().zip(data[4..].chunks_exact(8)) {
        field(name, f64::from_le_bytes(b.try_into().expect("8 bytes")))?;
    }
    Ok(())
}

/// The header is little-endian CDR and the length is `4 + 8 n`.
fn check(n: usize, data: &[u8]) -> Result<(), String> {
    let need = 4 + 8 * n;
    if data.len() < 4 {
        return Err(format!(
            "a CDR message of {} bytes: shorter than its 4-byte header",
            data.len()
        ));
    }
    if data[..4] != CDR_LE {
        let what = if data[..2] == [0x00, 0x00] {
            "big-endian CDR (diagnose reads little-endian, as cosim writes it)".to_string()
        } else {
            format!(
                "the header {:02x} {:02x} {:02x} {:02x} is not little-endian CDR (00 01 00 00)",
                data[0], data[1], data[2], data[3]
            )
        };
        return Err(what);
    }
    if data.len() != need {
        return Err(format!(
            "a CDR message of {} bytes where the schema's {n} float64 fields take {need}",
            data.len()
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_and_message() {
        let f = schema_fields("# a record\nfloat64 time  # [s]\n\nfloat64 d1_y # disc 1 [m]\n")
            .unwrap();
        assert_eq!(f, ["time", "d1_y"]);
        let mut msg = CDR_LE.to_vec();
        msg.extend(0.25f64.to_le_bytes());
        msg.extend((-1e-7f64).to_le_bytes());
        let mut got = Vec::new();
        scan(&f, &msg, |k, v| {
            got.push((k.to_string(), v));
            Ok(())
        })
        .unwrap();
        assert_eq!(
            got,
            [("time".to_string(), 0.25), ("d1_y".to_string(), -1e-7)]
        );
        for (bytes, needle) in [
            (
                &msg[..msg.len() - 1],
                "19 bytes where the schema's 2 float64 fields take 20",
            ),
            (&msg[..3], "shorter than its 4-byte header"),
        ] {
            let e = scan(&f, bytes, |_, _| Ok(())).unwrap_err();
            assert!(e.contains(needle), "{e}");
        }
        let mut be = msg.clone();
        be[1] = 0x00;
        assert!(scan(&f, &be, |_, _| Ok(()))
            .unwrap_err()
            .contains("big-endian"));
        for (schema, needle) in [
            ("int32 count", "field type `int32`"),
            ("float64 a\nfloat64 a", "field `a` twice"),
            ("float64 PI=3.14", "not a `float64 name`"),
            ("", "no fields"),
            ("float64 a\n===\nMSG: x/y", "nested"),
        ] {
            let e = schema_fields(schema).unwrap_err();
            assert!(e.contains(needle), "{schema}: {e}");
        }
    }
}
