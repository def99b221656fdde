//! A bounded, seeded fuzz of the demo reader (issue 13): a small recorded demo, as files
//! (the folder form) and as a zip, damaged in many seeded ways, must always be read to a
//! demo or to located defects: never a panic, never an allocation the input's size does not
//! justify. Every case is reproducible from its seed; seeds that ever found a fault are
//! kept in `KEPT_SEEDS` and run first. `PDDL_ART_FUZZ_CASES=N` runs more cases locally.

#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::expect_used)] // Tests fail by panicking.

use std::panic::{AssertUnwindSafe, catch_unwind};

use demo::files::Files;
use scene::SplitMix64;

/// Seeds that found a fault once (none so far: the first 2,000 cases of each form passed);
/// a seed that fails is added here when its fault is fixed.
const KEPT_SEEDS: &[u64] = &[];

/// Cases per form in CI: a few seconds in a debug build.
const CASES: u64 = 300;

fn cases() -> u64 {
    std::env::var("PDDL_ART_FUZZ_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(CASES)
}

/// A short recorded demo of check-oil as files, its frames grey PNGs of the camera's size
/// (the reader checks that they are PNGs of that size, not what they show).
fn base() -> Files {
    let task = grading::builtin_task("check-oil").expect("check-oil is built in");
    let mut file = record::record_without_images(&task, 0, &record::Style::human(), 0.5)
        .expect("check-oil records");
    let camera = &file.demo.meta.camera;
    let png = render::Image::filled(camera.width_px, camera.height_px, [90, 90, 90, 255])
        .to_png()
        .expect("a grey frame encodes");
    for frame in &mut file.demo.frames {
        frame.png = png.clone();
    }
    demo::write::to_files(&file.demo, &file.annotations).expect("the demo writes")
}

/// Values a hostile or broken writer puts where a number or name goes.
const ODD: &[&str] = &[
    "1e12",
    "-1",
    "1e308",
    "-0",
    "18446744073709551616",
    "9007199254740993",
    "NaN",
    "null",
    "\"\"",
    "[]",
    "{}",
    "\"\\u0000\"",
    "\"../../etc/passwd\"",
    "true",
    "0.000000000000000000001",
];

fn pick<'a, T>(rng: &mut SplitMix64, items: &'a [T]) -> &'a T {
    &items[(rng.next_u64() % items.len() as u64) as usize]
}

/// One seeded damage to one file's bytes.
fn damage(rng: &mut SplitMix64, bytes: &mut Vec<u8>) {
    if bytes.is_empty() {
        bytes.extend_from_slice(pick(rng, ODD).as_bytes());
        return;
    }
    let at = (rng.next_u64() % bytes.len() as u64) as usize;
    match rng.next_u64() % 7 {
        // Flip bits in a few bytes.
        0 => {
            for _ in 0..1 + rng.next_u64() % 8 {
                let i = (rng.next_u64() % bytes.len() as u64) as usize;
                bytes[i] ^= 1 << (rng.next_u64() % 8);
            }
        }
        // Cut the file short.
        1 => bytes.truncate(at),
        // Repeat a slice of it.
        2 => {
            let end = (at + 1 + (rng.next_u64() % 200) as usize).min(bytes.len());
            let slice = bytes[at..end].to_vec();
            bytes.splice(at..at, slice);
        }
        // Put an odd value where a number starts.
        3 => {
            if let Some(i) = bytes[at..].iter().position(u8::is_ascii_digit) {
                let start = at + i;
                let len = bytes[start..]
                    .iter()
                    .take_while(|b| b.is_ascii_digit() || **b == b'.' || **b == b'e')
                    .count();
                bytes.splice(start..start + len, pick(rng, ODD).bytes());
            }
        }
        // Invalid UTF-8 or a control character.
        4 => bytes.insert(at, *pick(rng, &[0xff, 0xc3, 0x00, 0x1b, 0x7f])),
        // Delete a slice.
        5 => {
            let end = (at + 1 + (rng.next_u64() % 64) as usize).min(bytes.len());
            bytes.drain(at..end);
        }
        // Empty it.
        _ => bytes.clear(),
    }
}

