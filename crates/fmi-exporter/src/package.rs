//! Writes a `.fmu` archive: `modelDescription.xml` at the root, one shared
//! library per platform as `binaries/<platform>/<modelIdentifier>.<so|dll>`,
//! and `documentation/index.html` (which lists the platforms). Zip entry
//! names use forward slashes and no leading `./`. The archive is a function
//! of its inputs only: every entry carries the generation time as its
//! timestamp and nothing reads the clock, so packaging one commit twice
//! gives the same bytes.

use crate::docs::index_html;
use crate::model::ModelSpec;
use crate::provenance::GenerationTime;
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// The FMI version an archive is made for: its `modelDescription.xml`, and
/// how its documentation names the standard and the interface's token.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
    /// The packaged `modelDescription.xml` of `spec` in this standard.
    pub fn model_description(self, spec: &ModelSpec, generated: &GenerationTime) -> String {
        match self {
            Standard::Fmi2 => crate::fmi2::xml::packaged_model_description(spec, generated),
            Standard::Fmi3 => crate::fmi3::xml::packaged_model_description(spec, generated),
        }
    }

    /// "FMI 2.0" or "FMI 3.0".
    pub fn name(self) -> &'static str {
        match self {
            Standard::Fmi2 => "FMI 2.0",
            Standard::Fmi3 => "FMI 3.0",
        }
    }

    /// What identifies the interface, and its value: the GUID or the
    /// instantiation token.
    pub fn token(self, spec: &ModelSpec) -> (&'static str, String) {
        match self {
            Standard::Fmi2 => ("GUID", crate::fmi2::xml::guid(spec)),
            Standard::Fmi3 => ("instantiation token", crate::fmi3::xml::instantiation_token(spec)),
        }
    }

    /// The FMI 3.0 platform tuple of a library (by its header: "ELF
    /// x86-64" is `x86_64-linux`, ...), or None for an architecture the
    /// FMUs do not ship.
    pub fn fmi3_platform(kind: &str) -> Option<&'static str> {
        match kind {
            "ELF x86-64" => Some("x86_64-linux"),
            "PE x86-64" => Some("x86_64-windows"),
            "ELF aarch64" => Some("aarch64-linux"),
            "Mach-O x86-64" => Some("x86_64-darwin"),
            "Mach-O aarch64" => Some("aarch64-darwin"),
            _ => None,
        }
    }
}

/// One platform's shared library, to go into `binaries/<platform>/`.
pub struct Binary<'a> {
    /// The platform folder: FMI 2.0's `linux64`, `win64`, or an FMI 3.0
    /// platform tuple such as `aarch64-linux`.
    pub platform: &'a str,
    pub library: &'a [u8],
}

/// The zip timestamp of an instant (zip counts local time from 1980 to 2107
/// in 2 s steps; we write UTC, which reproducible-build tools also do).
fn zip_time(time: &GenerationTime) -> std::io::Result<zip::DateTime> {
    let year = u16::try_from(time.year).unwrap_or(0);
    zip::DateTime::from_date_and_time(year, time.month, time.day, time.hour, time.minute, time.second).map_err(|_| {
        std::io::Error::other(format!("generation time {} is outside zip's years 1980-2107", time.iso8601()))
    })
}

/// The file extension of a shared library in a platform folder: the
/// platform's own (FMI 2.0 section 2.3 / FMI 3.0 section 2.5.1.4).
pub fn library_extension(platform: &str) -> &'static str {
    if platform.starts_with("win") || platform.ends_with("-windows") {
        "dll"
    } else if platform.starts_with("darwin") || platform.ends_with("-darwin") {
        "dylib"
    } else {
        "so"
    }
}

/// What a shared library is, read from its header: "ELF x86-64", "PE
/// x86-64", "ELF aarch64", ... (None if it is neither ELF nor PE).
pub fn binary_kind(library: &[u8]) -> Option<&'static str> {
    let u16_at = |at: usize| library.get(at..at + 2).map(|b| u16::from_le_bytes([b[0], b[1]]));
    let u32_at = |at: usize| library.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let architecture = |machine: u16| match machine {
        0x3e | 0x8664 => "x86-64",
        0xb7 | 0xaa64 => "aarch64",
        0x03 | 0x14c => "x86",
        _ => "unknown architecture",
    };
    if library.starts_with(b"\x7fELF") {
        // e_machine (ELF header, little-endian: EI_DATA = 1 on every platform shipped)
        Some(match architecture(u16_at(18)?) {
            "x86-64" => "ELF x86-64",
            "aarch64" => "ELF aarch64",
            "x86" => "ELF x86",
            _ => "ELF of an unknown architecture",
        })
    } else if library.starts_with(b"MZ") {
        // The PE header's offset is at 0x3c; its Machine field follows "PE\0\0".
        let pe = u32_at(0x3c)? as usize;
        if library.get(pe..pe + 4)? != b"PE\0\0" {
            return None;
        }
        Some(match architecture(u16_at(pe + 4)?) {
            "x86-64" => "PE x86-64",
            "aarch64" => "PE aarch64",
            "x86" => "PE x86",
            _ => "PE of an unknown architecture",
        })
    } else if library.starts_with(&[0xcf, 0xfa, 0xed, 0xfe]) {
        // A 64-bit little-endian Mach-O (MH_MAGIC_64); cputype follows the magic.
        Some(match u32_at(4)? {
            0x0100_0007 => "Mach-O x86-64",  // CPU_TYPE_X86_64
            0x0100_000c => "Mach-O aarch64", // CPU_TYPE_ARM64
            _ => "Mach-O of an unknown architecture",
        })
    } else {
        None
    }
}

