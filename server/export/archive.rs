//! A job with its pictures and videos as one file: a tar archive holding `job.toml` (the
//! job file as stored) and `media/NAME` for each picture or video its tasks name. The
//! workbench exports a version as one and imports one back (docs/workbench.md). Reading is
//! bounded: the archive's size is the upload's limit, each entry is read up to `max_entry`
//! bytes, and only those two kinds of entry are accepted, each refused by name otherwise.

use std::io::Read;

/// What an archive holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Bundle {
    pub source: String,
    /// Each picture or video: its name and bytes.
    pub media: Vec<(String, Vec<u8>)>,
}

/// Whether `bytes` are a tar archive (the "ustar" mark of its first header).
pub(crate) fn is_archive(bytes: &[u8]) -> bool {
    bytes.get(257..262) == Some(b"ustar")
}

/// The archive of a job file and its media.
pub(crate) fn write(source: &str, media: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut archive = tar::Builder::new(Vec::new());
    let mut add = |path: &str, data: &[u8]| {
        let mut header = tar::Header::new_ustar();
        header.set_size(data.len() as u64);
        header.set_mode(0o644);
        header.set_cksum();
        // Writing into memory cannot fail.
        let _ = archive.append_data(&mut header, path, data);
    };
    add("job.toml", source.as_bytes());
    for (name, bytes) in media {
        add(&format!("media/{name}"), bytes);
    }
    archive.into_inner().unwrap_or_default()
}

/// Reads an archive back, or says what is wrong with it.
pub(crate) fn read(bytes: &[u8], max_entry: u64) -> Result<Bundle, String> {
    let mut archive = tar::Archive::new(bytes);
    let entries = archive
        .entries()
        .map_err(|err| format!("the archive cannot be read: {err}"))?;
    let (mut source, mut media) = (None, Vec::new());
    for entry in entries {
        let mut entry = entry.map_err(|err| format!("the archive cannot be read: {err}"))?;
        let path = entry
            .path()
            .map_err(|err| format!("the archive cannot be read: {err}"))?
            .to_string_lossy()
            .into_owned();
        if entry.size() > max_entry {
            return Err(format!("{path}: {} bytes is too large", entry.size()));
        }
        let mut data = Vec::new();
        entry
            .by_ref()
            .take(max_entry)
            .read_to_end(&mut data)
            .map_err(|err| format!("{path}: cannot be read: {err}"))?;
        match path.strip_prefix("media/") {
            None if path == "job.toml" => {
                let text = String::from_utf8(data)
                    .map_err(|_| "job.toml: the job file is not text (UTF-8)".to_string())?;
                source = Some(text);
            }
            Some(name) if !name.is_empty() && !name.contains('/') => {
                media.push((name.to_string(), data));
            }
            _ => {
                return Err(format!(
                    "{path}: an archive holds job.toml and media/NAME entries only"
                ));
            }
        }
    }
    let source = source.ok_or_else(|| "the archive holds no job.toml".to_string())?;
    Ok(Bundle { source, media })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_archive_reads_back_as_written() {
        let media = vec![("c1.png".to_string(), b"\x89PNG\r\n\x1a\nx".to_vec())];
        let bytes = write("name = \"J\"\n", &media);
        assert!(is_archive(&bytes));
        let bundle = read(&bytes, 1024).expect("readable");
        assert_eq!(bundle.source, "name = \"J\"\n");
        assert_eq!(bundle.media, media);
    }

    #[test]
    fn an_archive_with_other_entries_or_too_large_ones_is_refused_by_name() {
        let mut archive = tar::Builder::new(Vec::new());
        let mut header = tar::Header::new_ustar();
        header.set_size(3);
        header.set_cksum();
        archive
            .append_data(&mut header, "etc/passwd", &b"x:y"[..])
            .expect("written");
        let bytes = archive.into_inner().expect("an archive");
        assert_eq!(
            read(&bytes, 1024),
            Err("etc/passwd: an archive holds job.toml and media/NAME entries only".into())
        );
        let big = write("name = \"J\"\n", &[("v.mp4".into(), vec![0; 2000])]);
        assert_eq!(
            read(&big, 1024),
            Err("media/v.mp4: 2000 bytes is too large".into())
        );
        assert!(read(b"not an archive", 1024).is_err());
    }
}
