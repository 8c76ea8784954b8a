//! LDR-FLIP, NVIDIA's perceptual difference metric for rendered images.
//!
//! This is an independent implementation of the LDR variant described in
//! P. Andersson, J. Nilsson, T. Akenine-Möller, M. Oskarsson, K. Åström and
//! M. D. Fairchild, "FLIP: A Difference Evaluator for Alternating Images",
//! *Proceedings of the ACM on Computer Graphics and Interactive Techniques*
//! (HPG 2020). It compares a reference and a test image, both sRGB-encoded
//! with components in `[0, 1]`, as seen by an observer for whom one degree of
//! visual angle spans `pixels_per_degree` pixels, and returns a per-pixel
//! error in `[0, 1]` (0: indistinguishable when flipping between the two
//! images; 1: maximal difference) together with its mean.
//!
//! The pipeline, for both images:
//!
//! 1. **Opponent space.** sRGB is decoded to linear RGB, converted to CIE XYZ
//!    (D65) and then to YCxCz, the linearised CIELab-like opponent space with
//!    an achromatic channel `Y` and chromatic channels `Cx` (red-green) and
//!    `Cz` (blue-yellow).
//! 2. **Contrast sensitivity.** Each channel is convolved with a Gaussian
//!    model of the human contrast sensitivity function,
//!    `g(r) = a1 sqrt(pi/b1) exp(-pi^2 r^2/b1) + a2 sqrt(pi/b2) exp(-pi^2 r^2/b2)`
//!    with `r` in degrees and, from the paper, `(a1, b1, a2, b2)` =
//!    `(1, 0.0047, 0, 1e-5)` for `Y`, `(1, 0.0053, 0, 1e-5)` for `Cx` and
//!    `(34.1, 0.04, 13.5, 0.025)` for `Cz`. The kernels are normalised to
//!    unit sum and cover `ceil(3 sqrt(max b / (2 pi^2)) ppd)` pixels on each
//!    side. Every kernel is a sum of separable Gaussians, so the 2D
//!    convolution is computed exactly as row and column passes.
//! 3. **Colour difference.** The filtered colours are converted back to
//!    linear RGB, clamped to the `[0, 1]` gamut, converted to CIELab with the
//!    Hunt adjustment (`a` and `b` scaled by `0.01 L`) and compared with the
//!    HyAB distance `|dL| + sqrt(da^2 + db^2)`. The distance is raised to
//!    `qc = 0.7` and remapped so that `[0, pc cmax]` (with `pc = 0.4` and
//!    `cmax` the Hunt-adjusted HyAB distance between pure green and pure
//!    blue, also raised to `qc`) maps linearly to `[0, pt]` with `pt = 0.95`
//!    and `[pc cmax, cmax]` to `[pt, 1]`.
//! 4. **Feature difference.** On the unfiltered achromatic channel,
//!    normalised to `[0, 1]` as `(Y + 16) / 116`, edges and points are
//!    detected with the first and second derivatives of a Gaussian of
//!    standard deviation `0.5 w ppd` (`w = 0.082` degrees), each normalised
//!    so its positive weights sum to 1 and its negative weights to -1, over
//!    `ceil(3 sd)` pixels on each side. The feature difference is
//!    `(max(|edge_ref - edge_test|, |point_ref - point_test|) / sqrt 2)^qf`
//!    with `qf = 0.5`, where edge and point strengths are the Euclidean
//!    norms of the x and y responses.
//! 5. **Combination.** The error is `colour_difference ^ (1 - feature_difference)`.
//!
//! Image borders are handled by clamping coordinates (edge replication), as
//! NVIDIA's C++ implementation does. Computation is in `f32`.
//!
//! For linear-light HDR images, HDR-FLIP ([`crate::compute_hdr_flip`])
//! runs this pipeline at a range of tone-mapped exposures.
//!
//! Agreement with NVIDIA's reference tool (`flip-evaluator` 1.7, `flip -r
//! reference.png -t test.png`): on 8 synthetic pairs (gradients with noise,
//! shifted checkerboards, colour changes, noise against noise, a 3x2 image),
//! each at 67.02 and 30 pixels per degree, the means agree to within 1e-5
//! and individual pixels to within 6e-4.

use crate::buffer::{check_buffer_length, srgb8_to_linear_table, Rgb32Image, Rgb8Image};
use crate::error::ImageError;

use std::f32::consts::PI;

/// Pixels per degree of visual angle for the paper's default viewing
/// conditions: a 0.7 m wide, 3840-pixel monitor seen from 0.7 m (about
/// 67.02).
pub const DEFAULT_PIXELS_PER_DEGREE: f32 = 0.7 * (3840.0 / 0.7) * PI / 180.0;

/// The largest pixels-per-degree value accepted (filter radii grow linearly
/// with it; beyond this they are wider than any practical image).
pub const MAXIMUM_PIXELS_PER_DEGREE: f32 = 10_000.0;

/// Exponent applied to the HyAB colour distance.
const COLOR_EXPONENT: f32 = 0.7;
/// Fraction of the maximum colour distance mapped to `PERCEPTUAL_THRESHOLD`.
const COLOR_CUTOFF_FRACTION: f32 = 0.4;
/// Error assigned to the colour distance `COLOR_CUTOFF_FRACTION * cmax`.
const PERCEPTUAL_THRESHOLD: f32 = 0.95;
/// Peak-to-trough width, in degrees, of the human edge detector.
const FEATURE_WIDTH_DEGREES: f32 = 0.082;
/// Exponent applied to the feature difference.
const FEATURE_EXPONENT: f32 = 0.5;