/// The kind of binary each known platform folder must hold: a guard against
/// packaging a library into the wrong folder. Unknown folders are not checked.
fn expected_kinds(platform: &str) -> Option<&'static [&'static str]> {
    match platform {
        // FMI 2.0 has no aarch64 folder; hosts on aarch64 Linux (fmpy,
        // OpenModelica) look in linux64, so an aarch64 ELF may go there too.
        "linux64" => Some(&["ELF x86-64", "ELF aarch64"]),
        "win64" | "x86_64-windows" => Some(&["PE x86-64"]),
        "x86_64-linux" => Some(&["ELF x86-64"]),
        "aarch64-linux" => Some(&["ELF aarch64"]),
        "darwin64" | "x86_64-darwin" => Some(&["Mach-O x86-64"]),
        "aarch64-darwin" => Some(&["Mach-O aarch64"]),
        _ => None,
    }
}

/// Writes the `.fmu` of `spec` with one library per platform, generated at
/// `generated`.
pub fn write_fmu(
    spec: &ModelSpec,
    binaries: &[Binary],
    destination: &Path,
    generated: &GenerationTime,
) -> std::io::Result<()> {
    write_fmu_with(spec, binaries, &[], destination, generated)
}

/// [`write_fmu`] with more files, each a path in the archive and its
/// content: e.g. the reference results of [`crate::ls_ref::files`], which
/// FMI 2.0 and 3.0 both allow beside the standard's own folders (`extra/`,
/// `documentation/`). A path the archive has already is refused.
pub fn write_fmu_with(
    spec: &ModelSpec,
    binaries: &[Binary],
    extra_files: &[(String, Vec<u8>)],
    destination: &Path,
    generated: &GenerationTime,
) -> std::io::Result<()> {
    write_archive(Standard::Fmi2, spec, binaries, extra_files, destination, generated)
}

