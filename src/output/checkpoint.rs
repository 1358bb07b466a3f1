//! The binary checkpoint container: a header saying which case a file continues, a
//! serde payload, a checksum, and a write that never leaves a torn file.
//!
//! Layout: the magic `SHKBCKPT`, the format version (u32, little-endian), the [`Header`] and
//! the payload, each encoded with postcard (its wire format is specified and stable within
//! postcard 1.x: integers and lengths as varints, every f64 as its 8 raw little-endian
//! bytes, so values come back bit for bit, NaN payloads included), and last an FNV-1a 64
//! checksum (u64, little-endian) of every byte before it.
//!
//! The payload's types are the solvers' own state types: when any of them changes, its
//! layout changes, and the caller's format version must be bumped (an old file is then
//! refused by version rather than misread).

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{Error, Result};

/// The first bytes of every checkpoint.
pub const MAGIC: &[u8; 8] = b"SHKBCKPT";

/// What a checkpoint was written for, checked before its payload is decoded.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Header {
    /// Dimension of the run.
    pub dimension: usize,
    /// The case's identity: the `key = value` pairs (case-file keys) that fix the grid
    /// and the parcel set; a checkpoint only continues a case that agrees on all of them.
    pub identity: Vec<(String, String)>,
    /// Number of parcels in the payload (for the reader to check against it).
    pub parcels: usize,
}

