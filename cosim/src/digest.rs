//! FNV-1a digests: a cheap fingerprint of an FMU archive or a scenario, so
//! a resumed campaign can tell that a finished case was made with the same
//! inputs. Not a cryptographic hash (nothing here is adversarial).

/// FNV-1a (64 bit) of `bytes`, as 16 hex digits.
pub fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}
