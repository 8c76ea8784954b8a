//! Textures as POV-Ray describes them: pigment (patterned colours), finish
//! (the lighting coefficients), and the interior (ior, fading).

use std::sync::Arc;

use luz_math::{Transform, Vec3};

/// A colour with POV-Ray's filter and transmit channels; `rgb` is linear
/// (already converted from `srgb` or by `assumed_gamma` where it applies).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Color {
    /// Red, green, blue.
    pub rgb: Vec3,
    /// Filtered transparency: light through it is tinted by `rgb`.
    pub filter: f64,
    /// Unfiltered transparency.
    pub transmit: f64,
}

impl Color {
    /// Opaque black.
    pub const BLACK: Color = Color {
        rgb: Vec3::ZERO,
        filter: 0.0,
        transmit: 0.0,
    };
    /// Opaque colour.
    pub fn rgb(rgb: Vec3) -> Color {
        Color {
            rgb,
            filter: 0.0,
            transmit: 0.0,
        }
    }
    /// Linear interpolation of all five channels.
    pub fn lerp(&self, o: &Color, t: f64) -> Color {
        Color {
            rgb: self.rgb.lerp(o.rgb, t),
            filter: self.filter + (o.filter - self.filter) * t,
            transmit: self.transmit + (o.transmit - self.transmit) * t,
        }
    }
}

/// The patterns that pigments and normals are built from.
#[derive(Clone, Debug, PartialEq)]
pub enum Pattern {
    /// Alternating unit cubes; a list pattern of 2 entries.
    Checker,
    /// Hexagonal tiling in the x-z plane; a list pattern of 3 entries.
    Hexagon,
    /// Bricks: a list pattern of 2 entries (mortar, brick).
    Brick {
        /// Brick size.
        size: Vec3,
        /// Mortar width.
        mortar: f64,
    },
    /// A ramp along the vector.
    Gradient(Vec3),
    /// `bozo`, `spotted` and `bumps`: solid noise.
    Bozo,
    /// `dents`: noise cubed.
    Dents,
    /// `granite`: six octaves of folded noise.
    Granite,
    /// `marble`: x plus turbulence (triangle wave by default).
    Marble,
    /// `wood`: distance from the z axis, turbulence bending it (triangle wave).
    Wood,
    /// `agate` with its `agate_turb`.
    Agate(f64),
    /// `wrinkles`: ten octaves of noise.
    Wrinkles,
    /// `leopard`: squared sum of sines.
    Leopard,
    /// `onion`: concentric spheres.
    Onion,
    /// `radial`: the angle around the y axis.
    Radial,
    /// `spherical`: 1 at the origin to 0 at distance 1.
    Spherical,
    /// `cylindrical`: 1 on the y axis to 0 at distance 1.
    Cylindrical,
    /// `planar`: 1 on the x-z plane to 0 at distance 1.
    Planar,
    /// `boxed`: 1 at the origin to 0 on the unit cube.
    Boxed,
    /// `ripples`: rings around POV-Ray's ten wave sources.
    Ripples,
    /// `waves`: the same with a frequency per source.
    Waves,
    /// `spiral1 ARMS` (triangle wave by default).
    Spiral1(f64),
    /// `spiral2 ARMS` (triangle wave by default).
    Spiral2(f64),
    /// `image_map`: the colour comes from an image (the pigment's blend is unused).
    ImageMap(Arc<ImageMap>),
    /// `material_map`: a list pattern of textures whose entry is the image's
    /// palette index there (or its red × 255 without a palette).
    MaterialMap(Arc<ImageMap>),
    /// `image_pattern`: the value is the image's grey there (its palette
    /// index / 255, or its alpha with `use_alpha`); also the height image of
    /// a `bump_map` normal.
    ImagePattern(Arc<ImageMap>),
    /// `density_file df3 "file"`: a 3D grid of values over the unit cube.
    DensityFile(Arc<DensityFile>),
    /// `crackle`: distances to the nearest random points of POV-Ray's cell grid.
    Crackle(Crackle),
    /// `cells`: one random value per unit cube.
    Cells,
    /// `quilted { control0, control1 }`: POV-Ray's cubic of the distance from
    /// each unit cube's centre.
    Quilted(f64, f64),
    /// `facets [coords C] [size S] [metric M]` (normals only): the normal
    /// turned to the nearest of POV-Ray's random cell points (see
    /// [`NormalKind::Facets`]).
    Facets {
        /// `size` (0.1).
        size: f64,
        /// `coords` (0: facets by the normal's direction).
        coords: f64,
        /// `metric` (2).
        metric: f64,
    },
    /// `average`: the pigment map's pigments averaged by their weights.
    Average,
    /// `pigment_pattern { }`: the grey of a pigment (0.297 r + 0.589 g + 0.114 b).
    PigmentPattern(SharedPigment),
    /// `function { }`: a compiled function of the pattern-space point (values
    /// above 1 wrap, as POV-Ray's function pattern does).
    Function(Arc<crate::func::Program>),
    /// `mandel`, `julia` and `magnet`: POV-Ray's escape-time fractals in the
    /// x-y plane.
    Fractal(Fractal),
    /// `tiling N`: one of POV-Ray's 27 tilings of the x-z plane; the value
    /// tells the tile kinds apart and falls towards each tile's edges.
    Tiling(u8),
    /// `pavement`: POV-Ray's pavings of the x-z plane by polyominoes,
    /// polyiamonds and polyhexes.
    Pavement(Pavement),
    /// `slope`: the surface's steepness along a direction (from the hit's
    /// unperturbed world normal), optionally mixed with an altitude; 0 where
    /// there is no surface (media, functions).
    Slope(Slope),
    /// `aoi`: the angle between the hit's normal and the ray, over π (0 where
    /// there is no surface).
    Aoi,
    /// `object { OBJECT }`: a list pattern of 2 entries, the second inside the
    /// object (tested in pattern space).
    Object(ObjectPattern),
    /// A pattern that luz does not evaluate yet; it evaluates to 0.
    Unsupported(String),
}