/// Contrast-sensitivity Gaussian parameters `(a1, b1, a2, b2)` per channel
/// (Y, Cx, Cz), from the paper.
const CONTRAST_SENSITIVITY: [[f32; 4]; 3] = [
    [1.0, 0.0047, 0.0, 1.0e-5],
    [1.0, 0.0053, 0.0, 1.0e-5],
    [34.1, 0.04, 13.5, 0.025],
];

/// Returns the pixels per degree of visual angle for an observer at
/// `monitor_distance` from a monitor `monitor_width` wide (same unit) with
/// `monitor_width_pixels` pixels across, using the small-angle
/// approximation of the FLIP paper.
pub fn pixels_per_degree(
    monitor_distance: f32,
    monitor_width: f32,
    monitor_width_pixels: f32,
) -> f32 {
    monitor_distance * (monitor_width_pixels / monitor_width) * PI / 180.0
}

/// A per-pixel FLIP error map, row-major, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct FlipErrorMap {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` errors in `[0, 1]`.
    pub values: Vec<f32>,
}

impl FlipErrorMap {
    /// Returns the error at column `x`, row `y`, or `None` outside the map.
    pub fn get(&self, x: usize, y: usize) -> Option<f32> {
        if x < self.width && y < self.height {
            self.values.get(y * self.width + x).copied()
        } else {
            None
        }
    }

    /// The mean error (0 for an empty map).
    pub fn mean(&self) -> f32 {
        if self.values.is_empty() {
            return 0.0;
        }
        let sum: f64 = self.values.iter().map(|&value| f64::from(value)).sum();
        (sum / self.values.len() as f64) as f32
    }

    /// The largest error (0 for an empty map).
    pub fn maximum(&self) -> f32 {
        self.values.iter().copied().fold(0.0, f32::max)
    }
}

/// The output of a FLIP comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct FlipResult {
    /// The per-pixel error.
    pub error_map: FlipErrorMap,
    /// The mean of `error_map`, the usual single-number summary.
    pub mean: f32,
}

/// Compares two 8-bit sRGB images with LDR-FLIP.
///
/// `pixels_per_degree` describes the viewing conditions; pass
/// [`DEFAULT_PIXELS_PER_DEGREE`] for the paper's defaults or compute it with
/// [`pixels_per_degree`].
///
/// Fails if the images differ in size, are empty, have inconsistent pixel
/// buffers, or if `pixels_per_degree` is not a finite value in
/// `(0, MAXIMUM_PIXELS_PER_DEGREE]`.
pub fn compute_flip(
    reference: &Rgb8Image,
    test: &Rgb8Image,
    pixels_per_degree: f32,
) -> Result<FlipResult, ImageError> {
    check_inputs(
        (reference.width, reference.height, reference.pixels.len()),
        (test.width, test.height, test.pixels.len()),
        pixels_per_degree,
    )?;
    let table = srgb8_to_linear_table();
    let decode = |image: &Rgb8Image| -> Vec<[f32; 3]> {
        image
            .pixels
            .iter()
            .map(|pixel| pixel.map(|code| table[usize::from(code)]))
            .collect()
    };
    Ok(run_flip(
        reference.width,
        reference.height,
        &decode(reference),
        &decode(test),
        pixels_per_degree,
    ))
}

/// Compares two linear-light images with LDR-FLIP, as if they were shown on
/// an sRGB display: components are clamped to `[0, 1]` (NaN counts as 0)
/// without quantisation to 8 bits.
///
/// See [`compute_flip`] for the parameters and errors.
pub fn compute_flip_linear(
    reference: &Rgb32Image,
    test: &Rgb32Image,
    pixels_per_degree: f32,
) -> Result<FlipResult, ImageError> {
    check_inputs(
        (reference.width, reference.height, reference.pixels.len()),
        (test.width, test.height, test.pixels.len()),
        pixels_per_degree,
    )?;
    let clamp = |image: &Rgb32Image| -> Vec<[f32; 3]> {
        image
            .pixels
            .iter()
            .map(|pixel| {
                pixel.map(|value| {
                    if value.is_nan() {
                        0.0
                    } else {
                        value.clamp(0.0, 1.0)
                    }
                })
            })
            .collect()
    };
    Ok(run_flip(
        reference.width,
        reference.height,
        &clamp(reference),
        &clamp(test),
        pixels_per_degree,
    ))
}

