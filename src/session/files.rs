//! The session's file system access: `use`d files read relative to the
//! file that uses them ([`FileLoader`]), and the files commands write.

use std::path::Path;

use crate::model::SourceLoader;
use crate::syntax::source::{SourceId, Sources};

use super::error::CommandError;

/// Reads `use`d files relative to the file that uses them.
pub struct FileLoader;

impl SourceLoader for FileLoader {
    fn load(&mut self, sources: &mut Sources, path: &str, from: SourceId) -> Result<SourceId, String> {
        let base = Path::new(&sources.get(from).name).parent().map(Path::to_path_buf).unwrap_or_default();
        let mut candidates = vec![base.join(path)];
        if !path.ends_with(".mech") {
            candidates.push(base.join(format!("{path}.mech")));
        }
        for c in &candidates {
            let name = c.display().to_string();
            if let Some(id) = sources.find(&name) {
                return Ok(id);
            }
            if let Ok(bytes) = std::fs::read(c) {
                let text = String::from_utf8(bytes).map_err(|_| format!("`{name}` is not valid UTF-8"))?;
                return Ok(sources.add(name, text));
            }
        }
        Err(format!(
            "no such file (looked for {})",
            candidates.iter().map(|c| format!("`{}`", c.display())).collect::<Vec<_>>().join(", ")
        ))
    }
}

/// Writes a text file.
pub fn write_text(path: &str, text: &str) -> Result<(), CommandError> {
    std::fs::write(path, text).map_err(|e| CommandError::CannotWrite { path: path.to_string(), reason: e.to_string() })
}