/// Which iteration a fractal pattern runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FractalKind {
    /// `mandel`: z ← zⁿ + p from z = p.
    Mandel,
    /// `julia <c>`: z ← zⁿ + c from z = p.
    Julia(f64, f64),
    /// `magnet 1 mandel`: z ← ((z² + p − 1) / (2z + p − 2))² from z = 0.
    Magnet1Mandel,
    /// `magnet 1 julia <c>`: the same with c for p, from z = p.
    Magnet1Julia(f64, f64),
    /// `magnet 2 mandel`: POV-Ray's second magnet formula (a ratio of cubics,
    /// squared) from z = 0.
    Magnet2Mandel,
    /// `magnet 2 julia <c>`: the same with c for p, from z = p.
    Magnet2Julia(f64, f64),
}

/// A fractal pattern's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fractal {
    /// The iteration.
    pub kind: FractalKind,
    /// `exponent` n of `mandel` and `julia` (2 to 33).
    pub exponent: u32,
    /// The most iterations (the number after the keyword).
    pub iterations: u32,
    /// `interior TYPE, FACTOR` (types 0 to 6): the value of points that never
    /// escape.
    pub interior: (u8, f64),
    /// `exterior TYPE, FACTOR` (types 0 to 8): the value of points that escape.
    pub exterior: (u8, f64),
}

impl Fractal {
    /// POV-Ray's defaults for `kind` after `iterations`: exponent 2, interior
    /// 0 with factor 1, exterior 1 (iterations taken over the most) with factor 1.
    pub fn new(kind: FractalKind, iterations: u32) -> Fractal {
        Fractal {
            kind,
            exponent: 2,
            iterations,
            interior: (0, 1.0),
            exterior: (1, 1.0),
        }
    }
}

/// `pavement`'s settings, as POV-Ray keeps them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pavement {
    /// `number_of_sides`: 3 (triangles), 4 (squares) or 6 (hexagons).
    pub sides: u8,
    /// `number_of_tiles`: cells per paving stone (1 to 6, 5 for squares, 4 for
    /// hexagons at most).
    pub tiles: u8,
    /// `pattern`: which of the pavings of that many cells.
    pub pattern: u8,
    /// `exterior`: how outer corners are shaped (0 to 2).
    pub exterior: u8,
    /// `interior`: how inner corners are shaped (0 to 2).
    pub interior: u8,
    /// `form`: how the value falls to the edges (0 to 3).
    pub form: u8,
}

impl Default for Pavement {
    fn default() -> Self {
        Pavement {
            sides: 3,
            tiles: 1,
            pattern: 1,
            exterior: 0,
            interior: 0,
            form: 0,
        }
    }
}

/// A pigment shared by patterns; two are equal when they are the same one.
#[derive(Clone, Debug)]
pub struct SharedPigment(pub Arc<Pigment>);

impl PartialEq for SharedPigment {
    fn eq(&self, o: &SharedPigment) -> bool {
        Arc::ptr_eq(&self.0, &o.0)
    }
}

/// An image read for a scene: pixels in the scene's working colour space.
#[derive(Clone, PartialEq)]
pub struct Image {
    /// The file it was read from (for messages).
    pub path: String,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major pixels, top row first: red, green, blue (the scene's working
    /// space, as POV-Ray takes image colours: linear when `assumed_gamma` is 1),
    /// and POV-Ray's transmit (1 − alpha).
    pub pixels: Vec<[f32; 4]>,
    /// The file stores radiance (HDR, OpenEXR): values may exceed 1.
    pub high_dynamic_range: bool,
}

impl std::fmt::Debug for Image {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Image({:?}, {}x{})", self.path, self.width, self.height)
    }
}

