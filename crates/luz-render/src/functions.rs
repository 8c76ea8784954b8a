//! The renderer's side of compiled functions (`luz_scene::func`): what a
//! program asks of its host — functions.inc's internal functions
//! ([`crate::func_internal`]), a pattern's value and a pigment's colour.

use luz_math::Vec3;
use luz_scene::func::Host;
use luz_scene::{Color, PatternPigment, Pigment};

/// The host every program runs with in the renderer (and, through the CLI, in
/// the parser's parse-time calls).
#[derive(Debug, Default, Clone, Copy)]
pub struct Functions;

impl Host for Functions {
    #[inline]
    fn internal(&self, id: usize, args: &[f64]) -> f64 {
        crate::func_internal::internal(id, args)
    }

    fn pattern(&self, pattern: &PatternPigment, p: Vec3) -> f64 {
        crate::texture::pattern_value(pattern, p)
    }

    fn pigment(&self, pigment: &Pigment, p: Vec3) -> Color {
        crate::texture::eval_pigment(pigment, p)
    }

    fn vturbulence(&self, lambda: f64, omega: f64, octaves: u32, p: Vec3) -> Vec3 {
        crate::noise::dturbulence(
            p,
            &crate::noise::Turb {
                octaves,
                omega,
                lambda,
            },
        )
    }
}
