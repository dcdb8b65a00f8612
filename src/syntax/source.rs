//! Source texts (user files, embedded stdlib files, REPL lines) behind opaque
//! [`SourceId`]s, and byte offset → line:column conversion.
//!
//! No stage reads the file system: whoever owns the I/O (the session) adds
//! texts here and hands the ids on.

/// Opaque handle of one source text in [`Sources`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SourceId(pub u32);

impl std::fmt::Debug for SourceId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "src{}", self.0)
    }
}

/// One source text and the name it is shown under in diagnostics.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// Display name: a path as the user gave it, `<repl:3>`, or `stdlib/coords.mech`.
    pub name: String,
    /// The full text.
    pub text: String,
    /// Byte offset of the start of every line (the first is 0).
    line_starts: Vec<usize>,
}

/// All sources of a session.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    files: Vec<SourceFile>,
}

impl Sources {
    /// An empty set of sources.
    pub fn new() -> Sources {
        Sources::default()
    }

    /// Adds a text under a display name and returns its id.
    pub fn add(&mut self, name: impl Into<String>, text: impl Into<String>) -> SourceId {
        let text = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        self.files.push(SourceFile { name: name.into(), text, line_starts });
        SourceId(self.files.len() as u32 - 1)
    }

    /// The source with this id.
    pub fn get(&self, id: SourceId) -> &SourceFile {
        &self.files[id.0 as usize]
    }

    /// Finds an already added source by display name.
    pub fn find(&self, name: &str) -> Option<SourceId> {
        self.files.iter().position(|f| f.name == name).map(|i| SourceId(i as u32))
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, id: SourceId, byte: usize) -> (usize, usize) {
        let file = self.get(id);
        let byte = byte.min(file.text.len());
        let line = file.line_starts.partition_point(|&s| s <= byte) - 1;
        let start = file.line_starts[line];
        let col = file.text.get(start..byte).map_or(byte - start, |s| s.chars().count());
        (line + 1, col + 1)
    }
}
