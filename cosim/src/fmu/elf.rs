//! A sanity check of an FMU's ELF shared library before `dlopen`.
//!
//! The dynamic loader maps every `PT_LOAD` segment with `mmap`; pages past
//! the end of a truncated file are mapped anyway and the first touch of one
//! raises SIGBUS, killing the master instead of reporting a corrupt FMU. So
//! the headers are checked against the file length first: wrong magic,
//! class, byte order or machine, and any program header or section header
//! table reaching past the end, are reported as bad input.

/// `EM_X86_64` and `EM_AARCH64` from the ELF specification.
const EM_X86_64: u16 = 62;
const EM_AARCH64: u16 = 183;
/// Size of the ELF64 file header and of one ELF64 program header.
const EHDR_LEN: usize = 64;
const PHDR_LEN: u64 = 56;

/// The machine this build of cosim can load, if it knows one.
fn host_machine() -> Option<(u16, &'static str)> {
    if cfg!(target_arch = "x86_64") {
        Some((EM_X86_64, "x86-64"))
    } else if cfg!(target_arch = "aarch64") {
        Some((EM_AARCH64, "AArch64"))
    } else {
        None
    }
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    let mut x = [0u8; 8];
    x.copy_from_slice(&b[at..at + 8]);
    u64::from_le_bytes(x)
}

/// Checks a 64-bit little-endian ELF image (`bytes` is the whole file).
/// The error says what is wrong, without the file name.
pub fn check(bytes: &[u8]) -> Result<(), String> {
    let len = bytes.len() as u64;
    if bytes.len() < 4 || &bytes[..4] != b"\x7fELF" {
        return Err("is not an ELF shared library (no \\x7fELF magic)".into());
    }
    if bytes.len() < EHDR_LEN {
        return Err(format!(
            "is truncated: the ELF header needs {EHDR_LEN} bytes, file has {len} bytes"
        ));
    }
    if bytes[4] != 2 {
        return Err(format!(
            "is not a 64-bit ELF file (EI_CLASS = {})",
            bytes[4]
        ));
    }
    if bytes[5] != 1 {
        return Err(format!(
            "is not a little-endian ELF file (EI_DATA = {})",
            bytes[5]
        ));
    }
    let machine = u16_at(bytes, 18);
    if let Some((want, name)) = host_machine() {
        if machine != want {
            return Err(format!(
                "is built for ELF machine {machine}, not {name} ({want})"
            ));
        }
    }
    let (phoff, shoff) = (u64_at(bytes, 32), u64_at(bytes, 40));
    let (phentsize, phnum) = (u64::from(u16_at(bytes, 54)), u64::from(u16_at(bytes, 56)));
    let (shentsize, shnum) = (u64::from(u16_at(bytes, 58)), u64::from(u16_at(bytes, 60)));
    if phnum > 0 && phentsize < PHDR_LEN {
        return Err(format!(
            "has a corrupt ELF header (program header size {phentsize} < {PHDR_LEN})"
        ));
    }
    let table_end = phoff.saturating_add(phentsize * phnum);
    if table_end > len {
        return Err(format!(
            "is truncated: the program header table ends at byte {table_end}, file has {len} bytes"
        ));
    }
    for i in 0..phnum {
        // phoff + i * phentsize + PHDR_LEN <= table_end <= len: in bounds.
        let at = (phoff + i * phentsize) as usize;
        let (offset, filesz) = (u64_at(bytes, at + 8), u64_at(bytes, at + 32));
        let end = offset.saturating_add(filesz);
        if end > len {
            return Err(format!(
                "is truncated: segment {i} ends at byte {end}, file has {len} bytes"
            ));
        }
    }
    // e_shnum = 0 with a table means more than 0xff00 sections (the count
    // is in section 0): at least that first entry must be there.
    let sections = if shnum == 0 && shoff != 0 { 1 } else { shnum };
    let sh_end = shoff.saturating_add(shentsize * sections);
    if shoff != 0 && sh_end > len {
        return Err(format!(
            "is truncated: the section header table ends at byte {sh_end}, file has {len} bytes"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimal ELF64 image: header, one PT_LOAD of `filesz` bytes at 120,
    /// and a section header table of two 64-byte entries at `shoff`.
    fn image(len: usize, filesz: u64, shoff: u64) -> Vec<u8> {
        let mut b = vec![0u8; len.max(EHDR_LEN + PHDR_LEN as usize)];
        b[..4].copy_from_slice(b"\x7fELF");
        b[4] = 2;
        b[5] = 1;
        b[18..20].copy_from_slice(&host_machine().map_or(0, |m| m.0).to_le_bytes());
        b[32..40].copy_from_slice(&64u64.to_le_bytes());
        b[40..48].copy_from_slice(&shoff.to_le_bytes());
        b[54..56].copy_from_slice(&(PHDR_LEN as u16).to_le_bytes());
        b[56..58].copy_from_slice(&1u16.to_le_bytes());
        b[58..60].copy_from_slice(&64u16.to_le_bytes());
        b[60..62].copy_from_slice(&2u16.to_le_bytes());
        b[64 + 8..64 + 16].copy_from_slice(&120u64.to_le_bytes());
        b[64 + 32..64 + 40].copy_from_slice(&filesz.to_le_bytes());
        b.truncate(len);
        b
    }

    #[test]
    fn a_whole_image_passes() {
        assert_eq!(check(&image(400, 100, 272)), Ok(()));
    }

    #[test]
    fn truncation_and_wrong_headers_are_named() {
        assert_eq!(
            check(&image(219, 100, 0)),
            Err("is truncated: segment 0 ends at byte 220, file has 219 bytes".into())
        );
        assert_eq!(
            check(&image(399, 100, 272)),
            Err(
                "is truncated: the section header table ends at byte 400, file has 399 bytes"
                    .into()
            )
        );
        assert!(check(&image(100, 0, 0))
            .unwrap_err()
            .contains("program header table ends at byte 120"));
        assert!(check(&image(40, 0, 0))
            .unwrap_err()
            .contains("the ELF header needs 64 bytes"));
        assert!(check(b"PK\x03\x04 a zip")
            .unwrap_err()
            .contains("not an ELF"));
        let mut b = image(400, 100, 272);
        b[4] = 1;
        assert!(check(&b).unwrap_err().contains("not a 64-bit"));
        let mut b = image(400, 100, 272);
        b[18] ^= 0xff;
        if host_machine().is_some() {
            assert!(check(&b).unwrap_err().contains("is built for ELF machine"));
        }
    }
}