/// How `image_map` wraps its image around space (`map_type`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MapType {
    /// 0: the unit square of the x-y plane, repeated (or `once`).
    Planar,
    /// 1: longitude and latitude about the y axis (sky spheres, HDR maps).
    Spherical,
    /// 2: around the y axis, y from 0 to 1.
    Cylindrical,
    /// 5: a torus of major radius given.
    Torus(f64),
    /// 7: Debevec's light probe (angular) mapping.
    Angular,
}

/// `image_map { ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageMap {
    /// The image.
    pub image: Arc<Image>,
    /// `map_type`.
    pub map_type: MapType,
    /// `interpolate`: 0 none, 2 bilinear, 3 bicubic, 4 normalised distance.
    pub interpolate: u8,
    /// `once`: no repetition; transparent outside.
    pub once: bool,
    /// `filter all F`: added to every pixel's filter.
    pub filter_all: f64,
    /// `transmit all T`: added to every pixel's transmit.
    pub transmit_all: f64,
    /// The palette index of every pixel (row-major, top row first), for
    /// `material_map`, `image_pattern` and `bump_map`; `None` for images
    /// without a palette.
    pub indices: Option<Arc<Vec<u8>>>,
    /// `use_color` / `use_index` / `use_alpha` (image_pattern and bump_map).
    pub usage: ImageUse,
}

/// What an `image_pattern` or a `bump_map` reads of its image (POV-Ray's
/// `Use`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ImageUse {
    /// The palette index where the image has one, else the grey.
    #[default]
    Index,
    /// `use_color`: the grey of the colour.
    Color,
    /// `use_alpha` (image_pattern): the transparency.
    Alpha,
    /// `use_alpha` on an image without transparency: its red.
    Red,
}

/// `crackle`'s settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crackle {
    /// `form`: the weights of the nearest, second and third distance.
    pub form: Vec3,
    /// `metric`: the exponent of the distance (2 Euclidean, 1 Manhattan).
    pub metric: f64,
    /// `offset`: added to every distance.
    pub offset: f64,
    /// `solid`: each cell one value (the noise at its point).
    pub solid: bool,
}

impl Default for Crackle {
    fn default() -> Self {
        Crackle {
            form: Vec3::new(-1.0, 1.0, 0.0),
            metric: 2.0,
            offset: 0.0,
            solid: false,
        }
    }
}

/// A `df3` density file: POV-Ray's 3D grid of 8-, 16- or 32-bit values over
/// the unit cube `[0, 1)³`, x fastest.
#[derive(Clone, PartialEq)]
pub struct DensityFile {
    /// Where it was read from.
    pub path: String,
    /// Cells along x, y and z.
    pub size: [usize; 3],
    /// Each cell's value scaled to [0, 1].
    pub values: Vec<f32>,
    /// `interpolate`: 0 none (the cell's value), 1 trilinear, 2 tricubic.
    pub interpolate: u8,
}

impl std::fmt::Debug for DensityFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "DensityFile({:?}, {:?}, interpolate {})",
            self.path, self.size, self.interpolate
        )
    }
}

impl DensityFile {
    /// Reads a `df3` file's bytes: three big-endian 16-bit sizes, then the
    /// values, whose width (1, 2 or 4 bytes, big-endian) the file's length
    /// tells.
    pub fn parse(path: &str, bytes: &[u8], interpolate: u8) -> Result<DensityFile, String> {
        if bytes.len() < 6 {
            return Err("a df3 file starts with three 16-bit sizes; this one is shorter".into());
        }
        let dim = |i: usize| usize::from(u16::from_be_bytes([bytes[2 * i], bytes[2 * i + 1]]));
        let size = [dim(0), dim(1), dim(2)];
        let cells = size[0] * size[1] * size[2];
        let data = &bytes[6..];
        let width = match data.len() {
            n if cells > 0 && n == cells => 1,
            n if cells > 0 && n == 2 * cells => 2,
            n if cells > 0 && n == 4 * cells => 4,
            n => {
                return Err(format!(
                    "invalid density file size: {} × {} × {} cells need {}, {} or {} bytes of values, the file has {n}",
                    size[0],
                    size[1],
                    size[2],
                    cells,
                    2 * cells,
                    4 * cells
                ))
            }
        };
        let values = data
            .chunks_exact(width)
            .map(|c| match width {
                1 => f32::from(c[0]) / 255.0,
                2 => f32::from(u16::from_be_bytes([c[0], c[1]])) / 65535.0,
                _ => {
                    (f64::from(u32::from_be_bytes([c[0], c[1], c[2], c[3]])) / f64::from(u32::MAX))
                        as f32
                }
            })
            .collect();
        Ok(DensityFile {
            path: path.to_string(),
            size,
            values,
            interpolate,
        })
    }

    fn at(&self, x: usize, y: usize, z: usize) -> f64 {
        let [sx, sy, _] = self.size;
        f64::from(self.values[(z * sy + y) * sx + x])
    }

