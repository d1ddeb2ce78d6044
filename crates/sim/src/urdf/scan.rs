//! A tolerant pre-scan of the raw XML, run before the URDF parser, and the edits made to the
//! text before parsing.
//!
//! Why: urdf-rs reports an unevaluated xacro expression inside a number as an opaque
//! float-parse error, and silently returns zero links for a xacro macro file. This scan
//! finds both first, so the error can name the joint or link and the attribute. It also
//! notes the elements that are not URDF but say something about the mechanism, which the
//! parser would skip without a word (or, for tool-specific `prefix:` elements, trip over).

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

/// Whether a tag is a tool-specific extension (`drake:joint`, `mujoco:...`): namespaced, and
/// not xacro (whose leftovers are refused or parsed as before).
fn is_extension_tag(tag: &str) -> bool {
    tag.split_once(':')
        .is_some_and(|(prefix, name)| !prefix.is_empty() && !name.is_empty() && prefix != "xacro")
}

/// Extension elements and closed-loop elements found by [`prescan`], for its warnings.
#[derive(Default)]
struct Extensions {
    /// Outermost tool-specific elements, by tag, with their counts, in order of appearance.
    namespaced: Vec<(String, usize)>,
    /// The names of top-level `<loop_joint>` elements.
    loop_joints: Vec<String>,
}

impl Extensions {
    /// Note an element opening with `stack` above it.
    fn see(&mut self, stack: &[Open], tag: &str, name: Option<&str>) {
        if stack.iter().any(|o| is_extension_tag(&o.tag)) {
            return;
        }
        if is_extension_tag(tag) {
            match self.namespaced.iter_mut().find(|(t, _)| t == tag) {
                Some((_, n)) => *n += 1,
                None => self.namespaced.push((tag.to_string(), 1)),
            }
        } else if tag == "loop_joint" && stack.len() == 1 {
            self.loop_joints.push(name.unwrap_or("").to_string());
        }
    }

    fn warnings(self) -> Vec<String> {
        let mut out: Vec<String> = self
            .namespaced
            .into_iter()
            .map(|(tag, n)| {
                format!(
                    "<{tag}> ({n} element{}): a tool-specific extension, not URDF; skipped",
                    if n == 1 { "" } else { "s" }
                )
            })
            .collect();
        out.extend(self.loop_joints.into_iter().map(|name| {
            format!(
                "loop_joint \"{name}\": closed kinematic loops are not URDF and are not simulated; the loop is left open"
            )
        }));
        out
    }
}

/// The error for the first attribute of element `tag` that holds an unevaluated xacro
/// expression, if one does.
fn xacro_attribute(
    file: &Path,
    stack: &[Open],
    tag: &str,
    attrs: &[(String, String)],
) -> Option<UrdfError> {
    let (name, value) = attrs
        .iter()
        .find(|(_, value)| value.contains("$(") || value.contains("${"))?;
    Some(UrdfError::Xacro {
        file: file.to_path_buf(),
        element: describe(stack, tag),
        attribute: name.clone(),
        value: value.clone(),
    })
}

/// Check the raw document: a top-level `<link>` must exist and no attribute may hold xacro.
/// Returns warnings about the non-URDF elements that will be skipped.
pub(crate) fn prescan(file: &Path, text: &str) -> Result<Vec<String>, UrdfError> {
    let mut stack: Vec<Open> = Vec::new();
    let mut top_level_links = 0usize;
    let mut saw_macro = false;
    let mut first_xacro: Option<UrdfError> = None;
    let mut extensions = Extensions::default();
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
            first_xacro = xacro_attribute(file, &stack, tag, &attrs);
        }
        let name = attrs
            .iter()
            .find(|(k, _)| k == "name")
            .map(|(_, v)| v.clone());
        extensions.see(&stack, tag, name.as_deref());
        if !self_closing {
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
        None => Ok(extensions.warnings()),
    }
}

