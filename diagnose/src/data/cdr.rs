//! ROS 2 CDR messages of float64 fields, as cosim writes its binary MCAP
//! records: a `ros2msg` schema lists the fields (`float64 d1_y  # ...`),
//! possibly grouped in nested messages (`cosim/msg/Plant plant`, defined
//! after a `====` line and `MSG: cosim/msg/Plant`, as ROS 2 concatenates
//! the definitions a message depends on); a message is the 4-byte
//! encapsulation header of little-endian CDR and one little-endian f64 per
//! field in the schema's order, nested fields in place (8-aligned from the
//! start of the payload, so without padding).
//!
//! Only that layout is read: another field type, an array, a constant,
//! big-endian CDR or a message of another length is refused with what it
//! is, never read as other numbers.

/// The encapsulation header of little-endian plain CDR.
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Deepest nesting of messages read (cosim writes one level).
const MAX_DEPTH: usize = 8;

/// One message definition of a schema: its type name and its fields as
/// `(type, name, schema line)`.
struct Definition<'a> {
    name: &'a str,
    fields: Vec<(&'a str, &'a str, usize)>,
}

/// The field names of a `ros2msg` schema of float64 fields, in order; the
/// fields of a nested message are named `outer.inner` (`plant.d1_y`).
pub fn schema_fields(text: &str) -> Result<Vec<String>, String> {
    let mut defs = vec![Definition {
        name: "",
        fields: Vec::new(),
    }];
    let mut expect_msg = false;
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with("===") && line.chars().all(|c| c == '=') {
            expect_msg = true;
            continue;
        }
        if expect_msg {
            let Some(name) = line.strip_prefix("MSG:").map(str::trim) else {
                return Err(format!("schema line {}: `{line}`: a `MSG: <type>` line must follow the `===` separator", k + 1));
            };
            if defs.iter().any(|d| d.name == name) {
                return Err(format!(
                    "schema line {}: message `{name}` defined twice",
                    k + 1
                ));
            }
            defs.push(Definition {
                name,
                fields: Vec::new(),
            });
            expect_msg = false;
            continue;
        }
        let mut parts = line.split_whitespace();
        let (ty, name) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
        let ident = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ident || parts.next().is_some() || name.contains('=') || ty.contains('[') {
            return Err(format!(
                "schema line {}: `{line}`: not a `float64 name` field",
                k + 1
            ));
        }
        let def = defs.last_mut().expect("the main definition");
        if def.fields.iter().any(|&(_, f, _)| f == name) {
            return Err(format!("schema line {}: field `{name}` twice", k + 1));
        }
        def.fields.push((ty, name, k + 1));
    }
    let mut fields = Vec::new();
    flatten(&defs, 0, "", 0, &mut fields)?;
    if fields.is_empty() {
        return Err("the schema has no fields".into());
    }
    Ok(fields)
}

/// Appends the float64 fields of definition `d` under `prefix`.
fn flatten(
    defs: &[Definition<'_>],
    d: usize,
    prefix: &str,
    depth: usize,
    out: &mut Vec<String>,
) -> Result<(), String> {
    for &(ty, name, line) in &defs[d].fields {
        let full = format!("{prefix}{name}");
        if ty == "float64" {
            out.push(full);
            continue;
        }
        // A nested message: `pkg/msg/Type`, `pkg/Type` or `Type`, as ROS 2 writes it.
        let short = |t: &str| t.rsplit('/').next().unwrap_or(t).to_string();
        let found = defs[1..]
            .iter()
            .position(|x| x.name == ty)
            .or_else(|| defs[1..].iter().position(|x| short(x.name) == short(ty)));
        let Some(i) = found else {
            return Err(format!("schema line {line}: `{ty} {name}`: field type `{ty}` (diagnose reads float64 fields and messages of them, as cosim writes them)"));
        };
        if depth >= MAX_DEPTH {
            return Err(format!("schema line {line}: `{ty} {name}`: messages nested more than {MAX_DEPTH} deep (a message that contains itself?)"));
        }
        flatten(defs, i + 1, &format!("{full}."), depth + 1, out)?;
    }
    Ok(())
}

/// The f64 fields of a message of `n` fields, header and length checked.
pub fn values(n: usize, data: &[u8]) -> Result<Values<'_>, String> {
    check(n, data)?;
    Ok(Values(data[4..].as_chunks::<8>().0))
}

/// A checked message's fields, 8 bytes each.
#[derive(Debug, Clone, Copy)]
pub struct Values<'a>(&'a [[u8; 8]]);

impl<'a> Values<'a> {
    /// Field `i` of the schema (`i` below the `n` checked).
    pub fn get(self, i: usize) -> f64 {
        f64::from_le_bytes(self.0[i])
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
        let nested = "float64 time\ncosim/msg/Plant plant  # FMU\nController controller\n\
            ====\nMSG: cosim/msg/Plant\nfloat64 d1_y\nfloat64 d2_y\n====\nMSG: cosim/msg/Controller\nfloat64 x_1\n";
        assert_eq!(
            schema_fields(nested).unwrap(),
            ["time", "plant.d1_y", "plant.d2_y", "controller.x_1"]
        );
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
            ("float64[] a", "not a `float64 name`"),
            ("x/T a\n===\nMSG: x/T\nx/T b", "nested more than 8"),
            ("x/T a", "field type `x/T`"),
            ("float64 a\n====\nfloat64 b", "`MSG: <type>` line"),
        ] {
            let e = schema_fields(schema).unwrap_err();
            assert!(e.contains(needle), "{schema}: {e}");
        }
    }
}
