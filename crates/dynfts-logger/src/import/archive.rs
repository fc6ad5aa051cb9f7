//! FMU and SSP archives, hostile until proven otherwise: every entry name stays inside the
//! archive, no name appears twice, no entry is a symbolic link, and one decompression
//! budget (entries, total bytes, ratio) covers an archive and the archives inside it,
//! checked while inflating, not after.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Entries an archive may hold at most.
pub const MAX_ENTRIES: usize = 100_000;
/// Bytes an archive and the archives inside it may inflate to in all.
pub const MAX_TOTAL_BYTES: u64 = 1 << 30;
/// How much larger than its compressed size an entry may inflate (beyond its first MiB):
/// FMU contents (binaries, XML, tables) deflate by 2-50:1; deflate itself tops out near
/// 1032:1, which only crafted data reaches.
pub const MAX_RATIO: u64 = 200;
/// Bytes an XML text (modelDescription.xml, SystemStructure.ssd) may hold at most.
pub const MAX_TEXT_BYTES: u64 = 256 << 20;

/// What is left to inflate, shared by an archive and the archives inside it.
#[derive(Debug)]
pub struct Budget {
    left: u64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            left: MAX_TOTAL_BYTES,
        }
    }
}

/// An opened archive whose names have been checked.
pub struct Archive {
    zip: zip::ZipArchive<std::fs::File>,
    /// Each entry's name and its place in the archive ('/'-separated, enclosed).
    names: Vec<(String, PathBuf)>,
}

/// Reads `entry` into `w`, at most `limit` bytes and within the ratio; the bytes read.
fn inflate(
    entry: &mut zip::read::ZipFile<'_, std::fs::File>,
    w: &mut dyn Write,
    limit: u64,
    budget: &mut Budget,
) -> Result<u64, String> {
    let name = entry.name().to_string();
    let ratio_cap = entry
        .compressed_size()
        .saturating_mul(MAX_RATIO)
        .saturating_add(1 << 20);
    let cap = limit.min(budget.left).min(ratio_cap);
    if entry.size() > cap {
        return Err(refusal(
            &name,
            entry.size(),
            limit,
            budget.left,
            ratio_cap,
            entry.compressed_size(),
        ));
    }
    let mut buf = [0u8; 64 << 10];
    let mut n = 0u64;
    loop {
        let k = entry
            .read(&mut buf)
            .map_err(|e| format!("archive entry '{name}' does not decompress: {e}"))?;
        if k == 0 {
            break;
        }
        n += k as u64;
        if n > cap {
            return Err(refusal(
                &name,
                n,
                limit,
                budget.left,
                ratio_cap,
                entry.compressed_size(),
            ));
        }
        w.write_all(&buf[..k])
            .map_err(|e| format!("cannot unpack '{name}': {e}"))?;
    }
    budget.left -= n;
    Ok(n)
}

fn refusal(name: &str, size: u64, limit: u64, left: u64, ratio_cap: u64, packed: u64) -> String {
    if size > limit {
        format!(
            "archive entry '{}' holds more than {} MiB, more than such a file may; refused",
            escaped(name),
            limit >> 20
        )
    } else if size > left {
        format!(
            "the archive unpacks to more than {} MiB in all (at entry '{}', {} MiB left); \
             an archive this large is refused, as it would fill the disk",
            MAX_TOTAL_BYTES >> 20,
            escaped(name),
            left >> 20
        )
    } else {
        format!(
            "archive entry '{}' inflates from {packed} bytes to more than {ratio_cap} \
             (over {MAX_RATIO}:1, as only a crafted archive does); refused",
            escaped(name)
        )
    }
}