/// FNV-1a, 64 bit: the checksum a checkpoint ends with.
pub(crate) fn checksum(data: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in data {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Writes `header` and `payload` as format `version` to `path`, via a temporary file in
/// the same folder that is synced and then renamed over the old checkpoint, so a crash
/// leaves either the old file or the new one.
pub fn write<P: Serialize>(path: &Path, version: u32, header: &Header, payload: &P) -> Result<()> {
    let encode = |e: postcard::Error| Error::Output(format!("checkpoint {}: {e}", path.display()));
    let mut data = MAGIC.to_vec();
    data.extend_from_slice(&version.to_le_bytes());
    let data = postcard::to_extend(header, data).map_err(encode)?;
    let mut data = postcard::to_extend(payload, data).map_err(encode)?;
    let sum = checksum(&data);
    data.extend_from_slice(&sum.to_le_bytes());

    crate::output::write_file_atomic(path, &data)
}

/// Reads the checkpoint at `path`, of format `version`, written for a run of `dimension`
/// and case `identity`; returns its header and payload.
///
/// Errors: no file there, or one written for another case (a key of `identity` with
/// another value, naming it, or another dimension) → [`Error::Restart`] (exit 2); a file that
/// is not a checkpoint, of another version, truncated, failing its checksum or not
/// decoding as `P` → [`Error::Checkpoint`] (exit 1).
pub fn read<P: DeserializeOwned>(
    path: &Path,
    version: u32,
    dimension: usize,
    identity: &[(String, String)],
) -> Result<(Header, P)> {
    let data = match std::fs::read(path) {
        Ok(d) => d,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(Error::Restart(format!(
                "--restart: no checkpoint at {} (every run of a model with checkpoints \
                 leaves one in its output folder; a run that failed before its first \
                 checkpoint has none)",
                path.display()
            )));
        }
        Err(e) => return Err(Error::io(path, e)),
    };
    let bad = |message: String| Error::Checkpoint {
        path: path.to_path_buf(),
        message,
    };
    let magic = MAGIC.len();
    if data.len() < magic + 4 + 8 || &data[..magic] != MAGIC {
        return Err(bad("no SHKBCKPT header: not a shockbed checkpoint".into()));
    }
    let saved_version = u32::from_le_bytes(data[magic..magic + 4].try_into().unwrap_or([0; 4]));
    if saved_version != version {
        return Err(bad(format!(
            "format version {saved_version}; this shockbed reads version {version} \
             (continue the run with the shockbed release that wrote it, or run it afresh)"
        )));
    }
    let (body, tail) = data.split_at(data.len() - 8);
    if u64::from_le_bytes(tail.try_into().unwrap_or([0; 8])) != checksum(body) {
        return Err(bad(
            "checksum mismatch: the file is corrupt or truncated".into()
        ));
    }
    let decode = |e: postcard::Error| bad(format!("does not decode: {e}"));
    let (header, rest): (Header, _) =
        postcard::take_from_bytes(&body[magic + 4..]).map_err(decode)?;
    check_identity(path, &header, dimension, identity)?;
    let (payload, rest) = postcard::take_from_bytes(rest).map_err(decode)?;
    if !rest.is_empty() {
        return Err(bad(format!("{} unread bytes at the end", rest.len())));
    }
    Ok((header, payload))
}

/// An [`Error::Restart`] naming the first key whose saved value differs from the case's, or the
/// dimension. Keys only one side has are not compared.
fn check_identity(
    path: &Path,
    header: &Header,
    dimension: usize,
    identity: &[(String, String)],
) -> Result<()> {
    let mismatch = |key: &str, saved: &str, now: &str| -> Error {
        Error::Restart(format!(
            "--restart: {} was written for {key} = {saved}, but the case has {key} = {now}; \
             a checkpoint only continues the case it was written for",
            path.display()
        ))
    };
    for (key, saved) in &header.identity {
        if let Some((_, now)) = identity.iter().find(|(k, _)| k == key)
            && now != saved
        {
            return Err(mismatch(key, saved, now));
        }
    }
    if header.dimension != dimension {
        return Err(mismatch(
            "dimension",
            &header.dimension.to_string(),
            &dimension.to_string(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        Header {
            dimension: 2,
            identity: vec![("column.length".into(), "0.02".into())],
            parcels: 3,
        }
    }

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir =
            std::env::temp_dir().join(format!("shockbed-checkpoint-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join("checkpoint.bin")
    }

    #[test]
    fn f64_round_trips_bit_for_bit_nan_payloads_included() {
        let values: Vec<f64> = [
            0x7ff8_0000_0000_0001_u64, // quiet NaN with a payload
            0x7ff0_0000_0000_0001,     // signalling NaN
            0xfff8_dead_beef_0000,     // negative NaN with a payload
            0x8000_0000_0000_0000,     // −0
            0x0000_0000_0000_0001,     // smallest subnormal
            0x7ff0_0000_0000_0000,     // +∞
            1.0f64.to_bits(),
        ]
        .iter()
        .map(|&b| f64::from_bits(b))
        .collect();
        let path = scratch("nan");
        write(&path, 7, &header(), &(values.clone(), [1.5f64, f64::NAN])).unwrap();
        let (h, (back, pair)): (Header, (Vec<f64>, [f64; 2])) =
            read(&path, 7, 2, &header().identity).unwrap();
        assert_eq!(h, header());
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back), bits(&values));
        assert_eq!(bits(&pair), bits(&[1.5, f64::NAN]));
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn refuses_another_case_version_or_a_corrupt_file() {
        let path = scratch("refuse");
        write(&path, 7, &header(), &vec![1.0f64; 100]).unwrap();
        let other = vec![("column.length".to_string(), "0.03".to_string())];
        let e = read::<Vec<f64>>(&path, 7, 2, &other).unwrap_err();
        assert!(matches!(e, Error::Restart(_)), "{e}");
        assert!(e.to_string().contains("column.length = 0.02"), "{e}");
        let e = read::<Vec<f64>>(&path, 7, 3, &header().identity).unwrap_err();
        assert!(matches!(e, Error::Restart(_)), "{e}");
        let e = read::<Vec<f64>>(&path, 8, 2, &header().identity).unwrap_err();
        assert!(e.to_string().contains("version 7"), "{e}");
        assert!(e.to_string().contains("release that wrote it"), "{e}");
        // the payload of another type does not decode
        let e = read::<(Vec<f64>, u8)>(&path, 7, 2, &header().identity).unwrap_err();
        assert!(matches!(e, Error::Checkpoint { .. }), "{e}");

        let mut bytes = std::fs::read(&path).unwrap();
        let middle = bytes.len() / 2;
        bytes[middle] ^= 1;
        std::fs::write(&path, &bytes).unwrap();
        let e = read::<Vec<f64>>(&path, 7, 2, &header().identity).unwrap_err();
        assert!(e.to_string().contains("checksum"), "{e}");
        std::fs::write(&path, &bytes[..20]).unwrap();
        let e = read::<Vec<f64>>(&path, 7, 2, &header().identity).unwrap_err();
        assert!(matches!(e, Error::Checkpoint { .. }), "{e}");
        std::fs::write(&path, &bytes[..10]).unwrap();
        let e = read::<Vec<f64>>(&path, 7, 2, &header().identity).unwrap_err();
        assert!(matches!(e, Error::Checkpoint { .. }), "{e}");
        std::fs::remove_file(&path).unwrap();
        let e = read::<Vec<f64>>(&path, 7, 2, &header().identity).unwrap_err();
        assert!(matches!(e, Error::Restart(_)), "{e}");
    }
}
