//! The resource location handed to fmi2Instantiate, as a local path.

use std::path::PathBuf;

/// Decodes `file:` URIs in the forms importers use: `file:/p`, `file:///p`,
/// `file://localhost/p`, `file://host/p` (host kept as a UNC-style prefix) and
/// percent-encoded characters. None for other schemes or malformed escapes. On Windows a drive
/// letter loses the slash before it: `file:///C:/fmu/resources` is `C:/fmu/resources`.
pub fn resource_path(uri: &str) -> Option<PathBuf> {
    decode(uri, cfg!(windows)).map(PathBuf::from)
}

fn decode(uri: &str, windows: bool) -> Option<String> {
    let rest = uri.strip_prefix("file:")?;
    let path = if let Some(after) = rest.strip_prefix("//") {
        let slash = after.find('/').unwrap_or(after.len());
        let (host, path) = after.split_at(slash);
        if host.is_empty() || host.eq_ignore_ascii_case("localhost") {
            path.to_string()
        } else {
            format!("//{host}{path}")
        }
    } else {
        rest.to_string()
    };
    if !path.starts_with('/') {
        return None;
    }
    let path = percent_decode(&path)?;
    let bytes = path.as_bytes();
    if windows && bytes.len() >= 3 && bytes[1].is_ascii_alphabetic() && bytes[2] == b':' {
        return Some(path[1..].to_string());
    }
    Some(path)
}

fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_the_forms_in_use() {
        let p = |s: &str| resource_path(s).map(|p| p.to_string_lossy().into_owned());
        assert_eq!(
            p("file:/tmp/fmu/resources").as_deref(),
            Some("/tmp/fmu/resources")
        );
        assert_eq!(
            p("file:///tmp/fmu/resources/").as_deref(),
            Some("/tmp/fmu/resources/")
        );
        assert_eq!(p("file://localhost/tmp/r").as_deref(), Some("/tmp/r"));
        assert_eq!(
            p("file://server/share/r").as_deref(),
            Some("//server/share/r")
        );
        assert_eq!(
            p("file:///tmp/with%20space/%C3%A9").as_deref(),
            Some("/tmp/with space/é")
        );
    }

    #[test]
    fn a_drive_letter_loses_its_slash_on_windows_only() {
        let uri = "file:///C:/Users/fmu%20user/resources";
        assert_eq!(
            decode(uri, true).as_deref(),
            Some("C:/Users/fmu user/resources")
        );
        assert_eq!(
            decode(uri, false).as_deref(),
            Some("/C:/Users/fmu user/resources")
        );
        assert_eq!(decode("file:///tmp/r", true).as_deref(), Some("/tmp/r"));
        assert_eq!(
            decode("file://server/share/r", true).as_deref(),
            Some("//server/share/r")
        );
    }

    #[test]
    fn rejects_other_schemes_and_bad_escapes() {
        assert!(resource_path("http://example.org/r").is_none());
        assert!(resource_path("file:///tmp/%zz").is_none());
        assert!(resource_path("file:///tmp/%2").is_none());
        assert!(resource_path("file:relative/path").is_none());
    }
}
