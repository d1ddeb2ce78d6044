//! A tolerant pre-scan of the raw XML, run before the URDF parser.
//!
//! Why: urdf-rs reports an unevaluated xacro expression inside a number as an opaque
//! float-parse error, and silently returns zero links for a xacro macro file. This scan
//! finds both first, so the error can name the joint or link and the attribute.

use std::path::Path;

use super::UrdfError;

/// One element seen by the scanner: its tag and its `name` attribute, if any.
#[derive(Clone, Debug)]
struct Open {
    tag: String,
    name: Option<String>,
}

/// Parsed attributes of one start tag.
fn attributes(tag_body: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let bytes = tag_body.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        // attribute name
        while i < bytes.len() && (bytes[i].is_ascii_whitespace() || bytes[i] == b'/') {
            i += 1;
        }
        let start = i;
        while i < bytes.len() && bytes[i] != b'=' && !bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        let name = tag_body[start..i].to_string();
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i >= bytes.len() || bytes[i] != b'=' {
            continue;
        }
        i += 1;
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i >= bytes.len() {
            break;
        }
        let quote = bytes[i];
        if quote != b'"' && quote != b'\'' {
            continue;
        }
        i += 1;
        let vstart = i;
        while i < bytes.len() && bytes[i] != quote {
            i += 1;
        }
        out.push((name, tag_body[vstart..i.min(bytes.len())].to_string()));
        i += 1;
    }
    out
}

/// Describe the element path for an error message: the innermost named link or joint,
/// then the tags below it (`joint "imu_joint" > origin`).
fn describe(stack: &[Open], tag: &str) -> String {
    let named = stack
        .iter()
        .rposition(|o| (o.tag == "joint" || o.tag == "link") && o.name.is_some());
    let mut parts = Vec::new();
    let tail_start = match named {
        Some(k) => {
            let o = &stack[k];
            parts.push(format!("{} \"{}\"", o.tag, o.name.as_deref().unwrap_or("")));
            k + 1
        }
        None => stack.len().saturating_sub(1).min(1),
    };
    for o in &stack[tail_start..] {
        parts.push(o.tag.clone());
    }
    parts.push(tag.to_string());
    parts.join(" > ")
}

/// Check the raw document: a top-level `<link>` must exist and no attribute may hold xacro.
pub(crate) fn prescan(file: &Path, text: &str) -> Result<(), UrdfError> {
    let mut stack: Vec<Open> = Vec::new();
    let mut top_level_links = 0usize;
    let mut saw_macro = false;
    let mut first_xacro: Option<UrdfError> = None;
    let mut rest = text;
    while let Some(lt) = rest.find('<') {
        rest = &rest[lt..];
        if let Some(after) = rest.strip_prefix("<!--") {
            rest = after.find("-->").map_or("", |e| &after[e + 3..]);
            continue;
        }
        if rest.starts_with("<?") || rest.starts_with("<!") {
            rest = rest.find('>').map_or("", |e| &rest[e + 1..]);
            continue;
        }
        let Some(gt) = rest.find('>') else { break };
        let body = &rest[1..gt];
        rest = &rest[gt + 1..];
        if let Some(closing) = body.strip_prefix('/') {
            let tag = closing.trim();
            if let Some(k) = stack.iter().rposition(|o| o.tag == tag) {
                stack.truncate(k);
            }
            continue;
        }
        let self_closing = body.ends_with('/');
        let body = body.trim_end_matches('/');
        let tag_end = body
            .find(|c: char| c.is_ascii_whitespace())
            .unwrap_or(body.len());
        let tag = &body[..tag_end];
        let attrs = attributes(&body[tag_end..]);
        if tag == "xacro:macro" {
            saw_macro = true;
        }
        if tag == "link" && stack.len() == 1 && stack[0].tag == "robot" {
            top_level_links += 1;
        }
        if first_xacro.is_none() {
            for (name, value) in &attrs {
                if value.contains("$(") || value.contains("${") {
                    first_xacro = Some(UrdfError::Xacro {
                        file: file.to_path_buf(),
                        element: describe(&stack, tag),
                        attribute: name.clone(),
                        value: value.clone(),
                    });
                    break;
                }
            }
        }
        if !self_closing {
            let name = attrs
                .iter()
                .find(|(k, _)| k == "name")
                .map(|(_, v)| v.clone());
            stack.push(Open {
                tag: tag.to_string(),
                name,
            });
        }
    }
    if top_level_links == 0 {
        let hint = if saw_macro {
            " (the file is a xacro macro definition, not a robot)".to_string()
        } else {
            String::new()
        };
        return Err(UrdfError::NoLinks {
            file: file.to_path_buf(),
            hint,
        });
    }
    match first_xacro {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// The document without its `<visual>` elements.
///
/// Why: kestrel never draws, and third-party files carry malformed visuals (two `<origin>`
/// or two `<material>` in one visual) that make urdf-rs refuse the whole robot.
pub(crate) fn strip_visuals(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains("<visual") {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find("<visual") {
        let after = &rest[i + "<visual".len()..];
        let is_tag = after
            .chars()
            .next()
            .is_some_and(|c| c == '>' || c == '/' || c.is_ascii_whitespace());
        if !is_tag {
            out.push_str(&rest[..i + "<visual".len()]);
            rest = after;
            continue;
        }
        out.push_str(&rest[..i]);
        let Some(gt) = after.find('>') else {
            rest = "";
            break;
        };
        if after[..gt].ends_with('/') {
            rest = &after[gt + 1..];
            continue;
        }
        rest = match after.find("</visual>") {
            Some(end) => &after[end + "</visual>".len()..],
            None => "",
        };
    }
    out.push_str(rest);
    std::borrow::Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_joint_and_attribute() {
        let text = r#"<robot name="r"><link name="a"/><joint name="imu_joint" type="fixed">
            <origin rpy="$(optenv X 0 0 0)" xyz="0 0 0"/></joint></robot>"#;
        let e = prescan(Path::new("x.urdf"), text).unwrap_err().to_string();
        assert!(e.contains("joint \"imu_joint\" > origin"), "{e}");
        assert!(e.contains("`rpy`"), "{e}");
    }

    #[test]
    fn macro_has_no_links() {
        let text = r#"<robot xmlns:xacro="x"><xacro:macro name="m" params="p">
            <link name="${p}foot"/></xacro:macro></robot>"#;
        let e = prescan(Path::new("m.urdf"), text).unwrap_err().to_string();
        assert!(e.contains("no <link>"), "{e}");
        assert!(e.contains("macro"), "{e}");
    }
}
