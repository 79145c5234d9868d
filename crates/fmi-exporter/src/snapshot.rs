//! FMU state snapshots (`fmi2GetFMUstate` & co.) and their serialized form.
//!
//! A snapshot is kept in memory in exactly its serialized form, so saving,
//! restoring and serializing all go through one encoder and one checked
//! decoder. The format is explicit and versioned, never a memory image;
//! all numbers little-endian:
//!
//! ```text
//! magic            8 bytes  "FMIXSTAT"
//! format version   u16      FORMAT_VERSION
//! model name       u16 length + UTF-8
//! GUID             u16 length + ASCII    (names the interface version)
//! instance state   u8       InstanceState as u8
//! time             f64
//! last good time   f64
//! outputs stale    u8       0 or 1
//! values           u32 count + count x f64, by value reference
//! model state      u32 length + bytes    (the model's own encoding)
//! checksum         u64      FNV-1a of every byte before it
//! ```

use crate::fmi2::state::InstanceState;

pub const MAGIC: &[u8; 8] = b"FMIXSTAT";
pub const FORMAT_VERSION: u16 = 1;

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

/// 64-bit FNV-1a: cheap, and any flipped byte changes it.
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| (hash ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

pub fn encode(model_name: &str, guid: &str, snapshot: &InstanceSnapshot) -> Vec<u8> {
    let mut out = Vec::with_capacity(64 + 8 * snapshot.values.len() + snapshot.model_state.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    for text in [model_name, guid] {
        out.extend_from_slice(&(text.len() as u16).to_le_bytes());
        out.extend_from_slice(text.as_bytes());
    }
    out.push(snapshot.state as u8);
    out.extend_from_slice(&snapshot.time.to_le_bytes());
    out.extend_from_slice(&snapshot.last_successful_time.to_le_bytes());
    out.push(snapshot.outputs_stale as u8);
    out.extend_from_slice(&(snapshot.values.len() as u32).to_le_bytes());
    for value in &snapshot.values {
        out.extend_from_slice(&value.to_le_bytes());
    }
    out.extend_from_slice(&(snapshot.model_state.len() as u32).to_le_bytes());
    out.extend_from_slice(&snapshot.model_state);
    let sum = checksum(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Reads fields in order, failing with a message on a short input.
pub struct Reader<'a> {
    bytes: &'a [u8],
    position: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, position: 0 }
    }

    pub fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.position.checked_add(n).filter(|&end| end <= self.bytes.len()).ok_or_else(|| {
            format!(
                "the bytes are truncated: {what} needs {n} bytes at offset {}, {} remain",
                self.position,
                self.bytes.len() - self.position
            )
        })?;
        let field = &self.bytes[self.position..end];
        self.position = end;
        Ok(field)
    }

    pub fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], String> {
        Ok(self.take(N, what)?.try_into().expect("take returns N bytes"))
    }

    pub fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.array::<1>(what)?[0])
    }

    pub fn u16(&mut self, what: &str) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.array(what)?))
    }

    pub fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    pub fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }

    pub fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }

    pub fn is_empty(&self) -> bool {
        self.position == self.bytes.len()
    }

    fn text(&mut self, what: &str) -> Result<String, String> {
        let n = self.u16(what)? as usize;
        String::from_utf8(self.take(n, what)?.to_vec()).map_err(|_| format!("{what} is not UTF-8"))
    }
}

/// Decodes bytes that must belong to the model `model_name` with `guid`
/// and hold `value_count` values. Nothing is trusted before the checksum
/// and the identity have been checked.
pub fn decode(bytes: &[u8], model_name: &str, guid: &str, value_count: usize) -> Result<InstanceSnapshot, String> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err("the bytes are not an FMU state of this library (wrong magic number)".into());
    }
    if bytes.len() < MAGIC.len() + 2 + 8 {
        return Err(format!("the bytes are truncated: {} bytes cannot hold an FMU state", bytes.len()));
    }
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    let mut reader = Reader::new(body);
    reader.take(MAGIC.len(), "magic")?;
    let version = reader.u16("format version")?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "FMU state format version {version} is not supported (this binary reads version {FORMAT_VERSION})"
        ));
    }
    if checksum(body) != u64::from_le_bytes(tail.try_into().expect("8 bytes")) {
        return Err("the bytes are corrupted or truncated (checksum mismatch)".into());
    }
    let saved_model = reader.text("model name")?;
    let saved_guid = reader.text("GUID")?;
    if saved_model != model_name {
        return Err(format!("the FMU state belongs to model {saved_model}, not to {model_name}"));
    }
    if saved_guid != guid {
        return Err(format!(
            "the FMU state was saved by another interface version of {model_name} (GUID {saved_guid}, this FMU has {guid})"
        ));
    }
    let state_byte = reader.u8("instance state")?;
    let state = InstanceState::ALL
        .into_iter()
        .find(|s| *s as u8 == state_byte)
        .ok_or_else(|| format!("instance state {state_byte} is unknown"))?;
    let time = reader.f64("time")?;
    let last_successful_time = reader.f64("last successful time")?;
    let outputs_stale = match reader.u8("outputs flag")? {
        0 => false,
        1 => true,
        other => return Err(format!("outputs flag {other} is neither 0 nor 1")),
    };
    let count = reader.u32("value count")? as usize;
    if count != value_count {
        return Err(format!("the FMU state holds {count} values, {model_name} has {value_count}"));
    }
    let values = (0..count).map(|_| reader.f64("value")).collect::<Result<Vec<_>, _>>()?;
    let model_length = reader.u32("model state length")? as usize;
    let model_state = reader.take(model_length, "model state")?.to_vec();
    if !reader.is_empty() {
        return Err("the bytes hold more than one FMU state".into());
    }
    // Values are not checked here: a computed output may legitimately be
    // NaN or infinite (a controller fed absurd inputs); the instance checks
    // every value a host could have set against its declaration.
    if !(time.is_finite() && last_successful_time.is_finite()) {
        return Err("the FMU state holds a non-finite time".into());
    }
    Ok(InstanceSnapshot { state, time, last_successful_time, outputs_stale, values, model_state })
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
        let mut other_version = bytes[..bytes.len() - 8].to_vec();
        other_version[8..10].copy_from_slice(&7u16.to_le_bytes());
        let sum = checksum(&other_version);
        other_version.extend_from_slice(&sum.to_le_bytes());
        assert!(refuse(&other_version, "Plant", GUID, 3).contains("version 7 is not supported"));
    }
}