/// The document without its tool-specific extension elements (see [`is_extension_tag`]).
///
/// Why: urdf-rs refuses a document whose prefix is not declared, and reads a declared
/// `<drake:joint>` as a URDF `<joint>`.
pub(crate) fn strip_extensions(text: &str) -> std::borrow::Cow<'_, str> {
    let mut out = String::new();
    let mut rest = text;
    let mut stripped = false;
    while let Some(lt) = rest.find('<') {
        let at = &rest[lt..];
        if let Some(after) = at.strip_prefix("<!--") {
            let end = after.find("-->").map_or(at.len(), |e| 4 + e + 3);
            out.push_str(&rest[..lt + end]);
            rest = &at[end..];
            continue;
        }
        let tag = tag_name(&at[1..]);
        if !is_extension_tag(tag) {
            out.push_str(&rest[..lt + 1]);
            rest = &at[1..];
            continue;
        }
        out.push_str(&rest[..lt]);
        rest = skip_element(at, tag);
        stripped = true;
    }
    if !stripped {
        return std::borrow::Cow::Borrowed(text);
    }
    out.push_str(rest);
    std::borrow::Cow::Owned(out)
}

/// The tag name at the start of `s` (just after a `<`).
fn tag_name(s: &str) -> &str {
    let end = s
        .find(|c: char| c.is_ascii_whitespace() || c == '>' || c == '/')
        .unwrap_or(s.len());
    &s[..end]
}

/// The text after the element `tag` that `at` starts with (all of it if it is not closed).
fn skip_element<'t>(at: &'t str, tag: &str) -> &'t str {
    let Some(gt) = at.find('>') else { return "" };
    if at[..gt].ends_with('/') {
        return &at[gt + 1..];
    }
    let mut depth = 1;
    let mut rest = &at[gt + 1..];
    while let Some(lt) = rest.find('<') {
        let here = &rest[lt..];
        let Some(gt) = here.find('>') else { return "" };
        let (closing, name) = match here[1..].strip_prefix('/') {
            Some(c) => (true, tag_name(c)),
            None => (false, tag_name(&here[1..])),
        };
        if name == tag {
            if closing {
                depth -= 1;
            } else if !here[..gt].ends_with('/') {
                depth += 1;
            }
        }
        rest = &here[gt + 1..];
        if depth == 0 {
            return rest;
        }
    }
    ""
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
    fn extension_elements_are_stripped_and_noted() {
        let text = r#"<robot name="r" xmlns:drake="d"><link name="a"/>
            <!-- <drake:joint> in a comment stays -->
            <drake:joint name="x" type="planar"><drake:joint name="nested"/><parent link="a"/></drake:joint>
            <drake:ball_constraint/><loop_joint name="l"><link1 link="a"/></loop_joint>
            <joint name="j" type="fixed"><drake:rotor_inertia value="1"/></joint></robot>"#;
        let stripped = strip_extensions(text);
        assert!(!stripped.contains("<drake:joint name"), "{stripped}");
        assert!(!stripped.contains("drake:ball"), "{stripped}");
        assert!(!stripped.contains("rotor_inertia"), "{stripped}");
        assert!(stripped.contains("<!-- <drake:joint> in a comment stays -->"));
        assert!(
            stripped.contains(r#"<joint name="j" type="fixed"></joint>"#),
            "{stripped}"
        );
        assert!(
            stripped.contains("<loop_joint"),
            "urdf-rs skips it: {stripped}"
        );
        let notes = prescan(Path::new("x.urdf"), text).unwrap().join("\n");
        assert!(notes.contains("<drake:joint> (1 element)"), "{notes}");
        assert!(notes.contains("<drake:rotor_inertia>"), "{notes}");
        assert!(notes.contains("loop_joint \"l\""), "{notes}");
        assert!(!notes.contains("nested"), "{notes}");
    }

    #[test]
    fn a_plain_document_is_left_alone() {
        let text = r#"<robot name="r" xmlns:xacro="x"><xacro:property name="p" value="1"/>
            <link name="a"/><gazebo reference="a"/></robot>"#;
        assert!(matches!(
            strip_extensions(text),
            std::borrow::Cow::Borrowed(_)
        ));
        assert!(prescan(Path::new("x.urdf"), text).unwrap().is_empty());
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
