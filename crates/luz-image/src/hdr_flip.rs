//! HDR-FLIP, the high-dynamic-range extension of NVIDIA's FLIP metric.
//!
//! This is an independent implementation of the method of P. Andersson,
//! J. Nilsson, P. Shirley and T. Akenine-Möller, "Visualizing Errors in
//! Rendered High Dynamic Range Images", *Eurographics 2021 Short Papers*,
//! with the defaults of NVIDIA's reference implementation (`flip-evaluator`
//! 1.7). It compares two linear-light images (linear sRGB primaries,
//! non-negative, unbounded) by showing both at a range of exposures through
//! a tone mapper and taking, per pixel, the largest LDR-FLIP error seen
//! (see [`crate::compute_flip_linear`] for LDR-FLIP itself).
//!
//! * **Tone mapper.** Narkowicz's fit of the ACES filmic curve,
//!   `aces(y) = y (2.51 y + 0.03) / (y (2.43 y + 0.59) + 0.14)`, applied to
//!   `y = 0.6 x`: the fit bakes in an exposure of 1/0.6, which the 0.6
//!   cancels.
//! * **Exposure range**, from the reference image's luminance
//!   `Y = 0.2126 R + 0.7152 G + 0.0722 B`. With `x_max` the input the tone
//!   mapper takes to 0.85 (the larger root of `aces(0.6 x) = 0.85`, a
//!   quadratic; about 2.1189), the start exposure `log2(x_max / Y_max)`
//!   shows the brightest pixel at 0.85 and the stop exposure
//!   `log2(x_max / Y_median)` shows the median one there. `Y_median` is the
//!   element of rank `n / 2` (0-based) among the `n` luminances, as in the
//!   reference implementation, and is raised to at least `f32::EPSILON` as
//!   in `flip-evaluator` 1.7 (an image with more than half its pixels black
//!   would otherwise have an infinite stop exposure).
//! * **Exposures.** `count = max(2, ceil(stop - start))` exposures
//!   `c_i = start + i (stop - start) / (count - 1)`, evenly spaced from
//!   start to stop inclusive.
//! * **Error.** At each exposure both images are multiplied by `2^c_i`, tone
//!   mapped and clamped to `[0, 1]`, and compared with LDR-FLIP on those
//!   linear values; the error map is the per-pixel maximum over all
//!   exposures and the mean is its mean.
//!
//! Extensions where the reference implementation leaves inputs undefined:
//! NaN and negative components (including negative infinity) count as 0,
//! as in [`crate::compute_flip_linear`]; a positive infinity shows as white
//! at every exposure and is left out of the luminance statistics, as is any
//! other pixel whose luminance is not finite. `Y_max` is raised to at least
//! `f32::EPSILON` like `Y_median`: this changes nothing where the reference
//! implementation gives a result (it stops with an error when `Y_max` is
//! below that, since the start exposure would exceed the stop exposure) and
//! gives an all-black reference the range `start = stop =
//! log2(x_max / f32::EPSILON)` (about 24.08) with 2 exposures, the limit of a
//! uniformly dim reference as it goes to black: against a black reference,
//! any visible light in the test image is an error.
//!
//! Agreement with `flip-evaluator` 1.7 (`flip.evaluate(reference, test,
//! "HDR")`): on three synthetic 24x16 pairs and two 256x256 Cornell box
//! renders the exposure ranges agree to within 2e-6 (same counts), the
//! means to within 3e-7 and individual pixels to within 1.2e-5.
//! `tests/hdr_flip.rs` checks the means (to 5e-4) and the exposure ranges
//! (to 1e-4) against NVIDIA's recorded values.

use crate::buffer::Rgb32Image;
use crate::error::ImageError;
use crate::flip::{check_inputs, run_flip, FlipErrorMap, FlipResult, DEFAULT_PIXELS_PER_DEGREE};

/// Scale applied to the input of the ACES fit (cancels the fit's built-in
/// exposure).
const ACES_PRE_EXPOSURE: f64 = 0.6;
/// Narkowicz's ACES fit `y (a y + b) / (y (c y + d) + e)` as `[a, b, c, d, e]`.
const ACES_FIT: [f64; 5] = [2.51, 0.03, 2.43, 0.59, 0.14];
/// The tone-mapped value at which the exposure range places the brightest
/// (start) and the median (stop) reference luminance.
const EXPOSURE_TARGET: f64 = 0.85;
/// The smallest luminance the exposure range is computed from.
const LUMINANCE_FLOOR: f32 = f32::EPSILON;
/// Linear sRGB to luminance (the Y row of the sRGB to XYZ matrix, rounded as
/// in the reference implementation).
const LUMINANCE_WEIGHTS: [f32; 3] = [0.2126, 0.7152, 0.0722];

