//! Values of the scene language: numbers (floats, vectors of 2 to 5 components,
//! colours), strings, arrays, and declared scene items of every kind.

use std::rc::Rc;

use luz_math::{Transform, Vec3};
use luz_scene::{Color, Finish, Interior, Pigment, Texture};

use crate::function::Function;
use crate::objects::PovObject;
use crate::source::Span;

/// A float (`dim == 1`), a vector (`dim` 2 to 5) or a colour (`color`, 5 components rgbft).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num {
    /// Components; unused ones are 0.
    pub c: [f64; 5],
    /// Number of components.
    pub dim: u8,
    /// True for colours.
    pub color: bool,
}

impl Num {
    /// A float.
    pub fn float(v: f64) -> Num {
        Num {
            c: [v, 0.0, 0.0, 0.0, 0.0],
            dim: 1,
            color: false,
        }
    }
    /// A 3-vector.
    pub fn vec3(v: Vec3) -> Num {
        Num {
            c: [v.x, v.y, v.z, 0.0, 0.0],
            dim: 3,
            color: false,
        }
    }
    /// A colour.
    pub fn color(c: Color) -> Num {
        Num {
            c: [c.rgb.x, c.rgb.y, c.rgb.z, c.filter, c.transmit],
            dim: 5,
            color: true,
        }
    }
    /// The first three components (a float fills all three).
    pub fn to_vec3(&self) -> Vec3 {
        if self.dim == 1 {
            Vec3::splat(self.c[0])
        } else {
            Vec3::new(self.c[0], self.c[1], self.c[2])
        }
    }
    /// As a colour: floats fill rgb, vectors give their components.
    pub fn to_color(&self) -> Color {
        if self.dim == 1 {
            Color::rgb(Vec3::splat(self.c[0]))
        } else {
            Color {
                rgb: Vec3::new(self.c[0], self.c[1], self.c[2]),
                filter: self.c[3],
                transmit: self.c[4],
            }
        }
    }
    /// Promote to `dim` components (floats are repeated, vectors padded with 0).
    pub fn promote(&self, dim: u8) -> Num {
        let mut r = *self;
        if self.dim == 1 {
            for i in 1..dim as usize {
                r.c[i] = self.c[0];
            }
        }
        r.dim = dim.max(self.dim);
        r
    }
}

/// A `#macro` definition.
#[derive(Debug)]
pub struct MacroDef {
    /// Its name.
    pub name: Rc<str>,
    /// Parameter names, and whether each is `optional`.
    pub params: Vec<(Rc<str>, bool)>,
    /// Tokens of the file that holds it.
    pub tokens: Rc<Vec<crate::lexer::Token>>,
    /// Index of the first body token.
    pub body: usize,
    /// Where it was defined.
    pub span: Span,
}

/// An array value (`array[N][M] { ... }`), elements in row-major order.
#[derive(Clone, Debug)]
pub struct ArrayValue {
    /// Sizes of each dimension.
    pub dims: Vec<usize>,
    /// Elements; `None` is an uninitialised element.
    pub items: Vec<Option<Value>>,
}

/// A scene-language value.
#[derive(Clone, Debug)]
pub enum Value {
    /// Float, vector or colour.
    Num(Num),
    /// A string.
    Str(Rc<str>),
    /// An array.
    Array(Rc<ArrayValue>),
    /// An object (or light source).
    Object(Rc<PovObject>),
    /// A texture (possibly layered).
    Texture(Rc<Texture>),
    /// A pigment.
    Pigment(Rc<Pigment>),
    /// A finish.
    Finish(Rc<Finish>),
    /// An interior.
    Interior(Rc<Interior>),
    /// A participating medium.
    Media(Rc<luz_scene::Media>),
    /// A material: texture and interior.
    Material(Rc<(Option<Texture>, Option<Interior>)>),
    /// A colour map.
    ColorMap(Rc<Vec<(f64, Color)>>),
    /// A pigment map.
    PigmentMap(Rc<Vec<(f64, Pigment)>>),
    /// A normal.
    Normal(Rc<luz_scene::Normal>),
    /// A normal map.
    NormalMap(std::sync::Arc<Vec<(f64, luz_scene::Normal)>>),
    /// A slope map: `(value, [height, slope])`.
    SlopeMap(Rc<Vec<(f64, [f64; 2])>>),
    /// A camera.
    Camera(Rc<crate::scene::CameraBuilder>),
    /// A transform.
    Transform(Box<Transform>),
    /// A user function.
    Function(Rc<Function>),
    /// A spline (points by parameter).
    Spline(Rc<crate::function::Spline>),
    /// A macro.
    Macro(Rc<MacroDef>),
    /// A sky sphere.
    SkySphere(Rc<luz_scene::SkySphere>),
    /// Items luz parses but does not render yet (normal, media, fog, ...): the kind's keyword.
    Opaque(Rc<str>),
}

impl Value {
    /// The kind's name, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Num(n) if n.color => "colour",
            Value::Num(n) if n.dim == 1 => "float",
            Value::Num(_) => "vector",
            Value::Str(_) => "string",
            Value::Array(_) => "array",
            Value::Object(_) => "object",
            Value::Texture(_) => "texture",
            Value::Pigment(_) => "pigment",
            Value::Finish(_) => "finish",
            Value::Interior(_) => "interior",
            Value::Media(_) => "media",
            Value::Material(_) => "material",
            Value::ColorMap(_) => "colour map",
            Value::PigmentMap(_) => "pigment map",
            Value::Normal(_) => "normal",
            Value::NormalMap(_) => "normal map",
            Value::SlopeMap(_) => "slope map",
            Value::Camera(_) => "camera",
            Value::Transform(_) => "transform",
            Value::Function(_) => "function",
            Value::Spline(_) => "spline",
            Value::Macro(_) => "macro",
            Value::SkySphere(_) => "sky_sphere",
            Value::Opaque(_) => "item",
        }
    }
}
