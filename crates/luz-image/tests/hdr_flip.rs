//! HDR-FLIP against NVIDIA's reference implementation.
//!
//! The expected values come from `flip-evaluator` 1.7 (`pip install
//! flip-evaluator`), `flip.evaluate(reference, test, "HDR")` with float32
//! linear sRGB arrays and default parameters (67.02 pixels per degree, ACES,
//! automatic exposures). The synthetic pairs and their numbers are produced
//! by `tests/data/make_hdr_flip_fixtures.py`.

use std::io::Write;
use std::path::{Path, PathBuf};

use luz_image::{
    compute_hdr_flip, compute_hdr_flip_with_exposures, mean_hdr_flip, read_exr_rgb32, HdrExposures,
    Rgb32Image, DEFAULT_PIXELS_PER_DEGREE,
};

/// How far our mean may be from NVIDIA's.
const MEAN_TOLERANCE: f32 = 5e-4;
/// How far our start and stop exposures may be from NVIDIA's.
const EXPOSURE_TOLERANCE: f32 = 1e-4;

/// One pair's HDR-FLIP according to `flip-evaluator` 1.7.
struct Nvidia {
    name: &'static str,
    mean: f32,
    start: f32,
    stop: f32,
    count: usize,
}

/// The synthetic pairs in `tests/data` (`NAME_reference.exr`,
/// `NAME_test.exr`, 24x16): a lamp with Monte Carlo-like noise; a mostly
/// black image (median luminance 0, so the stop exposure comes from the
/// `f32::EPSILON` floor) with fireflies; checkerboard tiles shifted by one
/// pixel with a hue change (start = stop, 2 exposures).
const SYNTHETIC: [Nvidia; 3] = [
    Nvidia {
        name: "lamp_noise",
        mean: 0.119_636_84,
        start: -3.889_579,
        stop: 2.818_446,
        count: 7,
    },
    Nvidia {
        name: "mostly_black",
        mean: 0.113_700_1,
        start: -6.425_179,
        stop: 24.083_298,
        count: 31,
    },
    Nvidia {
        name: "shifted_tiles",
        mean: 0.459_152_73,
        start: -0.721_334_8,
        stop: -0.721_334_8,
        count: 2,
    },
];

/// Mitsuba renders of the Cornell box at 1024 and 64 samples per pixel
/// against the 8192 spp reference (256x256), in the shared reference
/// folder beside the workspace. The means are NVIDIA's rounded to 4 places
/// (it gives 0.027816 and 0.074937).
const CORNELL: [Nvidia; 2] = [
    Nvidia {
        name: "cornell_box.mitsuba.1024spp.exr",
        mean: 0.0278,
        start: -2.777_393,
        stop: 5.189_78,
        count: 8,
    },
    Nvidia {
        name: "cornell_box.mitsuba.64spp.exr",
        mean: 0.0749,
        start: -2.777_393,
        stop: 5.189_78,
        count: 8,
    },
];
const CORNELL_REFERENCE: &str = "cornell_box.mitsuba.8192spp.exr";

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn synthetic_pair(name: &str) -> (Rgb32Image, Rgb32Image) {
    let read = |suffix: &str| read_exr_rgb32(data(&format!("{name}_{suffix}.exr"))).unwrap();
    (read("reference"), read("test"))
}

fn check_exposures(name: &str, exposures: &HdrExposures, expected: &Nvidia) {
    assert!(
        (exposures.start - expected.start).abs() < EXPOSURE_TOLERANCE
            && (exposures.stop - expected.stop).abs() < EXPOSURE_TOLERANCE
            && exposures.count == expected.count,
        "{name}: exposures {exposures:?}, but NVIDIA's are start {} stop {} count {}",
        expected.start,
        expected.stop,
        expected.count
    );
}

#[test]
fn synthetic_pairs_match_nvidia() {
    for expected in &SYNTHETIC {
        let (reference, test) = synthetic_pair(expected.name);
        let result =
            compute_hdr_flip_with_exposures(&reference, &test, DEFAULT_PIXELS_PER_DEGREE).unwrap();
        println!(
            "{}: mean {:.6} (NVIDIA {:.6}), {:?}",
            expected.name, result.flip.mean, expected.mean, result.exposures
        );
        assert!(
            (result.flip.mean - expected.mean).abs() < MEAN_TOLERANCE,
            "{}: mean HDR-FLIP {} but NVIDIA's is {}",
            expected.name,
            result.flip.mean,
            expected.mean
        );
        assert_eq!(result.flip.mean, result.flip.error_map.mean());
        check_exposures(expected.name, &result.exposures, expected);
        assert_eq!(mean_hdr_flip(&reference, &test).unwrap(), result.flip.mean);
    }
}

#[test]
fn exposure_range_matches_nvidia() {
    for expected in &SYNTHETIC {
        let (reference, _) = synthetic_pair(expected.name);
        let exposures = HdrExposures::from_reference(&reference);
        check_exposures(expected.name, &exposures, expected);
        let all: Vec<f32> = exposures.exposures().collect();
        assert_eq!(all.len(), expected.count);
        assert_eq!(all[0], exposures.start);
        assert!((all[all.len() - 1] - exposures.stop).abs() < 1e-5);
    }
}

#[test]
fn identical_images_give_zero() {
    for expected in &SYNTHETIC {
        let (reference, test) = synthetic_pair(expected.name);
        for image in [&reference, &test] {
            let result = compute_hdr_flip(image, image, DEFAULT_PIXELS_PER_DEGREE).unwrap();
            assert_eq!(result.mean, 0.0, "{}", expected.name);
            assert!(result.error_map.values.iter().all(|&value| value == 0.0));
        }
    }
}

/// The path of `name` in the shared reference folder (the workspace root's
/// sibling `shared/reference`), or `None` after a loud message on stderr if
/// it is missing. With the environment variable `CI` set to `true` a
/// missing file fails the test instead.
fn shared_reference(name: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/reference")
        .join(name);
    if path.is_file() {
        return Some(path);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!(
            "{} is missing, and CI is \"true\", so this test fails instead of skipping",
            path.display()
        );
    }
    // Written to the stderr handle itself rather than through eprintln!, so
    // that the test harness does not capture it.
    let _ = writeln!(
        std::io::stderr(),
        "\n********************************************************************\n\
         SKIPPED: {} is missing.\n\
         The HDR-FLIP Cornell box comparison with NVIDIA did not run\n\
         (set CI=true to make a missing file fail the test).\n\
         ********************************************************************",
        path.display()
    );
    None
}

#[test]
fn cornell_box_matches_nvidia() {
    let Some(reference_path) = shared_reference(CORNELL_REFERENCE) else {
        return;
    };
    let reference = read_exr_rgb32(reference_path).unwrap();
    for expected in &CORNELL {
        let Some(test_path) = shared_reference(expected.name) else {
            return;
        };
        let test = read_exr_rgb32(test_path).unwrap();
        let result =
            compute_hdr_flip_with_exposures(&reference, &test, DEFAULT_PIXELS_PER_DEGREE).unwrap();
        println!(
            "{}: mean {:.6} (NVIDIA {:.6}), {:?}",
            expected.name, result.flip.mean, expected.mean, result.exposures
        );
        assert!(
            (result.flip.mean - expected.mean).abs() < MEAN_TOLERANCE,
            "{}: mean HDR-FLIP {} but NVIDIA's is {}",
            expected.name,
            result.flip.mean,
            expected.mean
        );
        check_exposures(expected.name, &result.exposures, expected);
    }
}