/// The exposures, in stops, at which HDR-FLIP compares the images.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HdrExposures {
    /// The first (darkest) exposure: the brightest reference pixel shows at
    /// 0.85.
    pub start: f32,
    /// The last (brightest) exposure: the median reference pixel shows at
    /// 0.85. Never below `start`.
    pub stop: f32,
    /// How many exposures, evenly spaced from `start` to `stop` inclusive
    /// (at least 2).
    pub count: usize,
}

impl HdrExposures {
    /// The default exposure range for `reference`, as described in the
    /// module documentation (the range [`compute_hdr_flip`] uses). Never
    /// panics and never gives NaN or infinities, whatever the pixels hold.
    pub fn from_reference(reference: &Rgb32Image) -> Self {
        let luminances: Vec<f32> = reference
            .pixels
            .iter()
            .map(|&pixel| luminance(sanitise(pixel)))
            .collect();
        Self::from_luminances(luminances)
    }

    fn from_luminances(mut luminances: Vec<f32>) -> Self {
        luminances.retain(|value| value.is_finite());
        let maximum = luminances.iter().copied().fold(0.0, f32::max);
        let median = if luminances.is_empty() {
            0.0
        } else {
            let middle = luminances.len() / 2;
            *luminances.select_nth_unstable_by(middle, f32::total_cmp).1
        };
        let x_max = aces_input_for(EXPOSURE_TARGET);
        let exposure_for =
            |luminance: f32| (x_max / f64::from(luminance.max(LUMINANCE_FLOOR))).log2() as f32;
        let start = exposure_for(maximum);
        // median <= maximum, so stop >= start; max() guards rounding.
        let stop = exposure_for(median).max(start);
        // stop - start lies in [0, log2(f32::MAX / f32::EPSILON)], about 151.
        let count = ((stop - start).ceil() as usize).max(2);
        Self { start, stop, count }
    }

    /// Exposure `index` (0 for `start`, `count - 1` for `stop`). With fewer
    /// than 2 exposures, every index gives `start`.
    pub fn exposure(&self, index: usize) -> f32 {
        if self.count < 2 {
            return self.start;
        }
        let step = (self.stop - self.start) / (self.count - 1) as f32;
        self.start + index as f32 * step
    }

    /// All `count` exposures, from `start` to `stop`.
    pub fn exposures(&self) -> impl Iterator<Item = f32> + '_ {
        (0..self.count).map(|index| self.exposure(index))
    }
}

/// The output of an HDR-FLIP comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct HdrFlipResult {
    /// The per-pixel maximum of the LDR-FLIP errors over all exposures, and
    /// its mean.
    pub flip: FlipResult,
    /// The exposures that were evaluated.
    pub exposures: HdrExposures,
}

/// Compares two linear-light HDR images with HDR-FLIP, using the exposure
/// range of [`HdrExposures::from_reference`].
///
/// `pixels_per_degree` describes the viewing conditions as for
/// [`compute_flip`](crate::compute_flip); pass
/// [`DEFAULT_PIXELS_PER_DEGREE`] for the paper's defaults. Fails if the
/// images differ in size, are empty, have inconsistent pixel buffers, or if
/// `pixels_per_degree` is not a finite value in
/// `(0, MAXIMUM_PIXELS_PER_DEGREE]`.
///
/// ```
/// use luz_image::{compute_hdr_flip, Rgb32Image, DEFAULT_PIXELS_PER_DEGREE};
///
/// let mut reference = Rgb32Image::new(8, 8);
/// reference.pixels.iter_mut().for_each(|pixel| *pixel = [4.0, 2.0, 0.5]);
/// let mut test = reference.clone();
/// test.pixels[0] = [40.0, 20.0, 5.0];
/// let same = compute_hdr_flip(&reference, &reference, DEFAULT_PIXELS_PER_DEGREE)?;
/// let different = compute_hdr_flip(&reference, &test, DEFAULT_PIXELS_PER_DEGREE)?;
/// assert_eq!(same.mean, 0.0);
/// assert!(different.mean > 0.0);
/// # Ok::<(), luz_image::ImageError>(())
/// ```
pub fn compute_hdr_flip(
    reference: &Rgb32Image,
    test: &Rgb32Image,
    pixels_per_degree: f32,
) -> Result<FlipResult, ImageError> {
    compute_hdr_flip_with_exposures(reference, test, pixels_per_degree).map(|result| result.flip)
}