/// Validates sizes, buffer lengths and the viewing parameter.
pub(crate) fn check_inputs(
    reference: (usize, usize, usize),
    test: (usize, usize, usize),
    pixels_per_degree: f32,
) -> Result<(), ImageError> {
    let (width, height, length) = reference;
    if (width, height) != (test.0, test.1) {
        return Err(ImageError::SizeMismatch {
            reference: (width, height),
            test: (test.0, test.1),
        });
    }
    check_buffer_length(width, height, 1, length)?;
    check_buffer_length(width, height, 1, test.2)?;
    if width == 0 || height == 0 {
        return Err(ImageError::InvalidDimensions {
            width,
            height,
            reason: "FLIP needs at least one pixel",
        });
    }
    if !(pixels_per_degree.is_finite()
        && pixels_per_degree > 0.0
        && pixels_per_degree <= MAXIMUM_PIXELS_PER_DEGREE)
    {
        return Err(ImageError::InvalidParameter {
            name: "pixels_per_degree",
            message: format!(
                "{pixels_per_degree} is not a finite value in (0, {MAXIMUM_PIXELS_PER_DEGREE}]"
            ),
        });
    }
    Ok(())
}

/// Colour-space conversions used by FLIP (D65 white, sRGB primaries).
struct ColorSpace {
    /// Linear sRGB to CIE XYZ.
    rgb_to_xyz: [[f32; 3]; 3],
    /// CIE XYZ to linear sRGB (the inverse of `rgb_to_xyz`).
    xyz_to_rgb: [[f32; 3]; 3],
    /// The XYZ of linear RGB white (1, 1, 1), the reference illuminant.
    white: [f32; 3],
}

fn multiply(matrix: &[[f32; 3]; 3], vector: [f32; 3]) -> [f32; 3] {
    matrix.map(|row| row[0] * vector[0] + row[1] * vector[1] + row[2] * vector[2])
}

/// Inverts a 3x3 matrix in double precision (the matrix is known to be
/// well conditioned).
fn invert(matrix: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let m = matrix;
    let cofactor =
        |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let adjugate = [
        [
            cofactor(1, 2, 1, 2),
            -cofactor(0, 2, 1, 2),
            cofactor(0, 1, 1, 2),
        ],
        [
            -cofactor(1, 2, 0, 2),
            cofactor(0, 2, 0, 2),
            -cofactor(0, 1, 0, 2),
        ],
        [
            cofactor(1, 2, 0, 1),
            -cofactor(0, 2, 0, 1),
            cofactor(0, 1, 0, 1),
        ],
    ];
    let determinant =
        m[0][0] * adjugate[0][0] + m[0][1] * adjugate[1][0] + m[0][2] * adjugate[2][0];
    adjugate.map(|row| row.map(|value| value / determinant))
}

impl ColorSpace {
    fn new() -> Self {
        // The sRGB (D65) matrix in the exact rational form of IEC 61966-2-1's
        // primaries and white point.
        let rgb_to_xyz: [[f64; 3]; 3] = [
            [
                10_135_552.0 / 24_577_794.0,
                8_788_810.0 / 24_577_794.0,
                4_435_075.0 / 24_577_794.0,
            ],
            [
                2_613_072.0 / 12_288_897.0,
                8_788_810.0 / 12_288_897.0,
                887_015.0 / 12_288_897.0,
            ],
            [
                1_425_312.0 / 73_733_382.0,
                8_788_810.0 / 73_733_382.0,
                70_074_185.0 / 73_733_382.0,
            ],
        ];
        let xyz_to_rgb = invert(&rgb_to_xyz);
        let to_f32 = |matrix: [[f64; 3]; 3]| matrix.map(|row| row.map(|value| value as f32));
        let white = rgb_to_xyz.map(|row| (row[0] + row[1] + row[2]) as f32);
        Self {
            rgb_to_xyz: to_f32(rgb_to_xyz),
            xyz_to_rgb: to_f32(xyz_to_rgb),
            white,
        }
    }

    /// Linear RGB to YCxCz.
    fn linear_rgb_to_ycxcz(&self, rgb: [f32; 3]) -> [f32; 3] {
        let xyz = multiply(&self.rgb_to_xyz, rgb);
        let [x, y, z] = [
            xyz[0] / self.white[0],
            xyz[1] / self.white[1],
            xyz[2] / self.white[2],
        ];
        [116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)]
    }

    /// YCxCz to linear RGB (unclamped).
    fn ycxcz_to_linear_rgb(&self, ycxcz: [f32; 3]) -> [f32; 3] {
        let y = (ycxcz[0] + 16.0) / 116.0;
        let x = y + ycxcz[1] / 500.0;
        let z = y - ycxcz[2] / 200.0;
        multiply(
            &self.xyz_to_rgb,
            [x * self.white[0], y * self.white[1], z * self.white[2]],
        )
    }

    /// Linear RGB to CIELab with the Hunt adjustment (a and b scaled by
    /// 0.01 L).
    fn linear_rgb_to_hunt_lab(&self, rgb: [f32; 3]) -> [f32; 3] {
        const DELTA: f32 = 6.0 / 29.0;
        let xyz = multiply(&self.rgb_to_xyz, rgb);
        let f = |value: f32| {
            if value > DELTA * DELTA * DELTA {
                value.cbrt()
            } else {
                value / (3.0 * DELTA * DELTA) + 4.0 / 29.0
            }
        };
        let fx = f(xyz[0] / self.white[0]);
        let fy = f(xyz[1] / self.white[1]);
        let fz = f(xyz[2] / self.white[2]);
        let lightness = 116.0 * fy - 16.0;
        let hunt = 0.01 * lightness;
        [
            lightness,
            hunt * 500.0 * (fx - fy),
            hunt * 200.0 * (fy - fz),
        ]
    }
}

