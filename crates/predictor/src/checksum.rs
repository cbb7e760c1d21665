//! The integrity checksum of a model file.
//!
//! safetensors checks a file's structure (header, offsets, sizes) but not
//! its bytes: a flipped bit inside the tensor data loads. Every model file
//! therefore carries, in its metadata under [`CHECKSUM_KEY`],
//! `sha256:<hex>` of everything else it says, in this order:
//!
//! 1. each other metadata entry, by key: `len(key) key len(value) value`;
//! 2. each tensor, by name: `len(name) name len(dtype) dtype ndim dims… begin end`
//!    (the header's `dtype`, `shape` and `data_offsets`);
//! 3. the tensor data, every byte after the header.
//!
//! Lengths and numbers are little-endian u64; strings UTF-8. The header is
//! the JSON object followed by nothing but spaces (safetensors' padding).
//! `python/telehand_train/export.py` (`content_checksum`, `stamp`) computes
//! the same and writes it; [`crate::ModelMeta::from_bytes`] checks it.

use sha2::{Digest, Sha256};

/// The metadata key holding the checksum.
pub const CHECKSUM_KEY: &str = "checksum";

/// The checksum of a safetensors file's bytes, as `sha256:<hex>`, or what
/// keeps it from being computed (a header that is not safetensors').
pub fn content_checksum(bytes: &[u8]) -> Result<String, String> {
    let len_bytes: [u8; 8] = bytes.get(..8).ok_or("shorter than its header length")?.try_into().expect("8 bytes");
    let n = usize::try_from(u64::from_le_bytes(len_bytes)).map_err(|_| "header length overflows")?;
    let header = bytes.get(8..8usize.checked_add(n).ok_or("header length overflows")?).ok_or("header cut short")?;
    let json = &header[..header.iter().rposition(|b| *b != b' ').map_or(0, |i| i + 1)];
    if json.last() != Some(&b'}') {
        return Err("the header does not end in its JSON object and space padding".into());
    }
    let table: serde_json::Map<String, serde_json::Value> =
        serde_json::from_slice(json).map_err(|e| format!("header: {e}"))?;
    let mut h = Sha256::new();
    let put = |h: &mut Sha256, s: &str| {
        h.update((s.len() as u64).to_le_bytes());
        h.update(s.as_bytes());
    };
    let mut meta: Vec<(&String, &str)> = Vec::new();
    if let Some(m) = table.get("__metadata__") {
        let m = m.as_object().ok_or("__metadata__ is not an object")?;
        for (k, v) in m {
            meta.push((k, v.as_str().ok_or_else(|| format!("metadata `{k}` is not a string"))?));
        }
    }
    meta.sort();
    for (k, v) in meta.into_iter().filter(|(k, _)| *k != CHECKSUM_KEY) {
        put(&mut h, k);
        put(&mut h, v);
    }
    let mut names: Vec<&String> = table.keys().filter(|k| *k != "__metadata__").collect();
    names.sort();
    for name in names {
        let info = &table[name];
        let dtype = info.get("dtype").and_then(|d| d.as_str()).ok_or_else(|| format!("tensor `{name}`: no dtype"))?;
        let numbers = |key: &str| -> Result<Vec<u64>, String> {
            info.get(key)
                .and_then(|v| v.as_array())
                .and_then(|a| a.iter().map(|x| x.as_u64()).collect::<Option<Vec<u64>>>())
                .ok_or_else(|| format!("tensor `{name}`: bad {key}"))
        };
        let (shape, offsets) = (numbers("shape")?, numbers("data_offsets")?);
        put(&mut h, name);
        put(&mut h, dtype);
        h.update((shape.len() as u64).to_le_bytes());
        for x in shape.iter().chain(&offsets) {
            h.update(x.to_le_bytes());
        }
    }
    h.update(&bytes[8 + n..]);
    let hex: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    Ok(format!("sha256:{hex}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_known_file_hashes_to_a_sha256_computed_by_hand() {
        // {"__metadata__":{"a":"b"},"t":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}} + 4 data bytes.
        let header =
            br#"{"__metadata__":{"a":"b","checksum":"x"},"t":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}}  "#;
        let mut file = (header.len() as u64).to_le_bytes().to_vec();
        file.extend_from_slice(header);
        file.extend_from_slice(&[1, 2, 3, 4]);
        let mut canonical = Vec::new();
        for s in ["a", "b", "t", "F32"] {
            canonical.extend_from_slice(&(s.len() as u64).to_le_bytes());
            canonical.extend_from_slice(s.as_bytes());
        }
        for x in [1u64, 1, 0, 4] {
            canonical.extend_from_slice(&x.to_le_bytes());
        }
        canonical.extend_from_slice(&[1, 2, 3, 4]);
        let expected: String = Sha256::digest(&canonical).iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(content_checksum(&file).unwrap(), format!("sha256:{expected}"));
        // Any other padding than spaces is refused.
        let n = file.len();
        file[8 + header.len() - 1] = b'\n';
        assert!(content_checksum(&file).is_err());
        assert!(content_checksum(&file[..n - 100.min(n)]).is_err());
    }
}
