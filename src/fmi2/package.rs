//! Writes a `.fmu` archive: `modelDescription.xml` at the root, the shared
//! library as `binaries/linux64/<modelIdentifier>.so`, and
//! `documentation/index.html`. Zip entry names use forward slashes and no
//! leading `./`.

use super::docs::index_html;
use super::model::ModelSpec;
use super::xml::model_description;
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// The platform folder of the binary inside the FMU.
pub const PLATFORM: &str = "linux64";

pub fn write_fmu(spec: &ModelSpec, library: &[u8], destination: &Path) -> std::io::Result<()> {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(destination)?);
    let text = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let binary = text.unix_permissions(0o755);
    let mut add = |name: &str, content: &[u8], options: SimpleFileOptions| -> std::io::Result<()> {
        zip.start_file(name, options).map_err(std::io::Error::other)?;
        zip.write_all(content)
    };
    add("modelDescription.xml", model_description(spec).as_bytes(), text)?;
    add(&format!("binaries/{PLATFORM}/{}.so", spec.name), library, binary)?;
    add("documentation/index.html", index_html(spec).as_bytes(), text)?;
    zip.finish().map_err(std::io::Error::other)?;
    Ok(())
}
