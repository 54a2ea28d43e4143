//! A minimal ZIP archive writer (PKWARE APPNOTE 6.3, "stored" entries
//! only, no ZIP64): what an FMU needs, without a compression dependency.
//! Entries are written in the given order, each with its local header,
//! then the central directory and its end record; every CRC-32 is the
//! IEEE polynomial `0xEDB88320` (reflected).  A fixed time stamp
//! (1980-01-01 00:00) keeps the archive a function of its contents.

/// The CRC-32 (IEEE 802.3) of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
        }
    }
    !crc
}

/// The MS-DOS date of 1980-01-01 (day 1, month 1, year 0).
const DOS_DATE: u16 = (1 << 5) | 1;

/// Why an archive cannot be written in this format.
#[derive(Debug, PartialEq, Eq)]
pub struct TooLarge(pub String);

/// The archive of `entries` (`/`-separated name, contents).  Errors when
/// a name or an entry or the whole archive exceeds the 16/32-bit fields
/// of the format.
pub fn archive(entries: &[(String, Vec<u8>)]) -> Result<Vec<u8>, TooLarge> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, data) in entries {
        let name_len = u16::try_from(name.len())
            .map_err(|_| TooLarge(format!("entry name {name:?} is too long")))?;
        let size = u32::try_from(data.len())
            .map_err(|_| TooLarge(format!("entry {name} is larger than 4 GiB")))?;
        let offset = u32::try_from(out.len())
            .map_err(|_| TooLarge("the archive is larger than 4 GiB".into()))?;
        let crc = crc32(data);
        // Local file header.
        out.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        put_common(&mut out, crc, size, name_len);
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(data);
        // Central directory header.
        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        central.extend_from_slice(&20u16.to_le_bytes()); // made by: 2.0, MS-DOS
        put_common(&mut central, crc, size, name_len);
        central.extend_from_slice(&0u16.to_le_bytes()); // comment length
        central.extend_from_slice(&0u16.to_le_bytes()); // disk number
        central.extend_from_slice(&0u16.to_le_bytes()); // internal attributes
        central.extend_from_slice(&0u32.to_le_bytes()); // external attributes
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
    }
    let count =
        u16::try_from(entries.len()).map_err(|_| TooLarge("more than 65535 entries".into()))?;
    let cd_offset = u32::try_from(out.len())
        .map_err(|_| TooLarge("the archive is larger than 4 GiB".into()))?;
    let cd_size = u32::try_from(central.len())
        .map_err(|_| TooLarge("the central directory is larger than 4 GiB".into()))?;
    out.extend_from_slice(&central);
    // End of central directory record.
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes()); // this disk
    out.extend_from_slice(&0u16.to_le_bytes()); // disk with the directory
    out.extend_from_slice(&count.to_le_bytes());
    out.extend_from_slice(&count.to_le_bytes());
    out.extend_from_slice(&cd_size.to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes()); // comment length
    Ok(out)
}

/// The fields shared by the local and the central header, from "version
/// needed" to "extra field length".
fn put_common(out: &mut Vec<u8>, crc: u32, size: u32, name_len: u16) {
    out.extend_from_slice(&10u16.to_le_bytes()); // version needed: 1.0 (stored)
    out.extend_from_slice(&0u16.to_le_bytes()); // flags
    out.extend_from_slice(&0u16.to_le_bytes()); // method: stored
    out.extend_from_slice(&0u16.to_le_bytes()); // time 00:00:00
    out.extend_from_slice(&DOS_DATE.to_le_bytes());
    out.extend_from_slice(&crc.to_le_bytes());
    out.extend_from_slice(&size.to_le_bytes()); // compressed size
    out.extend_from_slice(&size.to_le_bytes()); // uncompressed size
    out.extend_from_slice(&name_len.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes()); // extra field length
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_of_the_check_string() {
        // The standard check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn python_zipfile_reads_the_archive_back() {
        let Ok(py) = which("python3") else {
            eprintln!("no python3: skipping the independent reader");
            return;
        };
        let entries = vec![
            ("modelDescription.xml".to_string(), b"<x/>\n".to_vec()),
            ("binaries/linux64/m.so".to_string(), (0..=255u8).collect()),
            ("sources/empty.c".to_string(), Vec::new()),
        ];
        let bytes = archive(&entries).unwrap();
        let dir = std::env::temp_dir().join(format!("lpvev-zip-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.zip");
        std::fs::write(&path, &bytes).unwrap();
        let script = "import sys, zipfile\n\
                      z = zipfile.ZipFile(sys.argv[1])\n\
                      assert z.testzip() is None\n\
                      for i in z.infolist():\n    \
                      d = z.read(i)\n    \
                      print(i.filename, len(d), sum(d))\n";
        let o = std::process::Command::new(py)
            .args(["-c", script])
            .arg(&path)
            .output()
            .unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let want: String = entries
            .iter()
            .map(|(n, d)| {
                format!(
                    "{n} {} {}\n",
                    d.len(),
                    d.iter().map(|&b| u64::from(b)).sum::<u64>()
                )
            })
            .collect();
        assert_eq!(String::from_utf8_lossy(&o.stdout), want);
    }

    fn which(tool: &str) -> Result<std::path::PathBuf, ()> {
        let path = std::env::var_os("PATH").ok_or(())?;
        std::env::split_paths(&path)
            .map(|d| d.join(tool))
            .find(|p| p.is_file())
            .ok_or(())
    }
}