    /// The value at point `p` as POV-Ray computes it: 0 outside `[0, 1)³`;
    /// inside, the cell's value, or interpolated between cells (wrapping
    /// around at the far sides, as POV-Ray does).
    pub fn value(&self, p: Vec3) -> f64 {
        let [sx, sy, sz] = self.size;
        if sx == 0 || sy == 0 || sz == 0 {
            return 0.0;
        }
        if !(0.0..1.0).contains(&p.x) || !(0.0..1.0).contains(&p.y) || !(0.0..1.0).contains(&p.z) {
            return 0.0;
        }
        let (xx, yy, zz) = (p.x * sx as f64, p.y * sy as f64, p.z * sz as f64);
        let (x1, y1, z1) = (
            (xx as usize).min(sx - 1),
            (yy as usize).min(sy - 1),
            (zz as usize).min(sz - 1),
        );
        let d = match self.interpolate % 10 {
            0 => self.at(x1, y1, z1),
            1 => {
                let (x2, y2, z2) = ((x1 + 1) % sx, (y1 + 1) % sy, (z1 + 1) % sz);
                let (fx, fy, fz) = (xx.fract(), yy.fract(), zz.fract());
                let lerp = |a: f64, b: f64, t: f64| a * (1.0 - t) + b * t;
                let plane = |z| {
                    lerp(
                        lerp(self.at(x1, y1, z), self.at(x2, y1, z), fx),
                        lerp(self.at(x1, y2, z), self.at(x2, y2, z), fx),
                        fy,
                    )
                };
                lerp(plane(z1), plane(z2), fz)
            }
            _ => {
                // Catmull-Rom through four cells per axis, z first, then y, then x.
                let wrap = |i: isize, n: usize| if i < 0 { n - 1 } else { i as usize % n };
                let cubic = |t: f64, a: f64, b: f64, c: f64, d: f64| {
                    let (m0, m1) = ((c - a) * 0.5, (d - b) * 0.5);
                    let e = 2.0 * (b - c) + m0 + m1;
                    let f = -3.0 * (b - c) - 2.0 * m0 - m1;
                    ((e * t + f) * t + m0) * t + b
                };
                let (fx, fy, fz) = (xx.fract(), yy.fract(), zz.fract());
                let zs: [usize; 4] =
                    std::array::from_fn(|k| wrap(z1 as isize + k as isize - 1, sz));
                let mut rows = [[0.0f64; 4]; 4];
                for (i, row) in rows.iter_mut().enumerate() {
                    let ii = wrap(x1 as isize + i as isize - 1, sx);
                    for (j, v) in row.iter_mut().enumerate() {
                        let jj = wrap(y1 as isize + j as isize - 1, sy);
                        let c = |k: usize| self.at(ii, jj, zs[k]);
                        *v = cubic(fz, c(0), c(1), c(2), c(3));
                    }
                }
                let cols: [f64; 4] = std::array::from_fn(|i| {
                    cubic(fy, rows[i][0], rows[i][1], rows[i][2], rows[i][3])
                });
                cubic(fx, cols[0], cols[1], cols[2], cols[3])
            }
        };
        d.max(0.0)
    }
}

impl Pattern {
    /// True for patterns whose value selects one of a list of entries.
    pub fn is_list(&self) -> bool {
        matches!(
            self,
            Pattern::Checker
                | Pattern::Hexagon
                | Pattern::Brick { .. }
                | Pattern::Object(_)
                | Pattern::MaterialMap(_)
        )
    }

    /// True for patterns whose value depends on the surface hit (its normal or
    /// the ray), not only on the point.
    pub fn needs_hit(&self) -> bool {
        matches!(self, Pattern::Slope(_) | Pattern::Aoi)
    }
}

/// `slope`'s settings as POV-Ray 3.7 keeps them: unit directions, their
/// shares of the value, and the `low, high` ranges as `(low, high - low)`
/// (a zero width: no range).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slope {
    /// The unit slope direction (world space), or the point looked at when
    /// `point_at`.
    pub direction: Vec3,
    /// The slope's share of the value (its vector's length over the sum of
    /// both lengths; 1 with `point_at`).
    pub slope_share: f64,
    /// The slope's `(low, high - low)`.
    pub slope_range: (f64, f64),
    /// The unit altitude direction (pattern space), zero when none.
    pub altitude: Vec3,
    /// The altitude's share (1 minus the slope's; 0 without `altitude`).
    pub altitude_share: f64,
    /// The altitude's `(low, high - low)`.
    pub altitude_range: (f64, f64),
    /// `point_at`: the slope towards `direction` taken as a point.
    pub point_at: bool,
}

/// The object of an `object { }` pattern. The renderer prepares it for inside
/// tests once, on first use, and keeps that in `prepared`; two are equal when
/// they are the same object.
#[derive(Clone)]
pub struct ObjectPattern {
    /// The object, in pattern space.
    pub object: Arc<crate::Object>,
    /// The renderer's form of it (filled on first use).
    pub prepared: Arc<std::sync::OnceLock<Arc<dyn std::any::Any + Send + Sync>>>,
}

