//! Writes a `.fmu` archive: `modelDescription.xml` at the root, the shared
//! library as `binaries/linux64/<modelIdentifier>.so`, and
//! `documentation/index.html`. Zip entry names use forward slashes and no
//! leading `./`. The archive is a function of its inputs only: every entry
//! carries the generation time as its timestamp and nothing reads the clock,
//! so packaging one commit twice gives the same bytes.

use crate::docs::index_html;
use crate::fmi2::xml::packaged_model_description;
use crate::model::ModelSpec;
use crate::provenance::GenerationTime;
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// The platform folder of the binary inside the FMU.
pub const PLATFORM: &str = "linux64";

/// The zip timestamp of an instant (zip counts local time from 1980 to 2107
/// in 2 s steps; we write UTC, which reproducible-build tools also do).
fn zip_time(time: &GenerationTime) -> std::io::Result<zip::DateTime> {
    let year = u16::try_from(time.year).unwrap_or(0);
    zip::DateTime::from_date_and_time(year, time.month, time.day, time.hour, time.minute, time.second).map_err(|_| {
        std::io::Error::other(format!("generation time {} is outside zip's years 1980-2107", time.iso8601()))
    })
}

/// Writes the `.fmu` of `spec` around `library`, generated at `generated`.
pub fn write_fmu(
    spec: &ModelSpec,
    library: &[u8],
    destination: &Path,
    generated: &GenerationTime,
) -> std::io::Result<()> {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(destination)?);
    let text = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip_time(generated)?);
    let binary = text.unix_permissions(0o755);
    let mut add = |name: &str, content: &[u8], options: SimpleFileOptions| -> std::io::Result<()> {
        zip.start_file(name, options).map_err(std::io::Error::other)?;
        zip.write_all(content)
    };
    add("modelDescription.xml", packaged_model_description(spec, generated).as_bytes(), text)?;
    add(&format!("binaries/{PLATFORM}/{}.so", spec.name), library, binary)?;
    add("documentation/index.html", index_html(spec).as_bytes(), text)?;
    zip.finish().map_err(std::io::Error::other)?;
    Ok(())
}
