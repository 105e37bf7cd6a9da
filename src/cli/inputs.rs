//! `--input FILE[:key=value...]`: one input with its own options — the text in, the path and
//! the library's [`InputStyle`] out.
//!
//! The options are the parts that begin at a `:` followed by a known key and `=` (`color=`,
//! `color-by=`, `opacity=`, `edges=`); the path is everything before the first of them, so a
//! path may hold `:` (`C:\mesh.vtk`, `run:3.vtk`) and a value may too (`color-by=velocity:x`).

use meshshot_core::framing::InputStyle;
use meshshot_core::text::Color;
use std::path::PathBuf;

/// The keys an `--input` may carry.
pub const KEYS: [&str; 4] = ["color", "color-by", "opacity", "edges"];

/// One `--input`: a file and its own options.
#[derive(Debug, Clone, PartialEq)]
pub struct InputArg {
    /// The file (`-`: standard input).
    pub path: PathBuf,
    /// Its options over the shared ones.
    pub style: InputStyle,
}

/// Where each option part starts: the byte offset of its `:`, for every `:` followed by a
/// known `key=`.
fn option_starts(s: &str) -> Vec<usize> {
    s.match_indices(':')
        .map(|(i, _)| i)
        .filter(|&i| {
            let rest = &s[i + 1..];
            KEYS.iter().any(|k| {
                rest.strip_prefix(k)
                    .is_some_and(|after| after.starts_with('='))
            })
        })
        .collect()
}

impl std::str::FromStr for InputArg {
    type Err = String;

    fn from_str(s: &str) -> Result<InputArg, String> {
        let starts = option_starts(s);
        let path_end = starts.first().copied().unwrap_or(s.len());
        let path = &s[..path_end];
        if path.is_empty() {
            return Err(format!(
                "{s:?}: expected FILE[:key=value...]; the file is missing"
            ));
        }
        // A `:word=` in the path is most likely a misspelt key.
        if let Some((_, rest)) = path.rsplit_once(':') {
            if let Some((word, _)) = rest.split_once('=') {
                if !word.is_empty() && word.chars().all(|c| c.is_ascii_alphabetic() || c == '-') {
                    return Err(format!(
                        "unknown input option {word:?} (known: {})",
                        KEYS.join(", ")
                    ));
                }
            }
        }
        let mut style = InputStyle::default();
        let mut ends = starts.iter().skip(1).copied().chain([s.len()]);
        for &start in &starts {
            let part = &s[start + 1..ends.next().unwrap_or(s.len())];
            let (key, value) = part.split_once('=').expect("a part starts with key=");
            let seen = match key {
                "color" => style.color.is_some(),
                "color-by" => style.color_by.is_some(),
                "opacity" => style.opacity.is_some(),
                _ => style.edges.is_some(),
            };
            if seen {
                return Err(format!("{key} is given twice"));
            }
            match key {
                "color" => {
                    style.color = Some(
                        value
                            .parse::<Color>()
                            .map_err(|e| format!("color={value}: {e}"))?
                            .0,
                    )
                }
                "color-by" => {
                    if value.is_empty() {
                        return Err("color-by= needs an array name".into());
                    }
                    style.color_by = Some(value.to_string())
                }
                "opacity" => style.opacity = Some(parse_opacity(value)?),
                _ => {
                    style.edges = Some(if ["off", "none"].contains(&value) {
                        None
                    } else {
                        Some(
                            value
                                .parse::<Color>()
                                .map_err(|e| format!("edges={value}: {e} (or off)"))?
                                .0,
                        )
                    })
                }
            }
        }
        Ok(InputArg {
            path: PathBuf::from(path),
            style,
        })
    }
}

/// Each mesh with its view: the shared one with the input's own choices put in. An input's
/// `edges=COLOR` is drawn at `edge_width` (`--edge-width`), with or without `--edges`, as
/// `render` draws it.
pub fn styled_inputs<'a>(
    meshes: &'a [meshshot_core::Mesh],
    styles: &[&InputStyle],
    spec: &meshshot_core::framing::ViewSpec,
    edge_width: u32,
) -> Vec<(&'a meshshot_core::Mesh, meshshot_core::framing::ViewSpec)> {
    meshes
        .iter()
        .zip(styles)
        .map(|(mesh, style)| (mesh, style.apply_with_width(spec, edge_width)))
        .collect()
}

/// An opacity: a number from 0 to 1.
pub fn parse_opacity(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|a| (0.0..=1.0).contains(a))
        .ok_or_else(|| format!("opacity {s:?} must be a number from 0 to 1"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<InputArg, String> {
        s.parse()
    }

    #[test]
    fn paths_keep_their_colons_and_values_theirs() {
        let a = parse("run:3.vtk:color=red:opacity=0.5").unwrap();
        assert_eq!(a.path, PathBuf::from("run:3.vtk"));
        assert_eq!(a.style.color, Some([255, 0, 0]));
        assert_eq!(a.style.opacity, Some(0.5));
        let b = parse(r"C:\m.vtk:color-by=velocity:x:edges=off").unwrap();
        assert_eq!(b.path, PathBuf::from(r"C:\m.vtk"));
        assert_eq!(b.style.color_by.as_deref(), Some("velocity:x"));
        assert_eq!(b.style.edges, Some(None));
        let c = parse("plain.stl").unwrap();
        assert_eq!(c.style, InputStyle::default());
        assert_eq!(
            parse("m.vtk:edges=#ff8000").unwrap().style.edges,
            Some(Some([255, 128, 0]))
        );
    }

    #[test]
    fn styled_inputs_put_each_inputs_choices_over_the_shared_view() {
        use meshshot_core::framing::{EdgeStyle, ViewSpec};
        let meshes = [
            meshshot_core::Mesh::default(),
            meshshot_core::Mesh::default(),
        ];
        let shared = ViewSpec {
            opacity: 0.8,
            ..ViewSpec::default()
        };
        let own = parse("a.vtk:color=red:edges=white").unwrap().style;
        let plain = InputStyle::default();
        let inputs = styled_inputs(&meshes, &[&own, &plain], &shared, 3);
        assert_eq!(inputs[0].1.color, Some([255, 0, 0]));
        assert_eq!(inputs[0].1.opacity, 0.8);
        // The input's edges at the shared --edge-width, though --edges was not given.
        assert_eq!(
            inputs[0].1.edges,
            Some(EdgeStyle {
                color: [255, 255, 255],
                width: 3
            })
        );
        assert_eq!(inputs[1].1, shared);
    }

    #[test]
    fn bad_options_are_named() {
        for (text, says) in [
            ("m.vtk:colour=red", "colour"),
            ("m.vtk:opacity=2", "opacity"),
            ("m.vtk:opacity=x", "opacity"),
            ("m.vtk:color=nocolour", "color="),
            ("m.vtk:color=red:color=blue", "twice"),
            ("m.vtk:edges=maybe", "edges="),
            (":color=red", "file is missing"),
            ("m.vtk:color-by=", "color-by"),
        ] {
            let e = parse(text).unwrap_err();
            assert!(e.contains(says), "{text}: {e}");
        }
    }
}
