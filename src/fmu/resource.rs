//! `fmuResourceLocation` to a file-system path.
//!
//! Accepts `file:///abs/path`, `file://localhost/abs/path`, `file:/abs/path` and a
//! plain absolute path; percent escapes (`%20`, `%25`, ...) are decoded.

use std::path::PathBuf;

/// Why a resource location cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ResourceError {
    /// A `file://host/...` URI on another machine.
    #[error(
        "fmuResourceLocation `{uri}` names a remote host `{host}`; only local files are supported"
    )]
    Remote {
        /// The URI.
        uri: String,
        /// The host it names.
        host: String,
    },
    /// Another URI scheme.
    #[error("fmuResourceLocation `{uri}` is not a file: URI")]
    NotFile {
        /// The URI.
        uri: String,
    },
    /// A bad percent escape or a path that is not UTF-8.
    #[error("fmuResourceLocation `{uri}`: {why}")]
    Escape {
        /// The URI.
        uri: String,
        /// What is wrong.
        why: String,
    },
}

/// Decode a resource location URI into a directory path.
pub fn resource_path(uri: &str) -> Result<PathBuf, ResourceError> {
    let rest = if let Some(r) = uri.strip_prefix("file://localhost/") {
        format!("/{r}")
    } else if let Some(r) = uri.strip_prefix("file:///") {
        format!("/{r}")
    } else if let Some(r) = uri.strip_prefix("file://") {
        return Err(ResourceError::Remote {
            uri: uri.to_string(),
            host: r.split('/').next().unwrap_or("").to_string(),
        });
    } else if let Some(r) = uri.strip_prefix("file:") {
        r.to_string()
    } else if uri.contains("://") {
        return Err(ResourceError::NotFile {
            uri: uri.to_string(),
        });
    } else {
        // A plain path: taken as it is, without percent decoding.
        return Ok(PathBuf::from(uri));
    };
    Ok(PathBuf::from(percent_decode(&rest).map_err(|why| {
        ResourceError::Escape {
            uri: uri.to_string(),
            why,
        }
    })?))
}

/// Decode `%XX` escapes; `Err` says which is bad (wrapped in [`ResourceError::Escape`]).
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
            .to_string()
            .contains("%zz"));
        assert!(resource_path("file:///tmp/%2")
            .unwrap_err()
            .to_string()
            .contains("truncated"));
        assert!(resource_path("file://server/share")
            .unwrap_err()
            .to_string()
            .contains("server"));
        assert!(resource_path("http://x/y").is_err());
    }
}