impl ObjectPattern {
    /// The pattern of `object`, not yet prepared.
    pub fn new(object: crate::Object) -> ObjectPattern {
        ObjectPattern {
            object: Arc::new(object),
            prepared: Arc::new(std::sync::OnceLock::new()),
        }
    }
}

impl PartialEq for ObjectPattern {
    fn eq(&self, o: &ObjectPattern) -> bool {
        Arc::ptr_eq(&self.object, &o.object)
    }
}

impl std::fmt::Debug for ObjectPattern {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ObjectPattern")
    }
}

/// Wave forms applied to a pattern value before the map lookup.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum WaveForm {
    /// Sawtooth (default): value as is, wrapped.
    #[default]
    Ramp,
    /// Up and down.
    Triangle,
    /// `sine_wave`.
    Sine,
    /// `scallop_wave`.
    Scallop,
    /// `cubic_wave`.
    Cubic,
    /// `poly_wave` exponent.
    Poly(f64),
}

/// What a pattern's value selects.
#[derive(Clone, Debug)]
pub enum Blend {
    /// Colour map entries `(value, colour)` in increasing order.
    ColorMap(Vec<(f64, Color)>),
    /// Pigment map entries.
    PigmentMap(Vec<(f64, Pigment)>),
    /// List-pattern entries, by index.
    List(Vec<Pigment>),
}

/// A pigment: a colour at each point.
#[derive(Clone, Debug)]
pub enum Pigment {
    /// One colour everywhere.
    Solid(Color),
    /// A pattern mapped through a blend.
    Pattern(Arc<PatternPigment>),
}

impl Default for Pigment {
    /// POV-Ray's default pigment: black.
    fn default() -> Self {
        Pigment::Solid(Color::BLACK)
    }
}

/// A patterned pigment.
#[derive(Clone, Debug)]
pub struct PatternPigment {
    /// The pattern.
    pub pattern: Pattern,
    /// What the value selects.
    pub blend: Blend,
    /// world_from_pattern (points are taken to pattern space by its inverse).
    pub transform: Transform,
    /// `frequency`.
    pub frequency: f64,
    /// `phase`.
    pub phase: f64,
    /// Wave form.
    pub wave: WaveForm,
    /// `turbulence`: how far the noise displaces points (marble, wood and agate
    /// use it in their own way).
    pub turbulence: Vec3,
    /// `octaves` of the turbulence (6).
    pub octaves: u32,
    /// `omega` (0.5).
    pub omega: f64,
    /// `lambda` (2).
    pub lambda: f64,
    /// `noise_generator` (1 original, 2 range corrected (default), 3 Perlin).
    pub noise_generator: u8,
    /// The scene's `number_of_waves` (10): how many wave sources `ripples`
    /// and `waves` sum.
    pub number_of_waves: u32,
    /// `warp { }`s and the transforms given before them, in the order a point
    /// meets them: after `transform` (the transforms given after the last
    /// warp), before the classic `turbulence`. Empty without warps.
    pub warps: Vec<Warp>,
    /// `uv_mapping`: the pattern is evaluated at the surface's `(u, v, 0)`
    /// (through its own transforms, given inside the block that asked for
    /// uv mapping; later ones no longer reach it), where a surface is known.
    pub uv_mapping: bool,
}

/// One step of a pattern's warp list (POV-Ray's `warp { }` kinds, and the
/// transforms between them).
#[derive(Clone, Debug, PartialEq)]
pub enum Warp {
    /// A transform: points are taken by its inverse.
    Transform(Transform),
    /// `warp { turbulence <t> octaves lambda omega }`.
    Turbulence {
        /// Displacement per axis.
        amount: Vec3,
        /// Octaves (6).
        octaves: u32,
        /// Omega (0.5).
        omega: f64,
        /// Lambda (2).
        lambda: f64,
    },
    /// `warp { repeat <v> offset flip }`: the space of one slab along an axis,
    /// repeated.
    Repeat {
        /// The axis (0, 1, 2).
        axis: usize,
        /// The slab's width.
        width: f64,
        /// Moved this much per slab.
        offset: Vec3,
        /// -1 on the axes every other slab is mirrored in, 1 elsewhere.
        flip: Vec3,
    },
    /// `warp { black_hole centre, radius ... }`.
    BlackHole {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f64,
        /// `strength` (1).
        strength: f64,
        /// `falloff` (2).
        falloff: f64,
        /// `inverse`: pushes instead of pulls.
        inverse: bool,
        /// `type` (0; other types do nothing, as in POV-Ray 3.7).
        kind: i32,
        /// `repeat <v>`: a black hole in every cell of this size.
        repeat: Option<Vec3>,
        /// `turbulence <v>`: each repeated centre moved at random up to this.
        uncertainty: Option<Vec3>,
    },
    /// `warp { cylindrical orientation dist_exp }`.
    Cylindrical {
        /// Orientation (z).
        orientation: Vec3,
        /// `dist_exp` (0).
        dist_exp: f64,
    },
    /// `warp { spherical orientation dist_exp }`.
    Spherical {
        /// Orientation (z).
        orientation: Vec3,
        /// `dist_exp` (0).
        dist_exp: f64,
    },
    /// `warp { toroidal orientation dist_exp major_radius }`.
    Toroidal {
        /// Orientation (z).
        orientation: Vec3,
        /// `dist_exp` (0).
        dist_exp: f64,
        /// `major_radius` (1).
        major_radius: f64,
    },
    /// `warp { planar [orientation, offset] }`.
    Planar {
        /// Orientation (z).
        orientation: Vec3,
        /// Offset (0).
        offset: f64,
    },
    /// `warp { cubic }`: the six faces of a cube unfolded.
    Cubic,
}