/// The HyAB distance: city-block in lightness, Euclidean in chroma.
fn hyab(first: [f32; 3], second: [f32; 3]) -> f32 {
    let chroma_a = first[1] - second[1];
    let chroma_b = first[2] - second[2];
    (first[0] - second[0]).abs() + (chroma_a * chroma_a + chroma_b * chroma_b).sqrt()
}

/// Which axis a separable pass runs along.
#[derive(Clone, Copy)]
enum Axis {
    Horizontal,
    Vertical,
}

/// One separable convolution pass with clamp-to-edge borders.
///
/// Output channel `c` at a pixel is `sum_k kernel[k][c] * input[p + k -
/// radius][sources[c]]`, where `p + k - radius` runs along `axis` and is
/// clamped into the image. `kernel` has `2 * radius + 1` taps.
fn separable_pass<const IN: usize, const OUT: usize>(
    input: &[[f32; IN]],
    width: usize,
    height: usize,
    kernel: &[[f32; OUT]],
    sources: [usize; OUT],
    axis: Axis,
) -> Vec<[f32; OUT]> {
    let radius = kernel.len() / 2;
    let mut output = vec![[0.0; OUT]; width * height];
    match axis {
        Axis::Horizontal => {
            let mut padded = vec![[0.0; IN]; width + 2 * radius];
            for (row, output_row) in input
                .chunks_exact(width)
                .zip(output.chunks_exact_mut(width))
            {
                for (index, value) in padded.iter_mut().enumerate() {
                    *value = row[index.saturating_sub(radius).min(width - 1)];
                }
                for (x, result) in output_row.iter_mut().enumerate() {
                    let mut sum = [0.0; OUT];
                    for (weights, value) in kernel.iter().zip(&padded[x..x + kernel.len()]) {
                        for channel in 0..OUT {
                            sum[channel] += weights[channel] * value[sources[channel]];
                        }
                    }
                    *result = sum;
                }
            }
        }
        Axis::Vertical => {
            for (y, output_row) in output.chunks_exact_mut(width).enumerate() {
                for (tap, weights) in kernel.iter().enumerate() {
                    let source_y = (y + tap).saturating_sub(radius).min(height - 1);
                    let source_row = &input[source_y * width..(source_y + 1) * width];
                    for (result, value) in output_row.iter_mut().zip(source_row) {
                        for channel in 0..OUT {
                            result[channel] += weights[channel] * value[sources[channel]];
                        }
                    }
                }
            }
        }
    }
    output
}

/// The 1D factors of the contrast-sensitivity filters: per tap, the weights
/// for Y, Cx and the two separable Gaussians of Cz.
fn contrast_sensitivity_kernel(pixels_per_degree: f32) -> Vec<[f32; 4]> {
    let largest_scale = CONTRAST_SENSITIVITY
        .iter()
        .flat_map(|parameters| [parameters[1], parameters[3]])
        .fold(0.0, f32::max);
    let radius =
        (3.0 * (largest_scale / (2.0 * PI * PI)).sqrt() * pixels_per_degree).ceil() as usize;
    let gaussian = |squared_degrees: f32, amplitude: f32, scale: f32| {
        amplitude * (PI / scale).sqrt() * (-PI * PI * squared_degrees / scale).exp()
    };
    let separable_factor = |squared_degrees: f32, amplitude: f32, scale: f32| {
        (amplitude * (PI / scale).sqrt()).sqrt() * (-PI * PI * squared_degrees / scale).exp()
    };
    let mut kernel: Vec<[f32; 4]> = (0..=2 * radius)
        .map(|tap| {
            let degrees = (tap as f32 - radius as f32) / pixels_per_degree;
            let squared = degrees * degrees;
            let [luminance, red_green, blue_yellow] = CONTRAST_SENSITIVITY;
            [
                gaussian(squared, luminance[0], luminance[1])
                    + gaussian(squared, luminance[2], luminance[3]),
                gaussian(squared, red_green[0], red_green[1])
                    + gaussian(squared, red_green[2], red_green[3]),
                // The Cz kernel is a sum of two 2D Gaussians, each the outer
                // product of two 1D factors sqrt(a sqrt(pi / b)) exp(-pi^2
                // x^2 / b): x and y factors multiply back to the 2D term.
                separable_factor(squared, blue_yellow[0], blue_yellow[1]),
                separable_factor(squared, blue_yellow[2], blue_yellow[3]),
            ]
        })
        .collect();
    let mut sums = [0.0f32; 4];
    for weights in &kernel {
        for (sum, weight) in sums.iter_mut().zip(weights) {
            *sum += weight;
        }
    }
    // Y and Cx: unit-sum 1D kernels give unit-sum 2D kernels. Cz: the 2D sum
    // is sums[2]^2 + sums[3]^2, so both factors share one normalisation.
    let blue_yellow_norm = (sums[2] * sums[2] + sums[3] * sums[3]).sqrt();
    for weights in &mut kernel {
        weights[0] /= sums[0];
        weights[1] /= sums[1];
        weights[2] /= blue_yellow_norm;
        weights[3] /= blue_yellow_norm;
    }
    kernel
}

