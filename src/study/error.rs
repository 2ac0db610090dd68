//! Study-file errors that point at file:line:col and say what was expected.

use std::fmt;
use toml_edit::{Document, Item, Value};

/// A segment of a path into the study file.
#[derive(Clone, Debug, PartialEq)]
pub enum Seg {
    /// A table key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// Builds a path from keys and indices: `path!["analysis", 0, "omega"]`.
#[macro_export]
macro_rules! path {
    ($($s:expr),* $(,)?) => { [$($crate::study::error::Seg::from($s)),*] };
}

impl From<&str> for Seg {
    fn from(s: &str) -> Self {
        Seg::Key(s.to_string())
    }
}
impl From<String> for Seg {
    fn from(s: String) -> Self {
        Seg::Key(s)
    }
}
impl From<usize> for Seg {
    fn from(i: usize) -> Self {
        Seg::Index(i)
    }
}

/// An unusable study file (exit code 2).
#[derive(Clone, Debug, PartialEq)]
pub struct StudyError {
    /// The file.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub col: usize,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for StudyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file, self.line, self.col, self.message
        )
    }
}

impl std::error::Error for StudyError {}

/// Source text with the means to turn byte offsets and key paths into positions.
pub struct Source<'a> {
    /// The file name shown in messages.
    pub file: &'a str,
    /// The text.
    pub text: &'a str,
    doc: Document<&'a str>,
}

impl<'a> Source<'a> {
    /// Parses a study file's text (TOML syntax errors are positioned here).
    pub fn new(file: &'a str, text: &'a str) -> Result<Self, StudyError> {
        match Document::parse(text) {
            Ok(doc) => Ok(Source { file, text, doc }),
            Err(e) => {
                let (line, col) = line_col(text, e.span().map_or(0, |s| s.start));
                Err(StudyError {
                    file: file.to_string(),
                    line,
                    col,
                    message: e.message().trim().to_string(),
                })
            }
        }
    }

    /// The parsed document, with spans.
    pub fn document(&self) -> &Document<&'a str> {
        &self.doc
    }

    /// An error at a byte offset.
    pub fn at_offset(&self, offset: usize, message: impl Into<String>) -> StudyError {
        let (line, col) = line_col(self.text, offset);
        StudyError {
            file: self.file.to_string(),
            line,
            col,
            message: message.into(),
        }
    }

    /// An error at the value found at `path` (or at its nearest existing ancestor).
    pub fn at(&self, path: &[Seg], message: impl Into<String>) -> StudyError {
        let offset = self.span_of(path).unwrap_or(0);
        let dotted = dotted(path);
        let message = message.into();
        let message = if dotted.is_empty() {
            message
        } else {
            format!("`{dotted}`: {message}")
        };
        self.at_offset(offset, message)
    }

    /// Start offset of the value at `path`, or of the deepest ancestor that exists.
    fn span_of(&self, path: &[Seg]) -> Option<usize> {
        let doc = &self.doc;
        let mut best = None;
        let mut node = Node::Item(doc.as_item());
        for seg in path {
            let next = match (&node, seg) {
                (Node::Item(it), Seg::Key(k)) => match it {
                    Item::Table(t) => {
                        let key_span = t.key(k).and_then(|k| k.span());
                        if let Some(s) = key_span {
                            best = Some(s.start);
                        }
                        t.get(k).map(Node::Item)
                    }
                    Item::Value(Value::InlineTable(t)) => {
                        if let Some(s) = t.key(k).and_then(|k| k.span()) {
                            best = Some(s.start);
                        }
                        t.get(k).map(Node::Value)
                    }
                    _ => None,
                },
                (Node::Value(Value::InlineTable(t)), Seg::Key(k)) => {
                    if let Some(s) = t.key(k).and_then(|k| k.span()) {
                        best = Some(s.start);
                    }
                    t.get(k).map(Node::Value)
                }
                (Node::Item(Item::ArrayOfTables(a)), Seg::Index(i)) => a.get(*i).map(Node::Table),
                (Node::Item(Item::Value(Value::Array(a))), Seg::Index(i))
                | (Node::Value(Value::Array(a)), Seg::Index(i)) => a.get(*i).map(Node::Value),
                (Node::Table(t), Seg::Key(k)) => {
                    if let Some(s) = t.key(k).and_then(|k| k.span()) {
                        best = Some(s.start);
                    }
                    t.get(k).map(Node::Item)
                }
                _ => None,
            };
            match next {
                Some(n) => {
                    if let Some(s) = n.span() {
                        best = Some(s);
                    }
                    node = n;
                }
                None => break,
            }
        }
        best
    }
}

enum Node<'d> {
    Item(&'d Item),
    Value(&'d Value),
    Table(&'d toml_edit::Table),
}

impl Node<'_> {
    fn span(&self) -> Option<usize> {
        match self {
            Node::Item(i) => i.span().map(|s| s.start),
            Node::Value(v) => v.span().map(|s| s.start),
            Node::Table(t) => t.span().map(|s| s.start),
        }
    }
}

/// 1-based (line, column) of a byte offset; the column counts characters.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |p| p + 1);
    (line, before[start..].chars().count() + 1)
}

/// `analysis[0].omega` style rendering of a path.
fn dotted(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}
