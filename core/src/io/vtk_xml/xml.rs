//! A small XML tokenizer for the subset VTK writes: the bytes of a VTK XML file in, a tree of
//! elements (name, attributes, byte ranges of their own character data) out, plus where the
//! `<AppendedData>` payload starts.
//!
//! What it knows: start, end and empty-element tags; attributes in `"` or `'` with the five
//! predefined entities and character references; comments, processing instructions,
//! `<!DOCTYPE ...>` (skipped) and CDATA sections (kept as character data). It does not check
//! names against the XML grammar beyond "no blanks, no `<>/=`", and it does not decode entities
//! in character data (VTK's character data is numbers and base64).
//!
//! The raw `<AppendedData encoding="raw">` section is not XML: the tokenizer stops at its `_`
//! marker and everything after it is payload (as VTK's own parser does). A base64 appended
//! section is character data like any other.

use std::ops::Range;

/// An element: its name, attributes, children and its own character data (not its children's).
#[derive(Debug, Clone)]
pub struct Element {
    /// The tag name as written (e.g. `DataArray`; case-sensitive).
    pub name: String,
    /// Attributes in the order written, values with entities and character references decoded.
    pub attrs: Vec<(String, String)>,
    /// Indices into [`Document::elements`], in document order.
    pub children: Vec<usize>,
    /// Byte ranges of the element's own character data, in order (children excluded).
    pub text: Vec<Range<usize>>,
    /// Byte offset of the `<` of the start tag.
    pub start: usize,
}

impl Element {
    /// The value of attribute `name` (exact, case-sensitive, as VTK's parser).
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

/// Where the payload of an `<AppendedData>` section (raw or base64) is.
#[derive(Debug, Clone, Copy)]
pub struct Appended {
    /// The element (its index in [`Document::elements`]).
    pub element: usize,
    /// The byte after the `_` marker: `offset="0"` of a DataArray refers to it.
    pub data_start: usize,
    /// True for `encoding="base64"` (the payload is the element's character data after `_`).
    pub base64: bool,
}

/// A parsed document: every element in document order (`0` is the root).
#[derive(Debug, Clone)]
pub struct Document {
    /// All elements in document order; parents refer to children by index.
    pub elements: Vec<Element>,
    /// The `<AppendedData>` section, when the file has one; for a raw one, parsing stopped at
    /// its `_` marker.
    pub appended: Option<Appended>,
}

/// A tokenizer error: what, and the byte offset where it was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct XmlError {
    /// Byte offset in the file where the problem was found.
    pub offset: usize,
    /// What is wrong, for a reader error's message.
    pub message: String,
}

/// Deepest element nesting accepted (VTK files nest a handful of levels; `.vtm` blocks a few more).
pub const MAX_DEPTH: usize = 256;

fn err<T>(offset: usize, message: impl Into<String>) -> Result<T, XmlError> {
    Err(XmlError {
        offset,
        message: message.into(),
    })
}

/// 1-based line of byte `offset` (for messages about the XML text).
pub fn line_of(bytes: &[u8], offset: usize) -> usize {
    1 + bytes[..offset.min(bytes.len())]
        .iter()
        .filter(|&&c| c == b'\n')
        .count()
}

fn is_space(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\r' | b'\n')
}

fn is_name_char(c: u8) -> bool {
    !is_space(c) && !matches!(c, b'<' | b'>' | b'/' | b'=' | b'"' | b'\'' | b'?' | b'!')
}

/// Finds `needle` in `hay` from `from`; the index of its first byte.
fn find(hay: &[u8], from: usize, needle: &[u8]) -> Option<usize> {
    if from > hay.len() {
        return None;
    }
    hay[from..]
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|p| p + from)
}