impl Archive {
    /// Opens the archive at `path` and checks its names; `kind` ("FMU", "SSP") names it in
    /// messages.
    pub fn open(path: &Path, kind: &'static str) -> Result<Archive, String> {
        let file = std::fs::File::open(path).map_err(|e| format!("cannot open the {kind}: {e}"))?;
        let mut zip = zip::ZipArchive::new(file)
            .map_err(|e| format!("is not a valid {kind} archive (zip): {e}"))?;
        if zip.len() > MAX_ENTRIES {
            return Err(format!(
                "holds {} entries, more than the {MAX_ENTRIES} an {kind} may; refused",
                zip.len()
            ));
        }
        // The zip reader keeps one entry per name: more entries in the central directory
        // than names means a name appears twice.
        let declared = central_directory_entries(path)?;
        if declared != zip.len() as u64 {
            return Err(format!(
                "its central directory lists {declared} entries but only {} distinct names: \
                 a name appears twice (which copy a tool reads is a matter of chance); refused",
                zip.len()
            ));
        }
        let mut names = Vec::with_capacity(zip.len());
        let mut seen = std::collections::HashSet::new();
        for i in 0..zip.len() {
            let entry = zip
                .by_index_raw(i)
                .map_err(|e| format!("cannot read archive entry {i}: {e}"))?;
            let name = entry.name().to_string();
            let Some(rel) = entry.enclosed_name() else {
                return Err(format!(
                    "archive entry '{}' points outside the archive ('..' or an absolute path); refused",
                    escaped(&name)
                ));
            };
            if entry.is_symlink() {
                return Err(format!(
                    "archive entry '{}' is a symbolic link; an {kind} holds files only",
                    escaped(&name)
                ));
            }
            let key = rel.to_string_lossy().trim_end_matches('/').to_string();
            if !seen.insert(key) {
                return Err(format!(
                    "archive entry '{}' appears twice (which copy a tool reads is a matter of \
                     chance); refused",
                    escaped(&name)
                ));
            }
            drop(entry);
            names.push((name, rel));
        }
        Ok(Archive { zip, names })
    }

    /// Whether an entry of this exact name exists.
    pub fn contains(&self, name: &str) -> bool {
        self.names.iter().any(|(n, _)| n == name)
    }

    /// The entry `name` as text, at most [`MAX_TEXT_BYTES`]; None when absent.
    pub fn text(&mut self, name: &str, budget: &mut Budget) -> Result<Option<String>, String> {
        let Some(i) = self.names.iter().position(|(n, _)| n == name) else {
            return Ok(None);
        };
        let mut entry = self
            .zip
            .by_index(i)
            .map_err(|e| format!("cannot read {name}: {e}"))?;
        let mut bytes = Vec::new();
        inflate(&mut entry, &mut bytes, MAX_TEXT_BYTES, budget)?;
        String::from_utf8(bytes)
            .map(Some)
            .map_err(|_| format!("{name} is not UTF-8 text"))
    }

    /// Copies the entry `name` to the file `to`; false when absent.
    pub fn copy_to(&mut self, name: &str, to: &Path, budget: &mut Budget) -> Result<bool, String> {
        let Some(i) = self.names.iter().position(|(n, _)| n == name) else {
            return Ok(false);
        };
        let mut entry = self
            .zip
            .by_index(i)
            .map_err(|e| format!("cannot read {name}: {e}"))?;
        let mut out = std::fs::File::create(to).map_err(|e| format!("cannot unpack: {e}"))?;
        inflate(&mut entry, &mut out, u64::MAX, budget)?;
        Ok(true)
    }

    /// Unpacks every entry under `dir`.
    pub fn extract(&mut self, dir: &Path, budget: &mut Budget) -> Result<(), String> {
        for i in 0..self.names.len() {
            let out = dir.join(&self.names[i].1);
            let mut entry = self
                .zip
                .by_index(i)
                .map_err(|e| format!("cannot read archive entry {i}: {e}"))?;
            if entry.is_dir() {
                std::fs::create_dir_all(&out).map_err(|e| format!("cannot unpack: {e}"))?;
                continue;
            }
            if let Some(parent) = out.parent() {
                std::fs::create_dir_all(parent).map_err(|e| format!("cannot unpack: {e}"))?;
            }
            let mut w = std::fs::File::create(&out).map_err(|e| format!("cannot unpack: {e}"))?;
            inflate(&mut entry, &mut w, u64::MAX, budget)?;
            #[cfg(unix)]
            if let Some(mode) = entry.unix_mode() {
                use std::os::unix::fs::PermissionsExt;
                let _ =
                    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(mode & 0o777));
            }
        }
        Ok(())
    }
}