/// The 1D feature-detection factors: per tap, the first derivative, the
/// second derivative and the Gaussian itself.
fn feature_kernel(pixels_per_degree: f32) -> Vec<[f32; 3]> {
    let deviation = 0.5 * FEATURE_WIDTH_DEGREES * pixels_per_degree;
    let radius = (3.0 * deviation).ceil() as usize;
    let mut kernel: Vec<[f32; 3]> = (0..=2 * radius)
        .map(|tap| {
            let offset = tap as f32 - radius as f32;
            let gaussian = (-(offset * offset) / (2.0 * deviation * deviation)).exp();
            [
                -offset * gaussian,
                (offset * offset / (deviation * deviation) - 1.0) * gaussian,
                gaussian,
            ]
        })
        .collect();
    // Derivatives: positive weights sum to 1, negative ones to -1. Gaussian:
    // unit sum.
    let mut positive = [0.0f32; 3];
    let mut negative = [0.0f32; 3];
    for weights in &kernel {
        for channel in 0..3 {
            if weights[channel] > 0.0 {
                positive[channel] += weights[channel];
            } else {
                negative[channel] -= weights[channel];
            }
        }
    }
    for weights in &mut kernel {
        for channel in 0..2 {
            if weights[channel] > 0.0 {
                weights[channel] /= positive[channel];
            } else if weights[channel] < 0.0 {
                weights[channel] /= negative[channel];
            }
        }
        weights[2] /= positive[2];
    }
    kernel
}

/// Runs the whole pipeline on validated, same-sized linear RGB images with
/// components in `[0, 1]`.
pub(crate) fn run_flip(
    width: usize,
    height: usize,
    reference: &[[f32; 3]],
    test: &[[f32; 3]],
    pixels_per_degree: f32,
) -> FlipResult {
    let color_space = ColorSpace::new();
    let reference: Vec<[f32; 3]> = reference
        .iter()
        .map(|&rgb| color_space.linear_rgb_to_ycxcz(rgb))
        .collect();
    let test: Vec<[f32; 3]> = test
        .iter()
        .map(|&rgb| color_space.linear_rgb_to_ycxcz(rgb))
        .collect();

    // Colour pipeline.
    let spatial = contrast_sensitivity_kernel(pixels_per_degree);
    let filtered_hunt_lab = |image: &[[f32; 3]]| -> Vec<[f32; 3]> {
        let rows = separable_pass(
            image,
            width,
            height,
            &spatial,
            [0, 1, 2, 2],
            Axis::Horizontal,
        );
        separable_pass(&rows, width, height, &spatial, [0, 1, 2, 3], Axis::Vertical)
            .into_iter()
            .map(|sums| {
                let rgb = color_space.ycxcz_to_linear_rgb([sums[0], sums[1], sums[2] + sums[3]]);
                color_space.linear_rgb_to_hunt_lab(rgb.map(|value| value.clamp(0.0, 1.0)))
            })
            .collect()
    };
    let reference_lab = filtered_hunt_lab(&reference);
    let test_lab = filtered_hunt_lab(&test);
    let maximum_distance = hyab(
        color_space.linear_rgb_to_hunt_lab([0.0, 1.0, 0.0]),
        color_space.linear_rgb_to_hunt_lab([0.0, 0.0, 1.0]),
    )
    .powf(COLOR_EXPONENT);
    let cutoff = COLOR_CUTOFF_FRACTION * maximum_distance;

    // Feature pipeline.
    let feature = feature_kernel(pixels_per_degree);
    let vertical_feature: Vec<[f32; 4]> = feature
        .iter()
        .map(|&[first, second, gaussian]| [gaussian, gaussian, first, second])
        .collect();
    let features = |image: &[[f32; 3]]| -> Vec<[f32; 2]> {
        let achromatic: Vec<[f32; 1]> = image
            .iter()
            .map(|ycxcz| [(ycxcz[0] + 16.0) / 116.0])
            .collect();
        let rows = separable_pass(
            &achromatic,
            width,
            height,
            &feature,
            [0, 0, 0],
            Axis::Horizontal,
        );
        // rows: [d/dx, d2/dx2, smoothed]; columns give dx, ddx, dy, ddy.
        separable_pass(
            &rows,
            width,
            height,
            &vertical_feature,
            [0, 1, 2, 2],
            Axis::Vertical,
        )
        .into_iter()
        .map(|[dx, ddx, dy, ddy]| [(dx * dx + dy * dy).sqrt(), (ddx * ddx + ddy * ddy).sqrt()])
        .collect()
    };
    let reference_features = features(&reference);
    let test_features = features(&test);

    let values: Vec<f32> = (0..width * height)
        .map(|index| {
            let distance = hyab(reference_lab[index], test_lab[index]).powf(COLOR_EXPONENT);
            let color_difference = if distance < cutoff {
                distance * PERCEPTUAL_THRESHOLD / cutoff
            } else {
                PERCEPTUAL_THRESHOLD
                    + (distance - cutoff) / (maximum_distance - cutoff)
                        * (1.0 - PERCEPTUAL_THRESHOLD)
            };
            let [reference_edge, reference_point] = reference_features[index];
            let [test_edge, test_point] = test_features[index];
            let feature_difference = ((reference_edge - test_edge)
                .abs()
                .max((reference_point - test_point).abs())
                / std::f32::consts::SQRT_2)
                .powf(FEATURE_EXPONENT);
            let error = color_difference.powf(1.0 - feature_difference);
            if error.is_nan() {
                0.0
            } else {
                error.clamp(0.0, 1.0)
            }
        })
        .collect();
    let error_map = FlipErrorMap {
        width,
        height,
        values,
    };
    let mean = error_map.mean();
    FlipResult { error_map, mean }
}

