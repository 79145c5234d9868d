//! FMU state snapshots (what a host gets and sets as an FMU state) and their serialized form.
//!
//! A snapshot is kept in memory in exactly its serialized form, so saving,
//! restoring and serializing all go through one encoder and one checked
//! decoder. The format is explicit and versioned, never a memory image:
//!
//! ```text
//! magic            8 bytes  "FMIXSTAT"
//! format version   u16 LE   FORMAT_VERSION
//! body             postcard (serde) encoding of, in order:
//!   model name       string (varint length + UTF-8)
//!   GUID             string               (names the interface version)
//!   instance state   u8       InstanceState as u8
//!   time             f64 LE
//!   last good time   f64 LE
//!   outputs stale    bool (one byte, 0 or 1)
//!   values           varint count + count x f64 LE, by value reference
//!   model state      varint length + bytes   (the model's own, see `append`)
//! checksum         u32 LE   CRC-32 (IEEE, as zlib's crc32) of every byte before it
//! ```
//!
//! Magic and version stay outside the postcard body, so a foreign or a
//! future format is recognised before anything else is read.

use super::state::InstanceState;
use serde::{Deserialize, Serialize};

pub const MAGIC: &[u8; 8] = b"FMIXSTAT";
/// 2: a postcard body and a CRC-32 (crc32fast); 1 had hand-written fields
/// and a 64-bit FNV-1a.
pub const FORMAT_VERSION: u16 = 2;

/// Bytes of the checksum at the end.
pub const CHECKSUM_LEN: usize = 4;
/// Bytes of magic and version before the body.
const HEADER_LEN: usize = MAGIC.len() + 2;

/// Everything an instance needs to continue exactly where it was.
#[derive(Clone, Debug, PartialEq)]
pub struct InstanceSnapshot {
    pub state: InstanceState,
    pub time: f64,
    pub last_successful_time: f64,
    pub outputs_stale: bool,
    pub values: Vec<f64>,
    pub model_state: Vec<u8>,
}

/// The body as serde sees it (borrowing the texts when decoding).
#[derive(Serialize, Deserialize)]
struct Body<'a> {
    model: &'a str,
    guid: &'a str,
    state: u8,
    time: f64,
    last_successful_time: f64,
    outputs_stale: bool,
    values: Vec<f64>,
    #[serde(with = "serde_bytes_compat")]
    model_state: Vec<u8>,
}