/// The number of entries the archive's end of central directory declares (zip64 too).
fn central_directory_entries(path: &Path) -> Result<u64, String> {
    use std::io::{Seek, SeekFrom};
    let io = |e: std::io::Error| format!("cannot read the archive: {e}");
    let mut f = std::fs::File::open(path).map_err(io)?;
    let size = f.metadata().map_err(io)?.len();
    let tail_len = size.min(65_557);
    f.seek(SeekFrom::Start(size - tail_len)).map_err(io)?;
    let mut tail = vec![0u8; tail_len as usize];
    f.read_exact(&mut tail).map_err(io)?;
    let at = (0..tail.len().saturating_sub(21))
        .rev()
        .find(|&i| tail[i..i + 4] == [0x50, 0x4b, 0x05, 0x06])
        .ok_or("has no end of central directory (not a zip archive)")?;
    let total = u16::from_le_bytes([tail[at + 10], tail[at + 11]]) as u64;
    if total != 0xFFFF {
        return Ok(total);
    }
    // Zip64: the locator sits just before, and points at the zip64 record.
    let loc = at
        .checked_sub(20)
        .ok_or("has a damaged zip64 end of central directory")?;
    if tail[loc..loc + 4] != [0x50, 0x4b, 0x06, 0x07] {
        return Err("has a damaged zip64 end of central directory".into());
    }
    let offset = u64::from_le_bytes(tail[loc + 8..loc + 16].try_into().expect("8 bytes"));
    f.seek(SeekFrom::Start(offset)).map_err(io)?;
    let mut rec = [0u8; 56];
    f.read_exact(&mut rec).map_err(io)?;
    if rec[..4] != [0x50, 0x4b, 0x06, 0x06] {
        return Err("has a damaged zip64 end of central directory".into());
    }
    Ok(u64::from_le_bytes(rec[32..40].try_into().expect("8 bytes")))
}

