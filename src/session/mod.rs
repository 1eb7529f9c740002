//! Files a user keeps — programs and sessions — written atomically (a temp file beside the target, then a rename), so a
//! crash or a full disk never leaves half a file where a good one was.

mod record;

pub use record::{CellSettings, CommandRecord, Session, SessionData, SessionError, now};

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically: the old file stays whole until the new one is complete.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_file_and_leaves_no_temp() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.knot");
        write_atomically(&p, b"drop\n").unwrap();
        write_atomically(&p, b"create\n").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "create\n");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
        assert!(write_atomically(&d.path().join("no/such/dir/x"), b"x").is_err());
    }
}
