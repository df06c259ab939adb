//! `fmuResourceLocation` to a file-system path.
//!
//! Accepts `file:///abs/path`, `file://localhost/abs/path`, `file:/abs/path` and a
//! plain absolute path; percent escapes (`%20`, `%25`, ...) are decoded.

use std::path::PathBuf;

/// Decode a resource location URI into a directory path.
pub fn resource_path(uri: &str) -> Result<PathBuf, String> {
    let rest = if let Some(r) = uri.strip_prefix("file://localhost/") {
        format!("/{r}")
    } else if let Some(r) = uri.strip_prefix("file:///") {
        format!("/{r}")
    } else if let Some(r) = uri.strip_prefix("file://") {
        return Err(format!(
            "fmuResourceLocation `{uri}` names a remote host `{}`; only local files are supported",
            r.split('/').next().unwrap_or("")
        ));
    } else if let Some(r) = uri.strip_prefix("file:") {
        r.to_string()
    } else if uri.contains("://") {
        return Err(format!("fmuResourceLocation `{uri}` is not a file: URI"));
    } else {
        // A plain path: taken as it is, without percent decoding.
        return Ok(PathBuf::from(uri));
    };
    Ok(PathBuf::from(percent_decode(&rest).map_err(|e| {
        format!("fmuResourceLocation `{uri}`: {e}")
    })?))
}

fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .ok_or_else(|| format!("truncated percent escape at byte {i}"))?;
            let v = u8::from_str_radix(hex, 16)
                .map_err(|_| format!("bad percent escape `%{hex}` at byte {i}"))?;
            out.push(v);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| "the decoded path is not UTF-8".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_the_usual_forms() {
        let want = PathBuf::from("/tmp/a b/50%/resources/");
        assert_eq!(
            resource_path("file:///tmp/a%20b/50%25/resources/").unwrap(),
            want
        );
        assert_eq!(
            resource_path("file:/tmp/a%20b/50%25/resources/").unwrap(),
            want
        );
        assert_eq!(
            resource_path("file://localhost/tmp/a%20b/50%25/resources/").unwrap(),
            want
        );
        assert_eq!(resource_path("/tmp/a b/50%/resources/").unwrap(), want);
    }

    #[test]
    fn refuses_bad_escapes_and_remote_hosts() {
        assert!(resource_path("file:///tmp/%zz")
            .unwrap_err()
            .contains("%zz"));
        assert!(resource_path("file:///tmp/%2")
            .unwrap_err()
            .contains("truncated"));
        assert!(resource_path("file://server/share")
            .unwrap_err()
            .contains("server"));
        assert!(resource_path("http://x/y").is_err());
    }
}
