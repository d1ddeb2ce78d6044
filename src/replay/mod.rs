//! `kestrel replay`: a self-contained HTML page that replays a run's evaluation episode in 3D.
//!
//! A run is a pure function of its config and parameters, so the replay re-simulates the
//! held-out episode whose numbers are in `trajectory.csv` rather than storing poses in the run.

use kestrel_tasks::scene::Scene;

/// The viewer page; the scene's JSON replaces the marker.
const VIEWER: &str = include_str!("viewer.html");
const MARKER: &str = "/*SCENE_JSON*/";

/// The complete HTML page for `scene`: no network, no external files.
pub fn render_html(scene: &Scene) -> Result<String, serde_json::Error> {
    // `</` would end the script element early; `<\/` is the same JSON string.
    let json = serde_json::to_string(scene)?.replace("</", "<\\/");
    Ok(VIEWER.replacen(MARKER, &json, 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn page_embeds_the_scene_and_fetches_nothing() {
        let scene = Scene {
            title: "t </script> x".into(),
            ground_z: 0.0,
            ground_half_width: 3.0,
            grid_m: 1.0,
            bodies: vec![],
            frames: vec![],
        };
        let html = render_html(&scene).unwrap();
        assert!(!html.contains(MARKER));
        assert!(html.contains("t <\\/script> x"));
        assert!(!html.contains("src=\"http") && !html.contains("import "));
    }
}
