//! Mutated URDF files (truncations, swapped numbers, deleted elements) never panic the
//! loader, leg discovery or the simulation: the project's own file in the real-world idioms
//! always, the real-world corpus where the test data is there.

use kestrel_config::Validate;
use kestrel_sim::Env;
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
use kestrel_sim::urdf::{self, LoadOptions};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const FILES: [&str; 8] = [
    "aibo_ers7_dkotfis.urdf",
    "crazyflie_cf2x.urdf",
    "husky_xacro_leftover.urdf",
    "pr2_gripper_mimic.urdf",
    "spot_feet_macro_xacro_only.urdf",
    "stanford_pupper_v2b_floating.urdf",
    "unitree_a1.urdf",
    "unitree_go2.urdf",
];

static LAST_PANIC: std::sync::Mutex<String> = std::sync::Mutex::new(String::new());

fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let bytes = text.as_bytes();
    let at = |rng: &mut ChaCha8Rng| {
        let mut i = rng.random_range(0..bytes.len());
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    match rng.random_range(0..5u32) {
        // Truncate.
        0 => text[..at(rng)].to_string(),
        // Replace a number by another value.
        1 => {
            let values = ["-1", "0", "nan", "inf", "1e30", "-0.0", "x", ""];
            let v = values[rng.random_range(0..values.len())];
            let mut out = String::with_capacity(text.len());
            let mut replaced = false;
            let start = at(rng);
            out.push_str(&text[..start]);
            let rest = &text[start..];
            if let Some(i) = rest.find(|c: char| c.is_ascii_digit()) {
                let end = rest[i..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                    .map_or(rest.len(), |e| i + e);
                out.push_str(&rest[..i]);
                out.push_str(v);
                out.push_str(&rest[end..]);
                replaced = true;
            }
            if !replaced {
                out.push_str(rest);
            }
            out
        }
        // Delete an element (from one '<' to the next '>').
        2 => {
            let s = at(rng);
            match (text[s..].find('<'), text[s..].find('>')) {
                (Some(a), Some(b)) if b > a => format!("{}{}", &text[..s + a], &text[s + b + 1..]),
                _ => text.to_string(),
            }
        }
        // Swap two numbers' positions by swapping two random slices.
        3 => {
            let (a, b) = (at(rng), at(rng));
            let (a, b) = (a.min(b), a.max(b));
            let mut m = (a + b) / 2;
            while !text.is_char_boundary(m) {
                m -= 1;
            }
            format!("{}{}{}{}", &text[..a], &text[m..b], &text[a..m], &text[b..])
        }
        // Rename a link reference.
        _ => text.replacen("link=\"", "link=\"x", 1 + rng.random_range(0..3usize)),
    }
}

/// Loads 250 mutations of each file in `paths` (plain and repaired) and, where one still
/// has four legs, builds its simulation and steps it: none may panic. Returns how many
/// mutations were refused and how many loaded.
fn assert_mutations_never_panic(paths: &[String]) -> [usize; 2] {
    // The panic hook is process-wide: the tests that replace it take turns.
    static HOOK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _turn = HOOK.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut outcomes = [0usize; 2];
    // Silence urdf-rs panics caught by the loader's catch_unwind.
    std::panic::set_hook(Box::new(|info| {
        *LAST_PANIC.lock().unwrap() =
            format!("{info}\n{}", std::backtrace::Backtrace::force_capture());
    }));
    for path in paths {
        let f = std::path::Path::new(path)
            .file_name()
            .unwrap()
            .to_string_lossy();
        let text = std::fs::read_to_string(path).unwrap();
        for _ in 0..250 {
            let m = mutate(&text, &mut rng);
            for repair in [false, true] {
                let options = LoadOptions {
                    repair,
                    recompute_inertia: repair,
                    ..Default::default()
                };
                match std::panic::catch_unwind(|| loads_and_steps(path, &m, &options)) {
                    Ok(loaded) => outcomes[loaded as usize] += 1,
                    Err(_) => {
                        let _ = std::panic::take_hook();
                        let why = LAST_PANIC.lock().unwrap().clone();
                        let kept = keep_mutation(&m);
                        panic!("panic on a mutation of {f} ({kept}): {why}")
                    }
                }
            }
        }
    }
    let _ = std::panic::take_hook();
    outcomes
}

/// Whether `text` loads; a four-legged result is also simulated for a few steps.
fn loads_and_steps(path: &str, text: &str, options: &LoadOptions) -> bool {
    let Ok(model) = urdf::load_str(path, text, options) else {
        return false;
    };
    let report = urdf::RobotReport::from_model(&model);
    if report.legs.len() == 4 {
        // The simulation must cope too: build it and take a few steps.
        let mut config = QuadrupedConfig::default();
        config.servo.effort_nm = Some(1.0);
        config.servo.velocity_rad_s = Some(6.0);
        let config = config.validated().expect("the servo overrides are valid");
        if let Ok(robot) = QuadrupedRobot::from_model(model, &config)
            && let Ok(mut env) = QuadrupedEnv::new(robot, config)
        {
            env.reset(1);
            for _ in 0..5 {
                env.step(&[0.1; 12]);
            }
        }
    }
    true
}

/// Saves a mutation that panicked, for a rerun by hand; says where (or the text itself).
fn keep_mutation(text: &str) -> String {
    let kept = tempfile::Builder::new()
        .prefix("kestrel-mutation-")
        .suffix(".urdf")
        .tempfile()
        .and_then(|mut file| {
            std::io::Write::write_all(&mut file, text.as_bytes())?;
            file.keep().map_err(|e| e.error)
        });
    match kept {
        Ok((_, path)) => format!("saved as {}", path.display()),
        Err(e) => format!("not saved ({e}):\n{text}\n"),
    }
}

#[test]
fn mutated_corpus_never_panics() {
    let relative = FILES.map(|f| format!("urdf-corpus/{f}"));
    let Some(corpus) = kestrel_test_data::files(&relative.each_ref().map(String::as_str)) else {
        return;
    };
    let corpus: Vec<String> = corpus.iter().map(|p| p.display().to_string()).collect();
    let outcomes = assert_mutations_never_panic(&corpus);
    assert!(outcomes[0] > 0 && outcomes[1] > 0, "{outcomes:?}");
}

#[test]
fn mutated_industrial_quadruped_never_panics() {
    // The project's own description in the real-world idioms (KDL root, rotors, huge limits).
    let industrial = format!(
        "{}/../../assets/industrial_quadruped.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let outcomes = assert_mutations_never_panic(&[industrial]);
    assert!(outcomes[0] > 0 && outcomes[1] > 0, "{outcomes:?}");
}
