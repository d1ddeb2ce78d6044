//! `kestrel replay` writes a self-contained page that really draws the helicopter.
//!
//! The rendering check needs Debian's chromium (installed by .ci/run). Where it is missing
//! the test says so and passes, unless KESTREL_REQUIRE_CHROMIUM=1 (set by CI) makes it fail.

use std::path::{Path, PathBuf};
use std::process::Command;

fn kestrel(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_kestrel"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the kestrel binary runs")
}

fn chromium() -> Option<PathBuf> {
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists())
}

/// Share of pixels of the shot in the body's colour (orange: red well above blue), which
/// neither the grey grid nor the background has.
fn body_fraction(png_path: &Path) -> f64 {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(png_path).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let (w, h) = (info.width as usize, info.height as usize);
    let orange = buf
        .chunks(channels)
        .take(w * h)
        .filter(|px| i32::from(px[0]) - i32::from(px[2]) > 60)
        .count();
    orange as f64 / (w * h) as f64
}

#[test]
fn replay_page_is_self_contained_and_renders_the_helicopter() {
    let dir = std::env::temp_dir().join(format!("kestrel-test-{}-replay", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = kestrel(&[
        "hover",
        "--config",
        "configs/hover.toml",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "search.iterations=2",
        "--set",
        "search.episodes=2",
        "--set",
        "eval.episodes=2",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = dir.join("replay.html");
    let o = kestrel(&[
        "replay",
        dir.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(&page).unwrap();
    // Offline: nothing is fetched.
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    assert!(html.contains("\"frames\":[{"), "the scene is embedded");

    // Not a run directory: exit 2.
    let o = kestrel(&["replay", std::env::temp_dir().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));

    let Some(chromium) = chromium() else {
        assert!(
            std::env::var("KESTREL_REQUIRE_CHROMIUM").as_deref() != Ok("1"),
            "chromium is required (KESTREL_REQUIRE_CHROMIUM=1) but not installed"
        );
        eprintln!("chromium not installed: rendering check skipped");
        return;
    };
    let shot = dir.join("shot.png");
    let profile = dir.join("chromium-profile");
    let o = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--window-size=1000,650",
            "--virtual-time-budget=2000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    assert!(
        shot.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let body = body_fraction(&shot);
    eprintln!(
        "replay screenshot: helicopter covers {:.1}% of the page",
        100.0 * body
    );
    assert!(body > 0.01, "the helicopter is not drawn: {body}");
    std::fs::remove_dir_all(dir).unwrap();
}