/// [`compute_hdr_flip`], also returning the exposures it evaluated.
pub fn compute_hdr_flip_with_exposures(
    reference: &Rgb32Image,
    test: &Rgb32Image,
    pixels_per_degree: f32,
) -> Result<HdrFlipResult, ImageError> {
    check_inputs(
        (reference.width, reference.height, reference.pixels.len()),
        (test.width, test.height, test.pixels.len()),
        pixels_per_degree,
    )?;
    let reference_pixels: Vec<[f32; 3]> = reference.pixels.iter().map(|&p| sanitise(p)).collect();
    let test_pixels: Vec<[f32; 3]> = test.pixels.iter().map(|&p| sanitise(p)).collect();
    let exposures =
        HdrExposures::from_luminances(reference_pixels.iter().map(|&p| luminance(p)).collect());

    let mut maximum = vec![0.0f32; reference_pixels.len()];
    let mut exposed_reference = vec![[0.0f32; 3]; reference_pixels.len()];
    let mut exposed_test = exposed_reference.clone();
    for exposure in exposures.exposures() {
        let scale = f64::from(exposure).exp2();
        expose(&reference_pixels, scale, &mut exposed_reference);
        expose(&test_pixels, scale, &mut exposed_test);
        let ldr = run_flip(
            reference.width,
            reference.height,
            &exposed_reference,
            &exposed_test,
            pixels_per_degree,
        );
        // run_flip's errors are in [0, 1], never NaN.
        for (maximum, error) in maximum.iter_mut().zip(ldr.error_map.values) {
            *maximum = maximum.max(error);
        }
    }
    let error_map = FlipErrorMap {
        width: reference.width,
        height: reference.height,
        values: maximum,
    };
    let mean = error_map.mean();
    Ok(HdrFlipResult {
        flip: FlipResult { error_map, mean },
        exposures,
    })
}

/// The mean HDR-FLIP error of `test` against `reference` for the default
/// viewing conditions ([`DEFAULT_PIXELS_PER_DEGREE`], about 67 pixels per
/// degree). See [`compute_hdr_flip`] for the errors.
pub fn mean_hdr_flip(reference: &Rgb32Image, test: &Rgb32Image) -> Result<f32, ImageError> {
    compute_hdr_flip(reference, test, DEFAULT_PIXELS_PER_DEGREE).map(|result| result.mean)
}

/// NaN and negative components (negative infinity included) become 0.
fn sanitise(pixel: [f32; 3]) -> [f32; 3] {
    pixel.map(|value| if value.is_nan() { 0.0 } else { value.max(0.0) })
}

fn luminance(pixel: [f32; 3]) -> f32 {
    LUMINANCE_WEIGHTS[0] * pixel[0]
        + LUMINANCE_WEIGHTS[1] * pixel[1]
        + LUMINANCE_WEIGHTS[2] * pixel[2]
}

/// The tone mapper, before clamping: the ACES fit at `0.6 x`, for `x >= 0`
/// (positive infinity maps to 1, below the fit's limit 2.51 / 2.43).
/// Evaluated in `f64`, where neither the exposure scale nor the squares of
/// any `f32` input can overflow.
fn aces(x: f64) -> f64 {
    if x.is_infinite() {
        return 1.0;
    }
    let [a, b, c, d, e] = ACES_FIT;
    let y = ACES_PRE_EXPOSURE * x;
    y * (a * y + b) / (y * (c * y + d) + e)
}

/// The input `x >= 0` with `aces(x) = target`, for `target` in `(0, 1)`:
/// the positive root of `(a - t c) y^2 + (b - t d) y - t e = 0`, `y = 0.6 x`.
fn aces_input_for(target: f64) -> f64 {
    let [a, b, c, d, e] = ACES_FIT;
    let quadratic = a - target * c;
    let linear = b - target * d;
    let constant = -target * e;
    let y = (-linear + (linear * linear - 4.0 * quadratic * constant).sqrt()) / (2.0 * quadratic);
    y / ACES_PRE_EXPOSURE
}