impl PatternPigment {
    /// `pattern` through `blend` with POV-Ray's defaults: no transformation,
    /// frequency 1, phase 0, a ramp wave, no turbulence (octaves 6, omega
    /// 0.5, lambda 2), the range-corrected noise generator.
    pub fn new(pattern: Pattern, blend: Blend) -> PatternPigment {
        PatternPigment {
            pattern,
            blend,
            transform: Transform::IDENTITY,
            frequency: 1.0,
            phase: 0.0,
            wave: WaveForm::Ramp,
            turbulence: Vec3::ZERO,
            octaves: 6,
            omega: 0.5,
            lambda: 2.0,
            noise_generator: 2,
            number_of_waves: 10,
            warps: Vec::new(),
            uv_mapping: false,
        }
    }
}

/// `reflection { ... }` and the plain `reflection` value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reflection {
    /// Reflection at normal incidence (or the only value).
    pub min: Vec3,
    /// Reflection at grazing incidence.
    pub max: Vec3,
    /// Use Fresnel's formula between min and max.
    pub fresnel: bool,
    /// Falloff exponent of the angular variation.
    pub falloff: f64,
    /// Brightness exponent.
    pub exponent: f64,
    /// Tint reflection by the pigment (`metallic` amount).
    pub metallic: f64,
}

impl Default for Reflection {
    fn default() -> Self {
        Reflection {
            min: Vec3::ZERO,
            max: Vec3::ZERO,
            fresnel: false,
            falloff: 1.0,
            exponent: 1.0,
            metallic: 0.0,
        }
    }
}

impl Reflection {
    /// True when this finish reflects at all.
    pub fn is_zero(&self) -> bool {
        self.min == Vec3::ZERO && self.max == Vec3::ZERO
    }
}

/// `finish { ... }`, with POV-Ray 3.7's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finish {
    /// Ambient colour (0.1).
    pub ambient: Vec3,
    /// Emission colour (0).
    pub emission: Vec3,
    /// Diffuse coefficient (0.6).
    pub diffuse: f64,
    /// Brilliance exponent (1).
    pub brilliance: f64,
    /// Phong highlight amount (0).
    pub phong: f64,
    /// Phong exponent (40).
    pub phong_size: f64,
    /// Blinn specular amount (0).
    pub specular: f64,
    /// Specular roughness (0.05): exponent 1/roughness.
    pub roughness: f64,
    /// Metallic highlight tint (0..1).
    pub metallic: f64,
    /// Reflection.
    pub reflection: Reflection,
    /// `conserve_energy`.
    pub conserve_energy: bool,
    /// `crand` (accepted, not used).
    pub crand: f64,
}

impl Default for Finish {
    fn default() -> Self {
        Finish {
            ambient: Vec3::splat(0.1),
            emission: Vec3::ZERO,
            diffuse: 0.6,
            brilliance: 1.0,
            phong: 0.0,
            phong_size: 40.0,
            specular: 0.0,
            roughness: 0.05,
            metallic: 0.0,
            reflection: Reflection::default(),
            conserve_energy: false,
            crand: 0.0,
        }
    }
}

/// How a `normal { }` turns the surface normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NormalKind {
    /// `bumps`: by vector noise.
    Bumps,
    /// `dents`: by vector noise, weighted by noise cubed.
    Dents,
    /// `wrinkles`: by ten octaves of folded vector noise.
    Wrinkles,
    /// `ripples`: rings around the wave sources.
    Ripples,
    /// `waves`: rings with a frequency per source.
    Waves,
    /// Any value pattern: by its slope (sampled around the point).
    Slope,
    /// `quilted`: the offset from each unit cube's centre, scaled by its cubic.
    Quilted,
    /// `average`: the weighted mean of its `normal_map`'s perturbed normals.
    Average,
    /// `bump_map`: the normal of the height image (the pattern's
    /// [`Pattern::ImagePattern`]) at the point, scaled by `bump_size`.
    BumpMap,
    /// `facets`: POV-Ray's faceted normal (the pattern's [`Pattern::Facets`]).
    Facets,
    /// No pattern given yet (`#default { normal { bump_size 2 } }`): leaves the
    /// normal as it is.
    None,
}

