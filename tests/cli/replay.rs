//! `kestrel replay` writes a self-contained page that really draws the robot: the helicopter
//! of a hover run, the quadruped of a gait run. A gait run's plot is checked here too.
//!
//! The rendering check needs Debian's chromium (installed by .ci/run). Where it is missing
//! the test says so and passes, unless KESTREL_REQUIRE_CHROMIUM=1 (set by CI) makes it fail.

use crate::common::{kestrel, short_gait_run, stderr};

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Chromium on the `PATH` (Debian names it `chromium`, others `chromium-browser`).
fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser"].map(|name| dir.join(name)))
        .find(|p| p.is_file())
}

/// Shares of the shot's pixels in the replay's warm body colour (orange: red well above
/// blue) and in its cool leg colours (blue or green well above red). Neither the grey grid,
/// the grey-blue path nor the background is either.
fn colour_fractions(png_path: &Path) -> (f64, f64) {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(png_path).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let (w, h) = (info.width as usize, info.height as usize);
    let (mut warm, mut cool) = (0, 0);
    for px in buf.chunks(channels).take(w * h) {
        let (r, g, b) = (i32::from(px[0]), i32::from(px[1]), i32::from(px[2]));
        if r - b > 60 {
            warm += 1;
        } else if g.max(b) - r > 60 {
            cool += 1;
        }
    }
    let n = (w * h) as f64;
    (f64::from(warm) / n, f64::from(cool) / n)
}

/// Writes the replay page of run `dir` and checks it is self-contained.
fn replay(dir: &Path) -> PathBuf {
    let page = dir.join("replay.html");
    let o = kestrel(&[
        "replay",
        dir.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(&page).unwrap();
    // Offline: nothing is fetched.
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    assert!(html.contains("\"frames\":[{"), "the scene is embedded");
    page
}

/// A headless Chromium screenshot of `page`, or `None` where chromium is not installed
/// (and not required).
fn screenshot(page: &Path, dir: &Path) -> Option<PathBuf> {
    let Some(chromium) = chromium() else {
        assert!(
            std::env::var("KESTREL_REQUIRE_CHROMIUM").as_deref() != Ok("1"),
            "chromium is required (KESTREL_REQUIRE_CHROMIUM=1) but not installed"
        );
        // Straight to the process's stderr, past the harness's capture: a skip is seen.
        let test = std::thread::current().name().unwrap_or("a test").to_owned();
        let _ = writeln!(
            std::io::stderr(),
            "skipped: {test}: the rendering check (needs chromium on the PATH; .ci/run installs it)"
        );
        return None;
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
    Some(shot)
}

#[test]
fn replay_page_is_self_contained_and_renders_the_helicopter() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("replay-hover");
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
    assert!(o.status.success(), "{}", stderr(&o));
    let page = replay(&dir);

    // Not a run directory (the one holding it): exit 2.
    let o = kestrel(&["replay", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));

    if let Some(shot) = screenshot(&page, &dir) {
        let (body, _) = colour_fractions(&shot);
        eprintln!(
            "replay screenshot: helicopter covers {:.1}% of the page",
            100.0 * body
        );
        assert!(body > 0.01, "the helicopter is not drawn: {body}");
    }
}

/// A gait run cut as short as the command allows (one iteration of two policies, a 1 s
/// evaluation episode, no robustness sweep) still writes its plot, and replays.
#[test]
fn gait_run_plots_its_episode_and_replays_the_quadruped() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("replay-gait");
    let o = short_gait_run(&dir, 1.0, &[]);
    assert!(o.status.success(), "{}", stderr(&o));

    let svg = std::fs::read_to_string(dir.join("gait.svg")).unwrap();
    for text in [
        "kestrel gait: held-out episode of the tuned gait",
        "torso path, top view",
        "torso speed along the walking direction",
        "foot loci in the body frame",
        "mean speed (distance / time)",
        "front_left",
        "front_right",
        "rear_left",
        "rear_right",
        "bearing load",
        "forward (m)",
        "up (m)",
        "time (s)",
    ] {
        assert!(svg.contains(text), "gait.svg lacks {text:?}");
    }

    let page = replay(&dir);
    let html = std::fs::read_to_string(&page).unwrap();
    // The torso and three bodies per leg; the reset and 100 control steps of 10 ms.
    assert_eq!(html.matches("\"color\":").count(), 13);
    assert_eq!(html.matches("\"caption\":").count(), 101);
    assert!(html.contains("feet bearing load"));

    if let Some(shot) = screenshot(&page, &dir) {
        let (torso, legs) = colour_fractions(&shot);
        eprintln!(
            "replay screenshot: torso covers {:.1}% of the page, legs {:.1}%",
            100.0 * torso,
            100.0 * legs
        );
        assert!(torso > 0.01, "the torso is not drawn: {torso}");
        assert!(legs > 0.005, "the legs are not drawn: {legs}");
    }
}
