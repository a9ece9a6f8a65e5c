//! A bounded fuzz run of the scene parser on stable Rust: every bundled scene, mutated the ways
//! an attacker or a careless edit would (numbers swapped for extreme values, lines dropped,
//! doubled, swapped or cut, stray syntax), parsed with its assets. Each mutant must give a
//! scene or one line of error naming the file: never a panic, never a multi-line message, and
//! never a scene holding a number past the limits. The cases are deterministic (a fixed seed);
//! `AIRLIGHT_FUZZ_CASES` sets how many (default 20 000, a few seconds), and the count run is
//! printed. The hostile findings of issue 12 are regression cases in `hostile.rs`.

use airlight_core::scene::{parse, Scene};
use std::path::{Path, PathBuf};

/// xorshift64*: small, deterministic, good enough to pick mutations.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const EXTREMES: &[&str] = &[
    "0",
    "-1",
    "0.0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "1e12",
    "1.0000001e12",
    "123456789012345678901234567890",
    "\"x\"",
    "[]",
    "[1.0]",
    "{}",
    "true",
];
const STRAY: &[&str] = &["[", "]", "\"", "=", "\n", "{", "}", ",", "[[objects]]\n", "\u{0}", "\u{7f}", "é"];

/// Byte ranges of the numbers in `text` (a digit run with its sign, point and exponent).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')) {
            let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut j = i;
            while j < b.len() && (b[j].is_ascii_digit() || matches!(b[j], b'.' | b'e' | b'E' | b'-' | b'+' | b'_')) {
                j += 1;
            }
            out.push((start, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn mutate(text: &str, rng: &mut Rng) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() {
        return format!("{text}{}", STRAY[rng.below(STRAY.len())]);
    }
    match rng.below(6) {
        0 => {
            let nums = numbers(text);
            if nums.is_empty() {
                return text.to_string();
            }
            let (a, b) = nums[rng.below(nums.len())];
            format!("{}{}{}", &text[..a], EXTREMES[rng.below(EXTREMES.len())], &text[b..])
        }
        1 => {
            let k = rng.below(lines.len());
            lines.iter().enumerate().filter(|(i, _)| *i != k).map(|(_, l)| *l).collect::<Vec<_>>().join("\n")
        }
        2 => {
            let k = rng.below(lines.len());
            let mut v = lines.clone();
            v.insert(k, lines[k]);
            v.join("\n")
        }
        3 => {
            let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
            let mut v = lines.clone();
            v.swap(a, b);
            v.join("\n")
        }
        4 => {
            let mut cut = rng.below(text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
        _ => {
            let mut at = rng.below(text.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            format!("{}{}{}", &text[..at], STRAY[rng.below(STRAY.len())], &text[at..])
        }
    }
}

/// What a parsed scene must satisfy whatever its text was.
fn check_scene(s: &Scene) -> Result<(), String> {
    let max = airlight_core::limits::MAX_MAGNITUDE;
    let c = &s.camera;
    if c.width == 0 || c.height == 0 {
        return Err(format!("image size {}x{}", c.width, c.height));
    }
    if !(c.position.is_finite() && c.position.abs().max_element() <= max) {
        return Err(format!("camera position {:?}", c.position));
    }
    let sigma = s.medium.sigma_t;
    if !(sigma.is_finite() && sigma.min_element() >= 0.0 && sigma.max_element() <= max) {
        return Err(format!("sigma_t {sigma:?}"));
    }
    if s.primitives().len() > airlight_core::limits::MAX_TRIANGLES + s.objects.len() {
        return Err("too many primitives".into());
    }
    Ok(())
}

#[test]
fn mutated_scenes_give_a_scene_or_one_line_of_error() {
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut corpus: Vec<(PathBuf, String)> = std::fs::read_dir(&scenes)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        // lamp-mesh is lamp's text with a 211 k-triangle shade: loading it thousands of times
        // would take minutes and mutate nothing lamp's text does not.
        .filter(|p| !p.to_string_lossy().ends_with("-mesh.toml"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect();
    corpus.sort();
    assert!(corpus.len() >= 5, "the bundled scenes");
    let cases: usize = std::env::var("AIRLIGHT_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(20_000);
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut accepted, mut refused) = (0usize, 0usize);
    let mut failures = Vec::new();
    for case in 0..cases {
        let (path, text) = &corpus[case % corpus.len()];
        // One to three mutations on top of each other.
        let mut mutant = text.clone();
        for _ in 0..1 + rng.below(3) {
            mutant = mutate(&mutant, &mut rng);
        }
        match std::panic::catch_unwind(|| parse(path, &mutant)) {
            Err(_) => failures.push(format!("case {case} ({}): the parser panicked on\n{mutant}", path.display())),
            Ok(Ok(scene)) => {
                accepted += 1;
                if let Err(e) = check_scene(&scene) {
                    failures.push(format!("case {case} ({}): accepted a scene with {e}:\n{mutant}", path.display()));
                }
            }
            Ok(Err(e)) => {
                refused += 1;
                let line = e.to_string();
                if line.contains('\n') || !line.contains(&*path.to_string_lossy()) && !line.contains("scenes/") {
                    failures.push(format!("case {case}: the error is not one line naming the file: {line:?}"));
                }
            }
        }
        if failures.len() > 5 {
            break;
        }
    }
    eprintln!("fuzzed {cases} mutated scenes: {accepted} accepted, {refused} refused with one-line errors");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    assert!(accepted > 0 && refused > 0, "the mutations should both keep and break scenes");
}