/// The map of a `normal { }`.
#[derive(Clone, Debug, Default)]
pub enum NormalMap {
    /// None: the pattern perturbs by its own kind.
    #[default]
    None,
    /// `normal_map { [v NORMAL] }` in increasing value (or the weights of an
    /// `average`, or a list pattern's normals by index): the normals that the
    /// pattern's value blends (shared: copies of a normal share its map, as
    /// in POV-Ray).
    Normals(Arc<Vec<(f64, Normal)>>),
    /// `slope_map { [v <height, slope>] }` in increasing value: the height
    /// whose slope a slope pattern's normal follows.
    Slope(Vec<(f64, [f64; 2])>),
}

/// `normal { PATTERN [amount] ... }`.
#[derive(Clone, Debug)]
pub struct Normal {
    /// How it perturbs.
    pub kind: NormalKind,
    /// The pattern, its transform, turbulence and wave (its blend is unused).
    pub pattern: PatternPigment,
    /// Strength (`bumps 0.5`, `bump_size`; 0.5 by default).
    pub amount: f64,
    /// Sampling distance of the slope (`accuracy`, 0.02).
    pub accuracy: f64,
    /// `normal_map`, `slope_map` or a list pattern's normals.
    pub map: NormalMap,
}

/// A texture: pigment, normal and finish, possibly layered (`layers[0]` is the bottom).
#[derive(Clone, Debug, Default)]
pub struct Texture {
    /// The pigment.
    pub pigment: Pigment,
    /// The normal perturbation, if any.
    pub normal: Option<Arc<Normal>>,
    /// The finish.
    pub finish: Finish,
    /// Further layers on top of this one (POV-Ray's layered textures).
    pub layers: Vec<Texture>,
    /// A patterned texture (`texture_map`, `checker`/`hexagon`/`brick` of
    /// textures, `tiles`): the textures it blends; the fields above are then unused.
    pub pattern: Option<Arc<TexturePattern>>,
}

/// The pattern of a patterned texture and its textures.
#[derive(Clone, Debug)]
pub struct TexturePattern {
    /// The pattern with its transforms, warps and wave (its blend is unused).
    pub pattern: PatternPigment,
    /// `(value, texture)` of a `texture_map` in increasing value; for list
    /// patterns the textures by index (their values unused).
    pub entries: Vec<(f64, Texture)>,
    /// A blob's component textures (the pattern then unused): entry 0 is the
    /// blob's own texture, entry `i + 1` its `textures[i]`, each weighted by
    /// the magnitude of the fields of the components that wear it, over
    /// their sum (POV-Ray's `Blob::Determine_Textures`).
    pub blob: Option<Arc<crate::BlobData>>,
}

/// POV-Ray's `media { ... }`: a participating medium. Coefficients are per
/// unit length (world units⁻¹), per colour channel, scaled by the density.
#[derive(Clone, Debug)]
pub struct Media {
    /// `absorption`: light absorbed.
    pub absorption: Vec3,
    /// `emission`: light emitted (radiance per unit length).
    pub emission: Vec3,
    /// `scattering { type, colour }`: light scattered.
    pub scattering: Vec3,
    /// Scattering type: 1 isotropic, 2 Mie hazy, 3 Mie murky, 4 Rayleigh, 5
    /// Henyey-Greenstein.
    pub scattering_type: u32,
    /// `eccentricity` of Henyey-Greenstein (0).
    pub eccentricity: f64,
    /// `extinction`: how much scattering takes from the light passing (1).
    pub extinction: f64,
    /// `method` (3: adaptive).
    pub method: u32,
    /// `intervals` (1).
    pub intervals: u32,
    /// `samples min, max` (method 3 uses the first).
    pub samples_min: u32,
    /// See `samples_min`.
    pub samples_max: u32,
    /// `confidence` (0.9), `variance` (1/128), `ratio` (0.9): methods 1 and 2.
    pub confidence: f64,
    /// See `confidence`.
    pub variance: f64,
    /// See `confidence`.
    pub ratio: f64,
    /// `jitter` (0).
    pub jitter: f64,
    /// `aa_level` (3) and `aa_threshold` (0.1) of method 3.
    pub aa_level: u32,
    /// See `aa_level`.
    pub aa_threshold: f64,
    /// `density { }` blocks, multiplied (each a pigment whose colour scales
    /// the coefficients per channel; none: 1 everywhere).
    pub density: Vec<Pigment>,
    /// world_from_media of the media's own transformations (the object's are
    /// applied on top).
    pub transform: Transform,
}

impl Default for Media {
    fn default() -> Self {
        Media {
            absorption: Vec3::ZERO,
            emission: Vec3::ZERO,
            scattering: Vec3::ZERO,
            scattering_type: 1,
            eccentricity: 0.0,
            extinction: 1.0,
            method: 3,
            intervals: 1,
            samples_min: 10,
            samples_max: 10,
            confidence: 0.9,
            variance: 1.0 / 128.0,
            ratio: 0.9,
            jitter: 0.0,
            aa_level: 3,
            aa_threshold: 0.1,
            density: Vec::new(),
            transform: Transform::IDENTITY,
        }
    }
}