/// Parses the document.
pub fn parse(b: &[u8]) -> Result<Document, XmlError> {
    let mut pos = if b.starts_with(b"\xef\xbb\xbf") { 3 } else { 0 };
    let mut elements: Vec<Element> = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    let mut appended = None;
    let mut root_closed = false;
    while pos < b.len() {
        if b[pos] != b'<' {
            // Character data up to the next tag.
            let end = b[pos..]
                .iter()
                .position(|&c| c == b'<')
                .map_or(b.len(), |p| p + pos);
            match stack.last() {
                Some(&top) => elements[top].text.push(pos..end),
                None => {
                    if let Some(p) = b[pos..end].iter().position(|&c| !is_space(c)) {
                        return err(pos + p, "text outside the root element");
                    }
                }
            }
            pos = end;
            continue;
        }
        let rest = &b[pos..];
        if rest.starts_with(b"<!--") {
            pos = find(b, pos + 4, b"-->").ok_or(XmlError {
                offset: pos,
                message: "comment not closed (no `-->`)".into(),
            })? + 3;
        } else if rest.starts_with(b"<![CDATA[") {
            let end = find(b, pos + 9, b"]]>").ok_or(XmlError {
                offset: pos,
                message: "CDATA section not closed (no `]]>`)".into(),
            })?;
            match stack.last() {
                Some(&top) => elements[top].text.push(pos + 9..end),
                None => return err(pos, "CDATA outside the root element"),
            }
            pos = end + 3;
        } else if rest.starts_with(b"<?") {
            pos = find(b, pos + 2, b"?>").ok_or(XmlError {
                offset: pos,
                message: "processing instruction not closed (no `?>`)".into(),
            })? + 2;
        } else if rest.starts_with(b"<!") {
            // <!DOCTYPE ...> (no internal subset in anything VTK writes).
            pos = b[pos..].iter().position(|&c| c == b'>').ok_or(XmlError {
                offset: pos,
                message: "declaration not closed (no `>`)".into(),
            })? + pos
                + 1;
        } else if rest.starts_with(b"</") {
            let start = pos;
            let mut p = pos + 2;
            let n0 = p;
            while p < b.len() && is_name_char(b[p]) {
                p += 1;
            }
            let name = &b[n0..p];
            while p < b.len() && is_space(b[p]) {
                p += 1;
            }
            if p >= b.len() || b[p] != b'>' {
                return err(start, "end tag not closed (no `>`)");
            }
            let Some(top) = stack.pop() else {
                return err(
                    start,
                    format!("end tag </{}> with no open element", show(name)),
                );
            };
            if elements[top].name.as_bytes() != name {
                return err(
                    start,
                    format!(
                        "end tag </{}> does not match the open <{}>",
                        show(name),
                        elements[top].name
                    ),
                );
            }
            if stack.is_empty() {
                root_closed = true;
            }
            pos = p + 1;
        } else {
            let start = pos;
            if root_closed || (stack.is_empty() && !elements.is_empty()) {
                return err(start, "a second root element");
            }
            let (el, end, empty) = start_tag(b, pos)?;
            let idx = elements.len();
            let is_appended = el.name == "AppendedData";
            let base64 = el.attr("encoding") == Some("base64");
            if let Some(&top) = stack.last() {
                elements[top].children.push(idx);
            }
            elements.push(el);
            pos = end;
            if !empty {
                if stack.len() >= MAX_DEPTH {
                    return err(start, format!("elements nested deeper than {MAX_DEPTH}"));
                }
                stack.push(idx);
            }
            if is_appended && !empty {
                // The payload starts after the `_` that follows blanks.
                let mut p = pos;
                while p < b.len() && is_space(b[p]) {
                    p += 1;
                }
                if p >= b.len() || b[p] != b'_' {
                    return err(
                        p.min(b.len()),
                        "<AppendedData> must start with `_` (after blanks)",
                    );
                }
                appended = Some(Appended {
                    element: idx,
                    data_start: p + 1,
                    base64,
                });
                if !base64 {
                    // Raw bytes up to the end: not XML any more.
                    return Ok(Document { elements, appended });
                }
                pos = p + 1;
            }
        }
    }
    if elements.is_empty() {
        return err(b.len(), "no element in the file");
    }
    if let Some(&top) = stack.last() {
        return err(
            b.len(),
            format!(
                "the file ends inside <{}> (opened at line {})",
                elements[top].name,
                line_of(b, elements[top].start)
            ),
        );
    }
    Ok(Document { elements, appended })
}

/// Parses a start tag at `pos` (`<name a="v" ...>` or `.../>`): the element, the offset after
/// it, and whether it was empty (`/>`).
fn start_tag(b: &[u8], pos: usize) -> Result<(Element, usize, bool), XmlError> {
    let start = pos;
    let mut p = pos + 1;
    let n0 = p;
    while p < b.len() && is_name_char(b[p]) {
        p += 1;
    }
    if p == n0 {
        return err(start, "`<` not followed by an element name");
    }
    let name = String::from_utf8_lossy(&b[n0..p]).into_owned();
    let mut attrs = Vec::new();
    loop {
        while p < b.len() && is_space(b[p]) {
            p += 1;
        }
        if p >= b.len() {
            return err(start, format!("the file ends inside the tag <{name}"));
        }
        match b[p] {
            b'>' => {
                return Ok((el(name, attrs, start), p + 1, false));
            }
            b'/' => {
                if b.get(p + 1) == Some(&b'>') {
                    return Ok((el(name, attrs, start), p + 2, true));
                }
                return err(p, format!("`/` not followed by `>` in the tag <{name}"));
            }
            _ => {}
        }
        let k0 = p;
        while p < b.len() && is_name_char(b[p]) {
            p += 1;
        }
        if p == k0 {
            return err(
                p,
                format!("unexpected `{}` in the tag <{name}>", show(&b[p..p + 1])),
            );
        }
        let key = String::from_utf8_lossy(&b[k0..p]).into_owned();
        while p < b.len() && is_space(b[p]) {
            p += 1;
        }
        if p >= b.len() || b[p] != b'=' {
            return err(p.min(b.len()), format!("attribute {key} has no `=`"));
        }
        p += 1;
        while p < b.len() && is_space(b[p]) {
            p += 1;
        }
        let Some(&q) = b.get(p) else {
            return err(b.len(), format!("the file ends inside the tag <{name}"));
        };
        if q != b'"' && q != b'\'' {
            return err(p, format!("the value of attribute {key} is not quoted"));
        }
        let v0 = p + 1;
        let v1 = b[v0..]
            .iter()
            .position(|&c| c == q)
            .map(|e| e + v0)
            .ok_or(XmlError {
                offset: p,
                message: format!("the value of attribute {key} is not closed"),
            })?;
        let value = unescape(&b[v0..v1]).map_err(|(off, m)| XmlError {
            offset: v0 + off,
            message: format!("attribute {key}: {m}"),
        })?;
        attrs.push((key, value));
        p = v1 + 1;
    }
}