/// A name an archive or a description gives, fit to quote: at most 200 characters, with
/// control characters (terminal escapes) shown escaped.
pub fn escaped(s: &str) -> String {
    let mut out: String = s
        .chars()
        .take(200)
        .flat_map(|c| {
            if c.is_control() {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect();
    if s.chars().count() > 200 {
        out.push_str("...");
    }
    out
}

/// Why `id` cannot be an FMU's modelIdentifier: the standard makes it a C identifier (it
/// names the binary and prefixes its functions), so a path is refused.
pub fn check_model_identifier(id: &str) -> Result<(), String> {
    let mut chars = id.chars();
    let ok = matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(format!(
            "modelIdentifier '{}' is not a C identifier (letters, digits and '_', as FMI 2.0 \
             requires); it names the binary inside the archive, so a path is refused",
            escaped(id)
        ))
    }
}

/// Why `source` cannot name an entry inside an SSP: it must be a relative path without
/// '..' or a URI scheme.
pub fn check_inside(source: &str) -> Result<(), String> {
    let p = Path::new(source);
    let bad = source.is_empty()
        || p.is_absolute()
        || source.contains(':')
        || source.contains('\\')
        || p.components()
            .any(|c| !matches!(c, std::path::Component::Normal(_)));
    if bad {
        Err(format!(
            "source '{}' does not name a file inside the archive (a relative path without \
             '..', '.' or a URI scheme, such as resources/Plant.fmu); refused",
            escaped(source)
        ))
    } else {
        Ok(())
    }
}

/// Why the shared library at `so` cannot be loaded here, if its header says so: not an
/// ELF shared object for this machine, or cut short (mapping a truncated binary raises
/// SIGBUS in the loader).
pub fn check_elf(so: &Path) -> Result<(), String> {
    let mut f = std::fs::File::open(so).map_err(|e| format!("cannot open: {e}"))?;
    let size = f.metadata().map_err(|e| e.to_string())?.len();
    let mut h = [0u8; 64];
    let n = read_up_to(&mut f, &mut h)?;
    if n < 64 || &h[..4] != b"\x7fELF" {
        return Err("is not an ELF shared library".into());
    }
    if h[4] != 2 || h[5] != 1 {
        return Err("is not a 64-bit little-endian ELF binary, as this platform needs".into());
    }
    let u16_at = |i: usize| u16::from_le_bytes([h[i], h[i + 1]]) as u64;
    let u64_at = |i: usize| u64::from_le_bytes(h[i..i + 8].try_into().expect("8 bytes"));
    let machine = u16_at(18);
    let here = if cfg!(target_arch = "x86_64") {
        62
    } else if cfg!(target_arch = "aarch64") {
        183
    } else {
        machine
    };
    if machine != here {
        return Err(format!(
            "is built for another processor (ELF machine {machine}, this one is {here})"
        ));
    }
    if u16_at(16) != 3 {
        return Err("is not a shared library (ELF type is not ET_DYN)".into());
    }
    let (phoff, phentsize, phnum) = (u64_at(32), u16_at(54), u16_at(56));
    let (shoff, shentsize, shnum) = (u64_at(40), u16_at(58), u16_at(60));
    let cut = |what: &str| {
        format!("is cut short: its {what} lie beyond its {size} bytes (a truncated binary)")
    };
    if phoff.saturating_add(phentsize * phnum) > size || phentsize < 56 {
        return Err(cut("program headers"));
    }
    if shoff != 0 && shoff.saturating_add(shentsize * shnum) > size {
        return Err(cut("section headers"));
    }
    use std::io::{Seek, SeekFrom};
    f.seek(SeekFrom::Start(phoff)).map_err(|e| e.to_string())?;
    let mut ph = vec![0u8; (phentsize * phnum) as usize];
    if read_up_to(&mut f, &mut ph)? < ph.len() {
        return Err(cut("program headers"));
    }
    for e in ph.chunks_exact(phentsize as usize) {
        let p_type = u32::from_le_bytes(e[0..4].try_into().expect("4 bytes"));
        let offset = u64::from_le_bytes(e[8..16].try_into().expect("8 bytes"));
        let filesz = u64::from_le_bytes(e[32..40].try_into().expect("8 bytes"));
        if p_type == 1 && offset.saturating_add(filesz) > size {
            return Err(cut("loadable segments"));
        }
    }
    Ok(())
}

fn read_up_to(f: &mut std::fs::File, buf: &mut [u8]) -> Result<usize, String> {
    let mut n = 0;
    while n < buf.len() {
        match f.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) => return Err(e.to_string()),
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_identifiers_are_c_identifiers() {
        for ok in ["Hostile", "_x1", "DynamicForceSensor"] {
            assert!(check_model_identifier(ok).is_ok(), "{ok}");
        }
        for bad in [
            "",
            "/x/y/evil",
            "../../x/evil",
            "a.b",
            "1abc",
            "a b",
            "evil\u{1b}[2J",
        ] {
            let e = check_model_identifier(bad).unwrap_err();
            assert!(e.contains("not a C identifier"), "{e}");
            assert!(!e.contains('\u{1b}'), "{e}");
        }
    }

    #[test]
    fn sources_stay_inside() {
        assert!(check_inside("resources/Plant.fmu").is_ok());
        for bad in [
            "/abs.fmu",
            "../up.fmu",
            "resources/../../x.fmu",
            "file:///x.fmu",
            "./a.fmu",
            "",
            "a\\b.fmu",
        ] {
            assert!(check_inside(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_truncated_or_foreign_binary_is_named() {
        let exe = std::env::current_exe().unwrap();
        // A test binary is a PIE (ET_DYN): its header passes.
        check_elf(&exe).unwrap();
        let bytes = std::fs::read(&exe).unwrap();
        let dir = std::env::temp_dir().join(format!("dynfts-elf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cut = dir.join("cut.so");
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        assert!(check_elf(&cut).unwrap_err().contains("cut short"));
        let text = dir.join("text.so");
        std::fs::write(&text, b"#!/bin/sh\necho not a library\n").unwrap();
        assert!(check_elf(&text).unwrap_err().contains("not an ELF"));
        let mut other = bytes[..64].to_vec();
        other[18] = 40; // ARM
        let arm = dir.join("arm.so");
        std::fs::write(&arm, &other).unwrap();
        assert!(check_elf(&arm).unwrap_err().contains("another processor"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn escaping_bounds_and_defuses() {
        let long = "x".repeat(10_000);
        assert!(escaped(&long).len() < 210);
        assert_eq!(escaped("a\u{1b}[31mb"), "a\\u{1b}[31mb");
    }
}
