//! JSON, TOML and markdown files on top of [`write_atomic`](super::write_atomic).

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::write_atomic;
use crate::error::{Error, Result};

/// Pretty JSON with a trailing newline (the suite's canonical JSON text).
pub fn to_json_string<T: Serialize + ?Sized>(value: &T) -> serde_json::Result<String> {
    let mut s = serde_json::to_string_pretty(value)?;
    s.push('\n');
    Ok(s)
}

/// Writes `value` as pretty JSON, atomically.
pub fn write_json<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<()> {
    let text = to_json_string(value).map_err(|e| Error::invalid(path, "json", e.to_string()))?;
    write_atomic(path, text.as_bytes())
}

/// Writes `value` as TOML, atomically.
pub fn write_toml<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<()> {
    let text = toml::to_string(value).map_err(|e| Error::invalid(path, "toml", e.to_string()))?;
    write_atomic(path, text.as_bytes())
}

/// Writes markdown (or any UTF-8 text), atomically.
pub fn write_markdown(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())
}

/// Reads a UTF-8 text file; the error names the file.
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, "read", e))?;
    String::from_utf8(bytes).map_err(|e| Error::invalid(path, "text", format!("not UTF-8: {e}")))
}

/// Reads and deserializes a JSON file; errors name the file and the serde reason
/// (which includes line and column).
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = read_text(path)?;
    serde_json::from_str(&text).map_err(|e| Error::invalid(path, "json", e.to_string()))
}

/// Reads and deserializes a TOML file; errors name the file and the offending key.
pub fn read_toml<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = read_text(path)?;
    toml::from_str(&text)
        .map_err(|e| Error::invalid(path, "toml", e.to_string().replace('\n', " ")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, PartialEq, Serialize, Deserialize, Default)]
    #[serde(deny_unknown_fields)]
    struct Cfg {
        a: u32,
        b: f64,
    }

    #[test]
    fn json_and_toml_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let c = Cfg { a: 3, b: 0.25 };
        write_json(&dir.path().join("c.json"), &c).unwrap();
        write_toml(&dir.path().join("c.toml"), &c).unwrap();
        assert_eq!(read_json::<Cfg>(&dir.path().join("c.json")).unwrap(), c);
        assert_eq!(read_toml::<Cfg>(&dir.path().join("c.toml")).unwrap(), c);
    }

    #[test]
    fn unknown_toml_key_names_file_and_key() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.toml");
        std::fs::write(&p, "a = 1\nb = 2.0\nzeta = 3\n").unwrap();
        let err = read_toml::<Cfg>(&p).unwrap_err().to_string();
        assert!(err.contains("bad.toml") && err.contains("zeta"), "{err}");
        assert!(!err.contains('\n'), "{err}");
    }

    #[test]
    fn missing_file_names_path() {
        let err = read_json::<Cfg>(Path::new("/nonexistent/x.json"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("/nonexistent/x.json: cannot read"), "{err}");
    }
}