/// `interior { ... }`.
#[derive(Clone, Debug)]
pub struct Interior {
    /// Index of refraction (1).
    pub ior: f64,
    /// Distance at which light is attenuated to half (0: none).
    pub fade_distance: f64,
    /// Exponent of the fading (0: none).
    pub fade_power: f64,
    /// Colour light fades to.
    pub fade_color: Vec3,
    /// `dispersion` (accepted).
    pub dispersion: f64,
    /// `caustics` (accepted).
    pub caustics: f64,
    /// `media { }` blocks (shared; empty: none).
    pub media: Arc<Vec<Media>>,
}

impl PartialEq for Interior {
    /// The same values and the same media (shared, compared by address).
    fn eq(&self, o: &Interior) -> bool {
        self.ior == o.ior
            && self.fade_distance == o.fade_distance
            && self.fade_power == o.fade_power
            && self.fade_color == o.fade_color
            && self.dispersion == o.dispersion
            && self.caustics == o.caustics
            && Arc::ptr_eq(&self.media, &o.media)
    }
}

impl Default for Interior {
    fn default() -> Self {
        Interior {
            ior: 1.0,
            fade_distance: 0.0,
            fade_power: 0.0,
            fade_color: Vec3::ZERO,
            dispersion: 1.0,
            caustics: 0.0,
            media: Arc::new(Vec::new()),
        }
    }
}

/// Apply `t` after a texture's own transforms (its pattern moves with `t`).
pub fn transform_texture(tex: &mut Texture, t: &Transform) {
    if let Some(tp) = &mut tex.pattern {
        let tp = Arc::make_mut(tp);
        if !tp.pattern.uv_mapping {
            tp.pattern.transform = tp.pattern.transform.then(t);
        }
        for (_, e) in &mut tp.entries {
            transform_texture(e, t);
        }
    }
    transform_pigment(&mut tex.pigment, t);
    transform_normal(&mut tex.normal, t);
    for l in &mut tex.layers {
        transform_texture(l, t);
    }
}

/// Apply `t` to a pigment's patterns (not to uv-mapped ones, closed to the
/// transforms given outside the block that mapped them).
pub fn transform_pigment(p: &mut Pigment, t: &Transform) {
    if let Pigment::Pattern(pp) = p {
        if pp.uv_mapping {
            return;
        }
        let pp = Arc::make_mut(pp);
        pp.transform = pp.transform.then(t);
        match &mut pp.blend {
            Blend::PigmentMap(m) => m.iter_mut().for_each(|(_, p)| transform_pigment(p, t)),
            Blend::List(l) => l.iter_mut().for_each(|p| transform_pigment(p, t)),
            Blend::ColorMap(_) => {}
        }
    }
}

/// Apply `t` to a normal's pattern.
pub fn transform_normal(normal: &mut Option<Arc<Normal>>, t: &Transform) {
    if let Some(n) = normal {
        if n.pattern.uv_mapping {
            return;
        }
        let n = Arc::make_mut(n);
        n.pattern.transform = n.pattern.transform.then(t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 × 1 × 1 file of 8-bit values: each cell's value, trilinear
    /// interpolation between them (wrapping at the far side, as POV-Ray
    /// does), 0 outside the unit cube; 16-bit values by the file's length;
    /// a file of the wrong length is refused.
    #[test]
    fn a_density_file_gives_its_cells_values() {
        let df = DensityFile::parse("t.df3", &[0, 2, 0, 1, 0, 1, 0, 255], 0).unwrap();
        assert_eq!(df.size, [2, 1, 1]);
        assert_eq!(df.value(Vec3::new(0.25, 0.5, 0.5)), 0.0);
        assert_eq!(df.value(Vec3::new(0.75, 0.5, 0.5)), 1.0);
        assert_eq!(df.value(Vec3::new(1.25, 0.5, 0.5)), 0.0);
        let lin = DensityFile::parse("t.df3", &[0, 2, 0, 1, 0, 1, 0, 255], 1).unwrap();
        // A quarter of the way from cell 0 to cell 1.
        assert!((lin.value(Vec3::new(0.125, 0.0, 0.0)) - 0.25).abs() < 1e-6);
        // From cell 1 on towards cell 0 again (wrapped).
        assert!((lin.value(Vec3::new(0.625, 0.0, 0.0)) - 0.75).abs() < 1e-6);
        let wide = DensityFile::parse("t.df3", &[0, 1, 0, 1, 0, 1, 0x80, 0x00], 0).unwrap();
        assert!((wide.value(Vec3::new(0.5, 0.5, 0.5)) - 32768.0 / 65535.0).abs() < 1e-6);
        assert!(DensityFile::parse("t.df3", &[0, 2, 0, 2, 0, 2, 1, 2, 3], 0).is_err());
        assert!(DensityFile::parse("t.df3", &[0, 2], 0).is_err());
    }
}