/// `Vec<u8>` as a byte string (postcard: varint length + the bytes), the
/// same bytes serde's default sequence encoding gives for u8 elements.
mod serde_bytes_compat {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(bytes: &[u8], serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_bytes(bytes)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<u8>, D::Error> {
        <&[u8]>::deserialize(deserializer).map(<[u8]>::to_vec)
    }
}

/// CRC-32 (crc32fast, already linked through the zip writer): any burst
/// of up to 32 flipped bits changes it.
fn checksum(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

/// Replaces the checksum (the last [`CHECKSUM_LEN`] bytes) by that of the
/// bytes before it: for tests that forge a state with a valid checksum.
pub fn reseal(bytes: &mut [u8]) {
    let n = bytes.len() - CHECKSUM_LEN;
    let sum = checksum(&bytes[..n]);
    bytes[n..].copy_from_slice(&sum.to_le_bytes());
}

pub fn encode(model_name: &str, guid: &str, snapshot: &InstanceSnapshot) -> Vec<u8> {
    let mut out = Vec::with_capacity(64 + 8 * snapshot.values.len() + snapshot.model_state.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    let body = Body {
        model: model_name,
        guid,
        state: snapshot.state as u8,
        time: snapshot.time,
        last_successful_time: snapshot.last_successful_time,
        outputs_stale: snapshot.outputs_stale,
        values: snapshot.values.clone(),
        model_state: snapshot.model_state.clone(),
    };
    let mut out = postcard::to_extend(&body, out).expect("a Vec grows as needed");
    let sum = checksum(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Appends `value` to a model's own state (`Model::save_state`), in the
/// body's encoding (postcard).
pub fn append<T: Serialize>(value: &T, out: &mut Vec<u8>) {
    let bytes = std::mem::take(out);
    *out = postcard::to_extend(value, bytes).expect("a Vec grows as needed");
}

/// Reads back exactly one value that [`append`] wrote; `what` names it in
/// the error.
pub fn read<'a, T: Deserialize<'a>>(bytes: &'a [u8], what: &str) -> Result<T, String> {
    match postcard::take_from_bytes::<T>(bytes) {
        Ok((value, [])) => Ok(value),
        Ok((_, rest)) => Err(format!("{what} is followed by {} bytes too many", rest.len())),
        Err(e) => Err(format!("{what} cannot be read ({e})")),
    }
}

/// Decodes bytes that must belong to the model `model_name` with `guid`
/// and hold `value_count` values. Nothing is trusted before the checksum
/// and the identity have been checked.
pub fn decode(bytes: &[u8], model_name: &str, guid: &str, value_count: usize) -> Result<InstanceSnapshot, String> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err("the bytes are not an FMU state of this library (wrong magic number)".into());
    }
    if bytes.len() < HEADER_LEN + CHECKSUM_LEN {
        return Err(format!("the bytes are truncated: {} bytes cannot hold an FMU state", bytes.len()));
    }
    let version = u16::from_le_bytes([bytes[MAGIC.len()], bytes[MAGIC.len() + 1]]);
    if version != FORMAT_VERSION {
        return Err(format!(
            "FMU state format version {version} is not supported (this binary reads version {FORMAT_VERSION})"
        ));
    }
    let (sealed, tail) = bytes.split_at(bytes.len() - CHECKSUM_LEN);
    if checksum(sealed) != u32::from_le_bytes(tail.try_into().expect("CHECKSUM_LEN bytes")) {
        return Err("the bytes are corrupted or truncated (checksum mismatch)".into());
    }
    let body: Body = match postcard::take_from_bytes(&sealed[HEADER_LEN..]) {
        Ok((body, [])) => body,
        Ok(_) => return Err("the bytes hold more than one FMU state".into()),
        Err(e) => return Err(format!("the bytes are not a readable FMU state ({e})")),
    };
    if body.model != model_name {
        return Err(format!("the FMU state belongs to model {}, not to {model_name}", body.model));
    }
    if body.guid != guid {
        return Err(format!(
            "the FMU state was saved by another interface version of {model_name} (GUID {}, this FMU has {guid})",
            body.guid
        ));
    }
    let state = InstanceState::ALL
        .into_iter()
        .find(|s| *s as u8 == body.state)
        .ok_or_else(|| format!("instance state {} is unknown", body.state))?;
    if body.values.len() != value_count {
        return Err(format!("the FMU state holds {} values, {model_name} has {value_count}", body.values.len()));
    }
    // Values are not checked here: a computed output may legitimately be
    // NaN or infinite (a controller fed absurd inputs); the instance checks
    // every value a host could have set against its declaration.
    if !(body.time.is_finite() && body.last_successful_time.is_finite()) {
        return Err("the FMU state holds a non-finite time".into());
    }
    Ok(InstanceSnapshot {
        state,
        time: body.time,
        last_successful_time: body.last_successful_time,
        outputs_stale: body.outputs_stale,
        values: body.values,
        model_state: body.model_state,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GUID: &str = "{00000000-0000-0000-0000-000000000001}";

    fn sample() -> InstanceSnapshot {
        InstanceSnapshot {
            state: InstanceState::StepComplete,
            time: 5.0,
            last_successful_time: 5.0,
            outputs_stale: true,
            values: vec![0.25, -1.5, 3.0],
            model_state: vec![1, 2, 3, 4],
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let bytes = encode("Plant", GUID, &sample());
        assert_eq!(decode(&bytes, "Plant", GUID, 3).unwrap(), sample());
    }

    #[test]
    fn non_finite_values_round_trip_but_non_finite_times_are_refused() {
        let mut snapshot = sample();
        snapshot.values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let decoded = decode(&encode("Plant", GUID, &snapshot), "Plant", GUID, 3).unwrap();
        assert!(decoded.values[0].is_nan() && decoded.values[1..] == [f64::INFINITY, f64::NEG_INFINITY]);
        snapshot.time = f64::NAN;
        assert!(decode(&encode("Plant", GUID, &snapshot), "Plant", GUID, 3).unwrap_err().contains("non-finite time"));
    }

    #[test]
    fn every_damage_is_refused_with_a_reason() {
        let bytes = encode("Plant", GUID, &sample());
        let refuse =
            |bytes: &[u8], model: &str, guid: &str, count: usize| decode(bytes, model, guid, count).unwrap_err();

        assert!(refuse(&bytes, "Other", GUID, 3).contains("belongs to model Plant"));
        assert!(refuse(&bytes, "Plant", "{x}", 3).contains("another interface version"));
        assert!(refuse(&bytes[..bytes.len() - 1], "Plant", GUID, 3).contains("checksum"));
        assert!(refuse(&bytes[..12], "Plant", GUID, 3).contains("truncated"));
        assert!(refuse(b"garbage!garbage!", "Plant", GUID, 3).contains("magic"));
        assert!(refuse(&[], "Plant", GUID, 3).contains("magic"));
        // Every single flipped bit is caught.
        for i in 0..bytes.len() {
            for bit in 0..8 {
                let mut damaged = bytes.clone();
                damaged[i] ^= 1 << bit;
                assert!(decode(&damaged, "Plant", GUID, 3).is_err(), "flip of bit {bit} in byte {i} went unnoticed");
            }
        }
        // A well-formed state of another format version is refused by version.
        let mut other_version = bytes[..bytes.len() - CHECKSUM_LEN].to_vec();
        other_version[8..10].copy_from_slice(&7u16.to_le_bytes());
        let sum = checksum(&other_version);
        other_version.extend_from_slice(&sum.to_le_bytes());
        assert!(refuse(&other_version, "Plant", GUID, 3).contains("version 7 is not supported"));
        // Sealed but unreadable, or with bytes after the state.
        let mut cut = bytes[..20].to_vec();
        cut.extend_from_slice(&[0; CHECKSUM_LEN]);
        reseal(&mut cut);
        assert!(
            refuse(&cut, "Plant", GUID, 3).contains("not a readable FMU state"),
            "{}",
            refuse(&cut, "Plant", GUID, 3)
        );
        let mut longer = bytes[..bytes.len() - CHECKSUM_LEN].to_vec();
        longer.extend_from_slice(&[0; 1 + CHECKSUM_LEN]);
        reseal(&mut longer);
        assert!(refuse(&longer, "Plant", GUID, 3).contains("more than one FMU state"));
    }

    #[test]
    fn a_model_state_reads_back_exactly_once() {
        let mut out = vec![];
        append(&(0.005_f64, 1.5_f64, 7_u64, true), &mut out);
        assert_eq!(read::<(f64, f64, u64, bool)>(&out, "clock").unwrap(), (0.005, 1.5, 7, true));
        assert!(read::<(f64, f64, u64, bool)>(&out[..5], "clock").unwrap_err().contains("clock cannot be read"));
        out.push(0);
        assert!(read::<(f64, f64, u64, bool)>(&out, "clock").unwrap_err().contains("1 bytes too many"));
    }
}