/// [`write_fmu_with`] for either standard: the FMI 3.0 `.fmu` holds the same
/// libraries (which export both APIs) in FMI 3.0's platform folders.
pub fn write_archive(
    standard: Standard,
    spec: &ModelSpec,
    binaries: &[Binary],
    extra_files: &[(String, Vec<u8>)],
    destination: &Path,
    generated: &GenerationTime,
) -> std::io::Result<()> {
    const OWN: [&str; 2] = ["modelDescription.xml", "documentation/index.html"];
    for (i, (name, _)) in extra_files.iter().enumerate() {
        if OWN.contains(&name.as_str())
            || name.starts_with("binaries/")
            || extra_files[..i].iter().any(|(n, _)| n == name)
        {
            return Err(std::io::Error::other(format!("{name} would be written twice into {}", destination.display())));
        }
    }
    let mut described = Vec::new();
    for binary in binaries {
        let kind = binary_kind(binary.library).unwrap_or("not a shared library");
        if let Some(expected) = expected_kinds(binary.platform)
            && !expected.contains(&kind)
        {
            return Err(std::io::Error::other(format!(
                "binaries/{}/ must hold one of {expected:?}, not {kind}",
                binary.platform
            )));
        }
        described.push((binary.platform, kind));
    }
    let mut zip = zip::ZipWriter::new(std::fs::File::create(destination)?);
    let text = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip_time(generated)?);
    let executable = text.unix_permissions(0o755);
    let mut add = |name: &str, content: &[u8], options: SimpleFileOptions| -> std::io::Result<()> {
        zip.start_file(name, options).map_err(std::io::Error::other)?;
        zip.write_all(content)
    };
    add("modelDescription.xml", standard.model_description(spec, generated).as_bytes(), text)?;
    for binary in binaries {
        let name = format!("binaries/{}/{}.{}", binary.platform, spec.name, library_extension(binary.platform));
        add(&name, binary.library, executable)?;
    }
    let mut index = index_html(spec, standard, &described);
    if extra_files.iter().any(|(name, _)| name == crate::ls_ref::DOCUMENTATION) {
        // FMI-LS-REF recommends linking its documentation from the FMU's.
        let section = "<h2>Reference results</h2>\n<p>This FMU carries the results of its default experiment \
                       (FMI-LS-REF, <code>extra/org.fmi-standard.fmi-ls-ref/</code>): \
                       <a href=\"fmi-ls-ref.html\">how they were made and how to compare with them</a>.</p>\n";
        index = index.replacen("</body>", &format!("{section}</body>"), 1);
    }
    add("documentation/index.html", index.as_bytes(), text)?;
    for (name, content) in extra_files {
        add(name, content, text)?;
    }
    zip.finish().map_err(std::io::Error::other)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extensions_follow_the_platform() {
        assert_eq!(library_extension("linux64"), "so");
        assert_eq!(library_extension("aarch64-linux"), "so");
        assert_eq!(library_extension("win64"), "dll");
        assert_eq!(library_extension("x86_64-windows"), "dll");
        assert_eq!(library_extension("darwin64"), "dylib");
    }

    #[test]
    fn kinds_are_read_from_the_headers() {
        let mut elf = vec![0u8; 64];
        elf[..4].copy_from_slice(b"\x7fELF");
        elf[18] = 0xb7;
        assert_eq!(binary_kind(&elf), Some("ELF aarch64"));
        elf[18] = 0x3e;
        assert_eq!(binary_kind(&elf), Some("ELF x86-64"));
        let mut pe = vec![0u8; 0x90];
        pe[..2].copy_from_slice(b"MZ");
        pe[0x3c] = 0x80;
        pe[0x80..0x84].copy_from_slice(b"PE\0\0");
        pe[0x84..0x86].copy_from_slice(&0x8664u16.to_le_bytes());
        assert_eq!(binary_kind(&pe), Some("PE x86-64"));
        let mut macho = vec![0xcf, 0xfa, 0xed, 0xfe, 0x0c, 0x00, 0x00, 0x01];
        assert_eq!(binary_kind(&macho), Some("Mach-O aarch64"));
        macho[4] = 0x07;
        assert_eq!(binary_kind(&macho), Some("Mach-O x86-64"));
        assert_eq!(Standard::fmi3_platform("Mach-O x86-64"), Some("x86_64-darwin"));
        assert_eq!(binary_kind(b"MZ"), None);
        assert_eq!(binary_kind(b"not a library"), None);
    }

    #[test]
    fn extra_files_go_in_once_and_never_over_the_fmus_own() {
        let spec = &crate::model::test_support::spec(&[]);
        let time = GenerationTime::from_unix_seconds(1_798_000_000);
        let destination = std::env::temp_dir().join(format!("extra-files-{}.fmu", std::process::id()));
        let file = |name: &str| (name.to_string(), b"x".to_vec());
        for (extra, clash) in [
            (vec![file("modelDescription.xml")], "modelDescription.xml"),
            (vec![file("extra/a.txt"), file("extra/a.txt")], "extra/a.txt"),
            (vec![file("binaries/linux64/M.so")], "binaries/linux64/M.so"),
        ] {
            let error = write_fmu_with(spec, &[], &extra, &destination, &time).unwrap_err();
            assert!(error.to_string().contains(&format!("{clash} would be written twice")), "{error}");
        }
        write_fmu_with(spec, &[], &[file("extra/a.txt")], &destination, &time).unwrap();
        let archive = std::fs::read(&destination).unwrap();
        std::fs::remove_file(&destination).unwrap();
        let mut archive = zip::ZipArchive::new(std::io::Cursor::new(archive)).unwrap();
        let names: Vec<String> =
            (0..archive.len()).map(|i| archive.by_index_raw(i).unwrap().name().unwrap().to_string()).collect();
        assert_eq!(names, ["modelDescription.xml", "documentation/index.html", "extra/a.txt"]);
    }

    #[test]
    fn a_library_in_the_wrong_folder_is_refused() {
        let mut pe = vec![0u8; 0x90];
        pe[..2].copy_from_slice(b"MZ");
        pe[0x3c] = 0x80;
        pe[0x80..0x84].copy_from_slice(b"PE\0\0");
        pe[0x84..0x86].copy_from_slice(&0x8664u16.to_le_bytes());
        let spec = &crate::model::test_support::spec(&[]);
        let destination = std::env::temp_dir().join(format!("wrong-folder-{}.fmu", std::process::id()));
        let time = GenerationTime::from_unix_seconds(1_798_000_000);
        let error = write_fmu(spec, &[Binary { platform: "linux64", library: &pe }], &destination, &time).unwrap_err();
        assert!(error.to_string().contains("not PE x86-64"), "{error}");
        assert!(!destination.exists(), "nothing is written when a binary is refused");
    }
}