/// Writes `clamp(aces(scale * pixel), 0, 1)` per component into `output`.
fn expose(pixels: &[[f32; 3]], scale: f64, output: &mut [[f32; 3]]) {
    for (result, pixel) in output.iter_mut().zip(pixels) {
        *result = pixel.map(|value| aces(scale * f64::from(value)).clamp(0.0, 1.0) as f32);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(width: usize, height: usize, pixel: [f32; 3]) -> Rgb32Image {
        Rgb32Image::from_pixels(width, height, vec![pixel; width * height]).unwrap()
    }

    /// A smooth HDR gradient with a bright spot.
    fn gradient(width: usize, height: usize) -> Rgb32Image {
        let pixels = (0..width * height)
            .map(|index| {
                let (x, y) = (index % width, index / width);
                let t = (x + y) as f32 / (width + height) as f32;
                if x == width / 2 && y == height / 2 {
                    [50.0, 40.0, 30.0]
                } else {
                    [0.05 + 2.0 * t, 0.1 + t, 0.2 * (1.0 - t)]
                }
            })
            .collect();
        Rgb32Image::from_pixels(width, height, pixels).unwrap()
    }

    #[test]
    fn tone_mapper_is_the_scaled_aces_fit() {
        assert_eq!(aces(0.0), 0.0);
        assert_eq!(aces(f64::INFINITY), 1.0);
        // ACES fit at 0.6: 0.6 (2.51 0.6 + 0.03) / (0.6 (2.43 0.6 + 0.59) + 0.14).
        let expected = 0.6 * (2.51 * 0.6 + 0.03) / (0.6 * (2.43 * 0.6 + 0.59) + 0.14);
        assert!((aces(1.0) - expected).abs() < 1e-15);
        let x_max = aces_input_for(EXPOSURE_TARGET);
        assert!((x_max - 2.118_87).abs() < 1e-5, "x_max {x_max}");
        assert!((aces(x_max) - EXPOSURE_TARGET).abs() < 1e-12);
        // Monotone and saturating: huge inputs clamp to 1.
        assert!(aces(1e30).clamp(0.0, 1.0) == 1.0 && aces(2.0) < aces(3.0));
    }

    #[test]
    fn exposure_range_follows_the_luminance_statistics() {
        let x_max = aces_input_for(EXPOSURE_TARGET);
        // Luminances 1, 2, 3, 4: maximum 4, element of rank 2 (upper median) 3.
        let exposures = HdrExposures::from_luminances(vec![4.0, 1.0, 3.0, 2.0]);
        assert!((f64::from(exposures.start) - (x_max / 4.0).log2()).abs() < 1e-6);
        assert!((f64::from(exposures.stop) - (x_max / 3.0).log2()).abs() < 1e-6);
        assert_eq!(exposures.count, 2);
        // Maximum 1000, median 0.001: about 19.9 stops, so 20 exposures.
        let mut luminances = vec![0.001; 9];
        luminances.push(1000.0);
        let exposures = HdrExposures::from_luminances(luminances);
        assert_eq!(exposures.count, 20);
        assert_eq!(exposures.exposure(0), exposures.start);
        assert!((exposures.exposure(19) - exposures.stop).abs() < 1e-5);
        let values: Vec<f32> = exposures.exposures().collect();
        assert_eq!(values.len(), 20);
        let step = values[1] - values[0];
        assert!(values.windows(2).all(|w| (w[1] - w[0] - step).abs() < 1e-5));
        // A median below the floor (more than half the pixels black).
        let exposures = HdrExposures::from_luminances(vec![0.0, 0.0, 0.0, 5.0]);
        let floor = (x_max / f64::from(f32::EPSILON)).log2();
        assert!((f64::from(exposures.stop) - floor).abs() < 1e-5);
        assert!((f64::from(exposures.start) - (x_max / 5.0).log2()).abs() < 1e-6);
    }

    #[test]
    fn all_black_reference_has_a_finite_range() {
        let x_max = aces_input_for(EXPOSURE_TARGET);
        let floor = (x_max / f64::from(f32::EPSILON)).log2() as f32;
        let black = uniform(6, 5, [0.0; 3]);
        let exposures = HdrExposures::from_reference(&black);
        assert_eq!(exposures.start, floor);
        assert_eq!(exposures.stop, floor);
        assert_eq!(exposures.count, 2);
        assert!((floor - 24.083_3).abs() < 1e-3);
        // Empty and all-NaN or all-infinite images: the same, never NaN.
        for image in [
            Rgb32Image {
                width: 0,
                height: 0,
                pixels: Vec::new(),
            },
            uniform(3, 3, [f32::NAN; 3]),
            uniform(3, 3, [f32::NEG_INFINITY; 3]),
            uniform(3, 3, [f32::INFINITY; 3]),
        ] {
            assert_eq!(HdrExposures::from_reference(&image), exposures);
        }

        let result =
            compute_hdr_flip_with_exposures(&black, &black, DEFAULT_PIXELS_PER_DEGREE).unwrap();
        assert_eq!(result.flip.mean, 0.0);
        assert_eq!(result.exposures, exposures);
        let grey = uniform(6, 5, [0.5; 3]);
        let result = compute_hdr_flip(&black, &grey, DEFAULT_PIXELS_PER_DEGREE).unwrap();
        assert!(result.mean > 0.9 && result.mean <= 1.0, "{}", result.mean);
        assert!(result
            .error_map
            .values
            .iter()
            .all(|value| value.is_finite()));
    }

    #[test]
    fn nan_counts_as_zero_and_infinity_as_white() {
        let reference = gradient(12, 10);
        let mut with_zero = reference.clone();
        with_zero.pixels[7] = [0.0, 0.3, 0.0];
        let mut with_nan = reference.clone();
        with_nan.pixels[7] = [f32::NAN, 0.3, -2.0];
        let expected = compute_hdr_flip(&reference, &with_zero, 30.0).unwrap();
        assert_eq!(
            compute_hdr_flip(&reference, &with_nan, 30.0).unwrap(),
            expected
        );
        // The same pixel in the reference changes its statistics alike.
        assert_eq!(
            HdrExposures::from_reference(&with_nan),
            HdrExposures::from_reference(&with_zero)
        );

        let mut with_infinity = reference.clone();
        with_infinity.pixels[7] = [f32::INFINITY, f32::INFINITY, f32::INFINITY];
        for (first, second) in [(&reference, &with_infinity), (&with_infinity, &reference)] {
            let result = compute_hdr_flip_with_exposures(first, second, 30.0).unwrap();
            assert!(result.flip.mean > 0.0 && result.flip.mean < 1.0);
            assert!(result
                .flip
                .error_map
                .values
                .iter()
                .all(|value| (0.0..=1.0).contains(value)));
            assert!(result.exposures.start.is_finite() && result.exposures.count < 40);
        }
        // An infinite pixel is left out of the statistics.
        let mut finite_only = reference.clone();
        finite_only.pixels.remove(7);
        finite_only.width = finite_only.pixels.len();
        finite_only.height = 1;
        assert_eq!(
            HdrExposures::from_reference(&with_infinity),
            HdrExposures::from_reference(&finite_only)
        );
    }

    #[test]
    fn identical_images_give_zero_and_differences_do_not() {
        let reference = gradient(16, 12);
        let result = compute_hdr_flip(&reference, &reference, DEFAULT_PIXELS_PER_DEGREE).unwrap();
        assert_eq!(result.mean, 0.0);
        let mut brighter = reference.clone();
        brighter.pixels.iter_mut().for_each(|pixel| {
            *pixel = pixel.map(|value| value * 1.5);
        });
        let mean = mean_hdr_flip(&reference, &brighter).unwrap();
        assert!(mean > 0.01 && mean < 1.0, "{mean}");
        // The HDR error is at least the LDR error at every exposure, in
        // particular at the start one.
        let exposures = HdrExposures::from_reference(&reference);
        let scale = f64::from(exposures.start).exp2();
        let tone_mapped = |image: &Rgb32Image| {
            let mut output = image.clone();
            expose(&image.pixels, scale, &mut output.pixels);
            output
        };
        let ldr = crate::compute_flip_linear(
            &tone_mapped(&reference),
            &tone_mapped(&brighter),
            DEFAULT_PIXELS_PER_DEGREE,
        )
        .unwrap();
        let hdr = compute_hdr_flip(&reference, &brighter, DEFAULT_PIXELS_PER_DEGREE).unwrap();
        assert!(hdr
            .error_map
            .values
            .iter()
            .zip(&ldr.error_map.values)
            .all(|(hdr, ldr)| hdr >= ldr));
    }

    #[test]
    fn bad_input_is_an_error() {
        let image = gradient(4, 4);
        assert!(matches!(
            compute_hdr_flip(&image, &gradient(4, 5), DEFAULT_PIXELS_PER_DEGREE),
            Err(ImageError::SizeMismatch { .. })
        ));
        assert!(matches!(
            compute_hdr_flip(&image, &image, f32::NAN),
            Err(ImageError::InvalidParameter { .. })
        ));
        let empty = Rgb32Image {
            width: 0,
            height: 0,
            pixels: Vec::new(),
        };
        assert!(matches!(
            mean_hdr_flip(&empty, &empty),
            Err(ImageError::InvalidDimensions { .. })
        ));
        let inconsistent = Rgb32Image {
            width: 3,
            height: 3,
            pixels: vec![[1.0; 3]],
        };
        assert!(mean_hdr_flip(&inconsistent, &inconsistent).is_err());
    }
}