fn el(name: String, attrs: Vec<(String, String)>, start: usize) -> Element {
    Element {
        name,
        attrs,
        children: Vec::new(),
        text: Vec::new(),
        start,
    }
}

/// Decodes entity and character references in an attribute value.
fn unescape(v: &[u8]) -> Result<String, (usize, String)> {
    if !v.contains(&b'&') {
        return Ok(String::from_utf8_lossy(v).into_owned());
    }
    let mut out = Vec::with_capacity(v.len());
    let mut i = 0;
    while i < v.len() {
        if v[i] != b'&' {
            out.push(v[i]);
            i += 1;
            continue;
        }
        let Some(semi) = v[i..].iter().position(|&c| c == b';').map(|p| p + i) else {
            return Err((i, "`&` without a closing `;`".into()));
        };
        let ent = &v[i + 1..semi];
        let ch: Option<char> = match ent {
            b"lt" => Some('<'),
            b"gt" => Some('>'),
            b"amp" => Some('&'),
            b"quot" => Some('"'),
            b"apos" => Some('\''),
            _ if ent.first() == Some(&b'#') => {
                let s = std::str::from_utf8(&ent[1..]).unwrap_or("");
                let n = match s.strip_prefix('x').or_else(|| s.strip_prefix('X')) {
                    Some(h) => u32::from_str_radix(h, 16).ok(),
                    None => s.parse::<u32>().ok(),
                };
                n.and_then(char::from_u32)
            }
            _ => None,
        };
        let Some(ch) = ch else {
            return Err((i, format!("unknown reference &{};", show(ent))));
        };
        let mut buf = [0u8; 4];
        out.extend_from_slice(ch.encode_utf8(&mut buf).as_bytes());
        i = semi + 1;
    }
    Ok(String::from_utf8_lossy(&out).into_owned())
}

/// A short printable form of some bytes, for messages.
pub fn show(b: &[u8]) -> String {
    let s: String = String::from_utf8_lossy(&b[..b.len().min(40)])
        .chars()
        .map(|c| if c.is_control() { '?' } else { c })
        .collect();
    if b.len() > 40 {
        format!("{s}...")
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_attributes_and_text() {
        let d = parse(
            b"\xef\xbb\xbf<?xml version=\"1.0\"?>\n<!-- c --><A x=\"1 &amp; 2\" y='&#65;'><B/>t1<C>u</C>t2</A>\n",
        )
        .unwrap();
        assert_eq!(d.elements.len(), 3);
        let a = &d.elements[0];
        assert_eq!(a.attr("x"), Some("1 & 2"));
        assert_eq!(a.attr("y"), Some("A"));
        assert_eq!(a.children, vec![1, 2]);
        assert_eq!(a.text.len(), 2);
    }

    #[test]
    fn raw_appended_stops_the_tokenizer() {
        let text = b"<V><AppendedData encoding=\"raw\">\n  _\x00<</V>garbage";
        let d = parse(text).unwrap();
        let ap = d.appended.unwrap();
        assert!(!ap.base64);
        assert_eq!(
            ap.data_start,
            text.iter().position(|&c| c == b'_').unwrap() + 1
        );
    }

    #[test]
    fn errors_say_where() {
        assert_eq!(parse(b"<A><B></A>").unwrap_err().offset, 6);
        assert!(parse(b"<A x=1/>").is_err());
        assert!(parse(b"<A>")
            .unwrap_err()
            .message
            .contains("ends inside <A>"));
        assert!(parse(b"<A/><B/>").is_err());
        assert!(parse(b"").is_err());
        let deep = "<a>".repeat(MAX_DEPTH + 1);
        assert!(parse(deep.as_bytes())
            .unwrap_err()
            .message
            .contains("deeper"));
    }
}