/// One seeded damage to the set of files: a file damaged, removed, renamed or added.
fn damage_files(rng: &mut SplitMix64, files: &mut Files) {
    let names: Vec<String> = files.keys().cloned().collect();
    if names.is_empty() {
        files.insert("demo.json".into(), pick(rng, ODD).as_bytes().to_vec());
        return;
    }
    // Most damage goes to the parsed files, not the many frames.
    let parsed: Vec<&String> = names.iter().filter(|n| !n.ends_with(".png")).collect();
    let name = if parsed.is_empty() || rng.next_u64().is_multiple_of(4) {
        pick(rng, &names)
    } else {
        *pick(rng, &parsed)
    };
    match rng.next_u64() % 10 {
        0 => {
            files.remove(name);
        }
        1 => {
            let bytes = files.remove(name).unwrap_or_default();
            let to = pick(rng, &["../demo.json", "frames/99999999999.png", "demo.json/", "x"]);
            files.insert((*to).to_owned(), bytes);
        }
        2 => {
            files.insert("frames/000000.png".into(), pick(rng, ODD).as_bytes().to_vec());
        }
        _ => {
            if let Some(bytes) = files.get_mut(name) {
                for _ in 0..1 + rng.next_u64() % 3 {
                    damage(rng, bytes);
                }
            }
        }
    }
}

/// Reads `files`: whether they were refused, or what went wrong if the reader panicked.
fn read(files: &Files) -> Result<bool, String> {
    match catch_unwind(AssertUnwindSafe(|| demo::read_demo(files))) {
        Ok(Ok(_)) => Ok(false),
        Ok(Err(e)) if e.to_string().trim().is_empty() => Err("a defect without words".into()),
        Ok(Err(_)) => Ok(true),
        Err(_) => Err("the reader panicked".into()),
    }
}

fn seeds() -> impl Iterator<Item = u64> {
    KEPT_SEEDS.iter().copied().chain(0..cases())
}

#[test]
fn damaged_demo_folders_are_read_or_refused_with_defects() {
    let base = base();
    if let Err(e) = demo::read_demo(&base) {
        panic!("the base demo is not valid: {e}");
    }
    let (mut faults, mut refused) = (Vec::new(), 0);
    for seed in seeds() {
        let mut rng = SplitMix64::new(seed);
        let mut files = base.clone();
        for _ in 0..1 + rng.next_u64() % 3 {
            damage_files(&mut rng, &mut files);
        }
        match read(&files) {
            Ok(was_refused) => refused += usize::from(was_refused),
            Err(why) => faults.push(format!("seed {seed}: {why}")),
        }
    }
    assert!(faults.is_empty(), "{}", faults.join("\n"));
    // The damage is real: most cases are refused, and some still read (a flipped bit in a
    // frame, a repeated trajectory line that keeps time order...).
    let all = seeds().count();
    assert!(refused > all / 2 && refused < all, "{refused} of {all} refused");
}

#[test]
fn damaged_demo_zips_are_read_or_refused_with_defects() {
    let base = base();
    let zip = demo::archive::zip(&base).expect("the demo zips");
    let (mut faults, mut unzipped_damaged) = (Vec::new(), 0);
    for seed in seeds() {
        let mut rng = SplitMix64::new(seed ^ 0x7a19);
        // Half the cases damage the archive's bytes (its checksums refuse most of that);
        // half zip damaged files, which the reader then meets through the archive.
        let bytes = if seed.is_multiple_of(2) {
            let mut bytes = zip.clone();
            for _ in 0..1 + rng.next_u64() % 4 {
                damage(&mut rng, &mut bytes);
            }
            bytes
        } else {
            let mut files = base.clone();
            damage_files(&mut rng, &mut files);
            match demo::archive::zip(&files) {
                Ok(bytes) => bytes,
                Err(_) => continue,
            }
        };
        let unzipped = catch_unwind(AssertUnwindSafe(|| demo::archive::unzip(&bytes)));
        match unzipped {
            Err(_) => faults.push(format!("seed {seed}: unzip panicked")),
            Ok(Err(e)) if e.to_string().trim().is_empty() => {
                faults.push(format!("seed {seed}: an archive error without words"))
            }
            Ok(Err(_)) => {}
            Ok(Ok(files)) => {
                unzipped_damaged += usize::from(files != base);
                let files = demo::files::strip_common_root(files);
                if let Err(why) = read(&files) {
                    faults.push(format!("seed {seed}: {why}"));
                }
            }
        }
    }
    assert!(faults.is_empty(), "{}", faults.join("\n"));
    // Damaged files reach the reader through the archive.
    assert!(unzipped_damaged > 0, "no damaged zip reached the reader");
}