/// Samples of matplotlib's "magma" colour map (sRGB, every 16th of its 256
/// entries plus the last), the map NVIDIA's tool uses for FLIP images.
const MAGMA: [[f32; 3]; 17] = [
    [0.001462, 0.000466, 0.013866],
    [0.039608, 0.031090, 0.133515],
    [0.113094, 0.065492, 0.276784],
    [0.211718, 0.061992, 0.418647],
    [0.316654, 0.071690, 0.485380],
    [0.414709, 0.110431, 0.504662],
    [0.512831, 0.148179, 0.507648],
    [0.613617, 0.181811, 0.498536],
    [0.716387, 0.214982, 0.475290],
    [0.816914, 0.255895, 0.436461],
    [0.904281, 0.319610, 0.388137],
    [0.960949, 0.418323, 0.359630],
    [0.986700, 0.535582, 0.382210],
    [0.996096, 0.653659, 0.446213],
    [0.996898, 0.769591, 0.534892],
    [0.992440, 0.884330, 0.640099],
    [0.987053, 0.991438, 0.749504],
];

/// Maps an error in `[0, 1]` to an 8-bit sRGB colour of the magma map
/// (near-black for 0, pale yellow for 1) by linear interpolation between
/// its samples. Values outside `[0, 1]` are clamped, NaN maps to 0.
pub fn magma_color(value: f32) -> [u8; 3] {
    let value = if value.is_nan() {
        0.0
    } else {
        value.clamp(0.0, 1.0)
    };
    // Sample k sits at entry 16 k of the 256-entry map, the last at 255.
    let entry = value * 255.0;
    let lower = ((entry / 16.0).floor() as usize).min(MAGMA.len() - 2);
    let lower_entry = (16 * lower) as f32;
    let upper_entry = if lower + 1 == MAGMA.len() - 1 {
        255.0
    } else {
        (16 * (lower + 1)) as f32
    };
    let fraction = ((entry - lower_entry) / (upper_entry - lower_entry)).clamp(0.0, 1.0);
    let mut color = [0u8; 3];
    for (channel, output) in color.iter_mut().enumerate() {
        let start = MAGMA[lower][channel];
        let end = MAGMA[lower + 1][channel];
        // In [0, 255] after the clamp, so the cast is exact.
        *output = ((start + (end - start) * fraction) * 255.0 + 0.5).clamp(0.0, 255.0) as u8;
    }
    color
}

/// Renders an error map as an 8-bit sRGB image with the magma colour map,
/// for writing diff images (for example with
/// [`write_png_rgb8`](crate::write_png_rgb8)). An inconsistent map, whose
/// `values` do not hold `width * height` entries, gives an empty 0x0 image.
pub fn flip_to_heatmap(error_map: &FlipErrorMap) -> Rgb8Image {
    let consistent = error_map.width.checked_mul(error_map.height) == Some(error_map.values.len());
    if !consistent {
        return Rgb8Image {
            width: 0,
            height: 0,
            pixels: Vec::new(),
        };
    }
    Rgb8Image {
        width: error_map.width,
        height: error_map.height,
        pixels: error_map
            .values
            .iter()
            .map(|&value| magma_color(value))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic pseudo-random generator (64-bit LCG, high bits).
    struct Random(u64);

    impl Random {
        fn next_byte(&mut self) -> u8 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 56) as u8
        }
    }

    fn image_from(
        width: usize,
        height: usize,
        pixel: impl Fn(usize, usize) -> [u8; 3],
    ) -> Rgb8Image {
        let pixels = (0..width * height)
            .map(|index| pixel(index % width, index / width))
            .collect();
        Rgb8Image::from_pixels(width, height, pixels).unwrap()
    }

    /// A smooth colour gradient, and the same with uniform noise of
    /// +-`amplitude` code values added.
    pub(super) fn gradient_and_noise(
        width: usize,
        height: usize,
        amplitude: i32,
    ) -> (Rgb8Image, Rgb8Image) {
        let gradient = |x: usize, y: usize| {
            [
                (x * 255 / (width - 1).max(1)) as u8,
                (y * 255 / (height - 1).max(1)) as u8,
                (255 - (x + y) * 255 / (width + height - 2).max(1)) as u8,
            ]
        };
        let reference = image_from(width, height, gradient);
        let mut random = Random(12_345);
        let mut test = reference.clone();
        for pixel in &mut test.pixels {
            for component in pixel.iter_mut() {
                let noise = i32::from(random.next_byte()) * (2 * amplitude + 1) / 256 - amplitude;
                *component = (i32::from(*component) + noise).clamp(0, 255) as u8;
            }
        }
        (reference, test)
    }

    /// A checkerboard of `cell`-pixel squares, and the same shifted right by
    /// `shift` pixels.
    pub(super) fn shifted_checkerboard(
        width: usize,
        height: usize,
        cell: usize,
        shift: usize,
    ) -> (Rgb8Image, Rgb8Image) {
        let board = move |offset: usize| {
            move |x: usize, y: usize| {
                if ((x + offset) / cell + y / cell).is_multiple_of(2) {
                    [230, 230, 230]
                } else {
                    [25, 25, 25]
                }
            }
        };
        (
            image_from(width, height, board(0)),
            image_from(width, height, board(shift)),
        )
    }

    /// A disk on a grey background, in two different colours.
    pub(super) fn colour_change(width: usize, height: usize) -> (Rgb8Image, Rgb8Image) {
        let disk = move |colour: [u8; 3]| {
            move |x: usize, y: usize| {
                let dx = x as f32 - width as f32 / 2.0;
                let dy = y as f32 - height as f32 / 2.0;
                if dx * dx + dy * dy < (height as f32 / 3.0).powi(2) {
                    colour
                } else {
                    [128, 128, 128]
                }
            }
        };
        (
            image_from(width, height, disk([200, 40, 40])),
            image_from(width, height, disk([180, 60, 90])),
        )
    }

    /// The pairs whose NVIDIA results are hard-coded below.
    pub(super) fn fixture_pairs() -> Vec<(&'static str, Rgb8Image, Rgb8Image)> {
        let (gradient, noisy) = gradient_and_noise(32, 24, 20);
        let (board, shifted) = shifted_checkerboard(32, 24, 4, 1);
        let (red, pink) = colour_change(32, 24);
        vec![
            ("gradient_noise", gradient, noisy),
            ("checkerboard_shift", board, shifted),
            ("colour_change", red, pink),
        ]
    }

    #[test]
    fn identical_images_give_zero() {
        for (_, reference, test) in fixture_pairs() {
            for image in [&reference, &test] {
                let result = compute_flip(image, image, DEFAULT_PIXELS_PER_DEGREE).unwrap();
                assert_eq!(result.mean, 0.0);
                assert!(result.error_map.values.iter().all(|&value| value == 0.0));
            }
        }
    }

    #[test]
    fn default_pixels_per_degree() {
        assert!((DEFAULT_PIXELS_PER_DEGREE - 67.020_64).abs() < 1e-4);
        assert!((pixels_per_degree(0.7, 0.7, 3840.0) - DEFAULT_PIXELS_PER_DEGREE).abs() < 1e-4);
    }

    #[test]
    fn kernels_are_normalised() {
        let spatial = contrast_sensitivity_kernel(DEFAULT_PIXELS_PER_DEGREE);
        assert_eq!(spatial.len(), 21);
        let sum = |channel: usize| spatial.iter().map(|weights| weights[channel]).sum::<f32>();
        assert!((sum(0) - 1.0).abs() < 1e-5);
        assert!((sum(1) - 1.0).abs() < 1e-5);
        assert!((sum(2) * sum(2) + sum(3) * sum(3) - 1.0).abs() < 1e-5);
        let feature = feature_kernel(DEFAULT_PIXELS_PER_DEGREE);
        assert_eq!(feature.len(), 19);
        for channel in 0..2 {
            let positive: f32 = feature.iter().map(|w| w[channel].max(0.0)).sum();
            let negative: f32 = feature.iter().map(|w| w[channel].min(0.0)).sum();
            assert!((positive - 1.0).abs() < 1e-5 && (negative + 1.0).abs() < 1e-5);
        }
        assert!((feature.iter().map(|w| w[2]).sum::<f32>() - 1.0).abs() < 1e-5);
    }

    /// Mean LDR-FLIP of `fixture_pairs` according to NVIDIA's reference
    /// implementation, `flip-evaluator` 1.7 from PyPI (`pip install
    /// flip-evaluator`), as (pair, pixels per degree, mean). Produced by
    /// writing the pairs with `LUZ_IMAGE_FLIP_FIXTURES=/tmp/flip cargo test
    /// -p luz-image -- --ignored write_flip_fixtures` and then running, for
    /// each NAME, `flip -r /tmp/flip/NAME_reference.png -t
    /// /tmp/flip/NAME_test.png -v 1` (default viewing conditions, 67.02
    /// pixels per degree) or, for the last entry, the same with `-ppd 30`.
    /// This implementation matched all four to within 4e-6.
    const NVIDIA_MEANS: [(&str, f32, f32); 4] = [
        ("gradient_noise", DEFAULT_PIXELS_PER_DEGREE, 0.116_067),
        ("checkerboard_shift", DEFAULT_PIXELS_PER_DEGREE, 0.304_212),
        ("colour_change", DEFAULT_PIXELS_PER_DEGREE, 0.106_264),
        ("checkerboard_shift", 30.0, 0.446_398),
    ];

    #[test]
    fn agrees_with_nvidia_reference_tool() {
        let pairs = fixture_pairs();
        for (name, pixels_per_degree, expected) in NVIDIA_MEANS {
            let (_, reference, test) = pairs.iter().find(|pair| pair.0 == name).unwrap();
            let result = compute_flip(reference, test, pixels_per_degree).unwrap();
            assert!(
                (result.mean - expected).abs() < 2e-3,
                "{name} at {pixels_per_degree} ppd: mean FLIP {} but NVIDIA's tool gives {expected}",
                result.mean
            );
        }
    }

    #[test]
    fn linear_input_matches_srgb_input() {
        let (reference, test) = colour_change(20, 16);
        let from_srgb = compute_flip(&reference, &test, DEFAULT_PIXELS_PER_DEGREE).unwrap();
        let from_linear = compute_flip_linear(
            &reference.to_linear(),
            &test.to_linear(),
            DEFAULT_PIXELS_PER_DEGREE,
        )
        .unwrap();
        assert!((from_srgb.mean - from_linear.mean).abs() < 1e-6);
    }

    #[test]
    fn tiny_images_and_bad_input() {
        let black = Rgb8Image::new(1, 1);
        let white = image_from(1, 1, |_, _| [255, 255, 255]);
        let result = compute_flip(&black, &white, DEFAULT_PIXELS_PER_DEGREE).unwrap();
        assert!(result.mean > 0.9 && result.mean <= 1.0);
        assert!(matches!(
            compute_flip(&black, &Rgb8Image::new(2, 1), DEFAULT_PIXELS_PER_DEGREE),
            Err(ImageError::SizeMismatch { .. })
        ));
        assert!(matches!(
            compute_flip(
                &Rgb8Image::new(0, 0),
                &Rgb8Image::new(0, 0),
                DEFAULT_PIXELS_PER_DEGREE
            ),
            Err(ImageError::InvalidDimensions { .. })
        ));
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY, 1.0e6] {
            assert!(matches!(
                compute_flip(&black, &white, bad),
                Err(ImageError::InvalidParameter { .. })
            ));
        }
        let inconsistent = Rgb8Image {
            width: 2,
            height: 2,
            pixels: vec![[0; 3]],
        };
        assert!(compute_flip(&inconsistent, &inconsistent, DEFAULT_PIXELS_PER_DEGREE).is_err());
    }

    #[test]
    fn heatmap_uses_magma() {
        assert_eq!(magma_color(0.0), [0, 0, 4]);
        assert_eq!(magma_color(1.0), [252, 253, 191]);
        assert_eq!(magma_color(f32::NAN), magma_color(0.0));
        assert_eq!(magma_color(2.0), magma_color(1.0));
        let map = FlipErrorMap {
            width: 2,
            height: 1,
            values: vec![0.0, 1.0],
        };
        let heatmap = flip_to_heatmap(&map);
        assert_eq!(heatmap.pixels, vec![magma_color(0.0), magma_color(1.0)]);
        let broken = FlipErrorMap {
            width: 3,
            height: 3,
            values: vec![0.5],
        };
        assert_eq!(flip_to_heatmap(&broken).pixels.len(), 0);
    }

    /// Writes the fixture pairs (and larger validation pairs) as PNGs, plus
    /// this implementation's means and raw error maps, into the directory
    /// named by `LUZ_IMAGE_FLIP_FIXTURES`, for comparison with NVIDIA's
    /// tool. Run with `cargo test -p luz-image -- --ignored
    /// write_flip_fixtures`.
    #[test]
    #[ignore]
    fn write_flip_fixtures() {
        let Some(directory) = std::env::var_os("LUZ_IMAGE_FLIP_FIXTURES") else {
            return;
        };
        let directory = std::path::PathBuf::from(directory);
        std::fs::create_dir_all(&directory).unwrap();
        let mut pairs = fixture_pairs();
        let (gradient, noisy) = gradient_and_noise(256, 192, 12);
        pairs.push(("large_gradient_noise", gradient, noisy));
        let (board, shifted) = shifted_checkerboard(128, 128, 8, 1);
        pairs.push(("large_checkerboard_shift", board, shifted));
        let (red, pink) = colour_change(160, 120);
        pairs.push(("large_colour_change", red, pink));
        let (_, random_a) = gradient_and_noise(64, 48, 127);
        let (_, random_b) = gradient_and_noise(64, 48, 60);
        pairs.push(("noise_versus_noise", random_a, random_b));
        let (tiny_a, tiny_b) = colour_change(3, 2);
        pairs.push(("tiny_3x2", tiny_a, tiny_b));
        let mut summary = String::new();
        for (name, reference, test) in &pairs {
            let write = |suffix: &str, image: &Rgb8Image| {
                crate::write_png_rgb8(
                    directory.join(format!("{name}_{suffix}.png")),
                    image.width,
                    image.height,
                    image.as_bytes(),
                )
                .unwrap();
            };
            write("reference", reference);
            write("test", test);
            for pixels_per_degree in [DEFAULT_PIXELS_PER_DEGREE, 30.0] {
                let result = compute_flip(reference, test, pixels_per_degree).unwrap();
                let raw: Vec<u8> = result
                    .error_map
                    .values
                    .iter()
                    .flat_map(|value| value.to_le_bytes())
                    .collect();
                std::fs::write(
                    directory.join(format!("{name}_{pixels_per_degree}.f32")),
                    raw,
                )
                .unwrap();
                summary.push_str(&format!(
                    "{name} {pixels_per_degree} {} {}\n",
                    result.mean, reference.width
                ));
            }
            write(
                "heatmap",
                &flip_to_heatmap(
                    &compute_flip(reference, test, DEFAULT_PIXELS_PER_DEGREE)
                        .unwrap()
                        .error_map,
                ),
            );
        }
        std::fs::write(directory.join("luz_means.txt"), summary).unwrap();
    }
}
