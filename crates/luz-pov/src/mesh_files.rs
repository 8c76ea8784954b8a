//! Mesh files, read fast enough for meshes of millions of triangles:
//!
//! - Wavefront OBJ: `v`, `vn`, `vt` and `f` lines (faces of any size fanned into triangles,
//!   entries `v`, `v/t`, `v/t/n`, `v//n`, negative indices relative to the end); other lines
//!   (groups, materials, lines, points) are read past.
//! - PLY (ascii, binary little and big endian): the `vertex` element's `x y z`, optional
//!   `nx ny nz` and uvs, the `face` element's `vertex_indices` lists fanned into triangles;
//!   every other property and element is skipped.

use std::path::Path;

use luz_math::Vec3;
use luz_scene::MeshData;

/// A mesh file's triangles, the reader picked by the extension (`.ply`: PLY, else OBJ).
pub fn read_mesh_file(path: &Path) -> Result<MeshData, String> {
    let is_ply = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ply"));
    if is_ply {
        read_ply(path)
    } else {
        read_obj(path)
    }
}

/// Append `from`'s triangles (and their normals, uvs and textures) to `into`, shifting the
/// indices. `normal_indices` stays one per triangle, `uv_indices` empty or one per triangle.
pub fn append_mesh(into: &mut MeshData, from: MeshData) {
    let nt = into.triangles.len();
    let (bv, bn, buv, btex) = (
        into.vertices.len() as u32,
        into.normals.len() as u32,
        into.uvs.len() as u32,
        into.textures.len() as u32,
    );
    into.normal_indices.resize(nt, None);
    into.triangle_textures.resize(nt, None);
    let from_uvs = !from.uv_indices.is_empty();
    if from_uvs || !into.uv_indices.is_empty() {
        into.uv_indices.resize(nt, None);
    }
    into.vertices.extend(from.vertices);
    into.normals.extend(from.normals);
    into.uvs.extend(from.uvs);
    into.textures.extend(from.textures);
    let shift = |t: [u32; 3], b: u32| t.map(|i| i + b);
    for (k, t) in from.triangles.iter().enumerate() {
        into.triangles.push(shift(*t, bv));
        let n = from.normal_indices.get(k).copied().flatten();
        into.normal_indices.push(n.map(|n| shift(n, bn)));
        let tex = from.triangle_textures.get(k).copied().flatten();
        into.triangle_textures.push(tex.map(|i| i + btex));
        if !into.uv_indices.is_empty() || from_uvs {
            let uv = from.uv_indices.get(k).copied().flatten();
            into.uv_indices.push(uv.map(|uv| shift(uv, buv)));
        }
    }
}

// ----- OBJ ---------------------------------------------------------------------------------

/// An OBJ file's triangles, or an error with the line number.
pub fn read_obj(path: &Path) -> Result<MeshData, String> {
    let bytes = crate::read_within_budget(path, 8)?;
    parse_obj(&bytes).map_err(|(line, m)| format!("{}:{line}: {m}", path.display()))
}

/// No uv or normal index at a face corner.
const NONE: u32 = u32::MAX;

/// Parse OBJ text; errors carry a 1-based line number.
pub fn parse_obj(bytes: &[u8]) -> Result<MeshData, (usize, String)> {
    let mut m = MeshData::default();
    // The corners of the face being read: position, uv and normal indices (`NONE` if absent).
    let mut face: Vec<[u32; 3]> = Vec::with_capacity(16);
    // A face with uvs was seen: from then on `uv_indices` has one entry per triangle.
    let mut any_uv = false;
    for (n, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = trim(line);
        if !matches!(line.first(), Some(b'v' | b'f')) {
            continue;
        }
        let end = line
            .iter()
            .position(|&b| b == b' ' || b == b'\t')
            .unwrap_or(line.len());
        let (keyword, rest) = line.split_at(end);
        let err = |m: String| (n + 1, m);
        match keyword {
            b"v" | b"vn" => {
                let mut it = fields(rest);
                let mut v = [0.0f64; 3];
                for c in &mut v {
                    let f = it.next().ok_or_else(|| {
                        err(if keyword == b"v" {
                            "a vertex needs three coordinates".into()
                        } else {
                            "a normal (vn) needs three coordinates".into()
                        })
                    })?;
                    *c = parse_f64(f).ok_or_else(|| err(bad_number(f)))?;
                }
                let v = Vec3::new(v[0], v[1], v[2]);
                if keyword == b"v" {
                    m.vertices.push(v);
                } else {
                    m.normals.push(v);
                }
            }
            b"vt" => {
                // `vt u [v [w]]`: v is 0 when left out, w is not used.
                let mut it = fields(rest);
                let f = it
                    .next()
                    .ok_or_else(|| err("a texture coordinate (vt) needs a number".into()))?;
                let u = parse_f64(f).ok_or_else(|| err(bad_number(f)))?;
                let v = match it.next() {
                    Some(f) => parse_f64(f).ok_or_else(|| err(bad_number(f)))?,
                    None => 0.0,
                };
                m.uvs.push([u, v]);
            }
            b"f" => {
                face.clear();
                let counts = [m.vertices.len(), m.uvs.len(), m.normals.len()];
                for f in fields(rest) {
                    face.push(face_corner(f, counts).map_err(err)?);
                }
                if face.len() < 3 {
                    return Err(err("a face needs at least three vertices".into()));
                }
                let has_uv = face.iter().all(|c| c[1] != NONE);
                let has_n = face.iter().all(|c| c[2] != NONE);
                if has_uv && !any_uv {
                    // The first face with uvs: the triangles before it have none.
                    any_uv = true;
                    m.uv_indices.resize(m.triangles.len(), None);
                }
                let c0 = face[0];
                for w in face[1..].windows(2) {
                    let (a, b) = (w[0], w[1]);
                    m.triangles.push([c0[0], a[0], b[0]]);
                    m.normal_indices.push(has_n.then_some([c0[2], a[2], b[2]]));
                    if any_uv {
                        m.uv_indices.push(has_uv.then_some([c0[1], a[1], b[1]]));
                    }
                }
            }
            _ => {}
        }
    }
    m.triangle_textures = vec![None; m.triangles.len()];
    Ok(m)
}

/// One face entry, `v`, `v/t`, `v/t/n` or `v//n`, resolved against the counts of positions,
/// uvs and normals read so far (`[v, t, n]`, `NONE` where not given).
fn face_corner(f: &[u8], counts: [usize; 3]) -> Result<[u32; 3], String> {
    let mut out = [NONE; 3];
    for (k, part) in f.split(|&b| b == b'/').enumerate() {
        if k == 3 {
            return Err(format!(
                "bad face entry `{}` (v, v/t, v/t/n or v//n)",
                String::from_utf8_lossy(f)
            ));
        }
        // An empty uv or normal field (`1//3`, `1/2/`) is absent; a position is required.
        if !part.is_empty() || k == 0 {
            let i = parse_i64(part)
                .ok_or_else(|| format!("bad face index `{}`", String::from_utf8_lossy(f)))?;
            let count = counts[k] as i64;
            let r = if i < 0 { count + i } else { i - 1 };
            if r < 0 || r >= count {
                let what = ["vertices", "texture coordinates (vt)", "normals (vn)"][k];
                return Err(format!(
                    "face index {i} is outside the {count} {what} so far"
                ));
            }
            out[k] = r as u32;
        }
    }
    Ok(out)
}

fn bad_number(f: &[u8]) -> String {
    let text = String::from_utf8_lossy(f);
    if text.parse::<f64>().is_ok_and(|v| !v.is_finite()) {
        format!("`{text}` is not a finite number")
    } else {
        format!("bad number `{text}`")
    }
}

fn trim(mut s: &[u8]) -> &[u8] {
    while let [b' ' | b'\t' | b'\r', rest @ ..] = s {
        s = rest;
    }
    while let [rest @ .., b' ' | b'\t' | b'\r'] = s {
        s = rest;
    }
    s
}

fn fields(s: &[u8]) -> impl Iterator<Item = &[u8]> {
    s.split(|&b| b == b' ' || b == b'\t')
        .filter(|f| !f.is_empty())
}

/// A finite number (`nan`, `inf` and overflowing values are refused).
fn parse_f64(f: &[u8]) -> Option<f64> {
    let v: f64 = std::str::from_utf8(f).ok()?.parse().ok()?;
    v.is_finite().then_some(v)
}

fn parse_i64(f: &[u8]) -> Option<i64> {
    let (neg, digits) = match f {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, f),
    };
    if digits.is_empty() {
        return None;
    }
    let mut v: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        v = v.checked_mul(10)?.checked_add((d - b'0') as i64)?;
    }
    Some(if neg { -v } else { v })
}

// ----- PLY ---------------------------------------------------------------------------------

/// A PLY file's triangles, or an error.
pub fn read_ply(path: &Path) -> Result<MeshData, String> {
    let bytes = crate::read_within_budget(path, 8)?;
    parse_ply(&bytes).map_err(|m| format!("{}: {m}", path.display()))
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_int(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Clone, Copy, Debug)]
enum PropType {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    ty: PropType,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Format {
    Ascii,
    LittleEndian,
    BigEndian,
}

/// What a vertex property is used for.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    /// Into slot 0..8 of a vertex: x y z nx ny nz u v.
    Slot(usize),
    Skip,
}

/// Parse a PLY file (ascii or binary); errors say where the file went wrong.
pub fn parse_ply(bytes: &[u8]) -> Result<MeshData, String> {
    let (format, elements, data_start, data_line) = parse_ply_header(bytes)?;
    let nverts = elements
        .iter()
        .find(|e| e.name == "vertex")
        .map_or(0, |e| e.count);
    let mut m = MeshData::default();
    let mut r = Reader {
        bytes,
        pos: data_start,
        format,
        line: data_line,
    };
    let mut seen_vertex = false;
    let mut seen_face = false;
    let mut has_normals = false;
    let mut has_uvs = false;
    let mut face: Vec<u32> = Vec::with_capacity(16);
    for e in &elements {
        if e.props.is_empty() {
            continue;
        }
        let fail = |i: u64, err: ReadError, r: &Reader| match err {
            ReadError::Eof => format!(
                "the file ends early, in element `{}` {} of {}",
                e.name,
                i + 1,
                e.count
            ),
            ReadError::Bad(what) => format!(
                "{what} in element `{}` {} of {}{}",
                e.name,
                i + 1,
                e.count,
                r.where_()
            ),
        };
        let is_vertex = e.name == "vertex" && !seen_vertex;
        let is_face = e.name == "face" && !seen_face;
        if is_vertex {
            seen_vertex = true;
            let find = |n: &str| {
                e.props
                    .iter()
                    .position(|p| p.name == n && matches!(p.ty, PropType::Scalar(_)))
            };
            let mut roles = vec![Role::Skip; e.props.len()];
            let mut set = |names: &[&str], first_slot: usize| -> bool {
                let found: Vec<Option<usize>> = names.iter().map(|n| find(n)).collect();
                if found.iter().all(|f| f.is_some()) {
                    for (k, f) in found.iter().enumerate() {
                        roles[f.unwrap()] = Role::Slot(first_slot + k);
                    }
                    true
                } else {
                    false
                }
            };
            if !set(&["x", "y", "z"], 0) {
                return Err("the PLY vertex element has no x, y and z properties".into());
            }
            has_normals = set(&["nx", "ny", "nz"], 3);
            has_uvs = [
                ["s", "t"],
                ["u", "v"],
                ["texture_u", "texture_v"],
                ["texture_s", "texture_t"],
            ]
            .iter()
            .any(|names| set(names, 6));
            let room = r.room_for(e);
            m.vertices.reserve(room);
            if has_normals {
                m.normals.reserve(room);
            }
            if has_uvs {
                m.uvs.reserve(room);
            }
            let mut v = [0.0f64; 8];
            for i in 0..e.count {
                for (p, role) in e.props.iter().zip(&roles) {
                    match (p.ty, role) {
                        (PropType::Scalar(s), Role::Slot(k)) => {
                            v[*k] = r.read(s).map_err(|x| fail(i, x, &r))?;
                        }
                        _ => r.skip(p.ty).map_err(|x| fail(i, x, &r))?,
                    }
                }
                if v.iter().any(|c| !c.is_finite()) {
                    return Err(format!(
                        "element `{}` {} of {} has a coordinate that is not a finite number",
                        e.name,
                        i + 1,
                        e.count
                    ));
                }
                m.vertices.push(Vec3::new(v[0], v[1], v[2]));
                if has_normals {
                    m.normals.push(Vec3::new(v[3], v[4], v[5]));
                }
                if has_uvs {
                    m.uvs.push([v[6], v[7]]);
                }
            }
        } else if is_face {
            seen_face = true;
            let Some(list) = e.props.iter().position(|p| {
                (p.name == "vertex_indices" || p.name == "vertex_index")
                    && matches!(p.ty, PropType::List { .. })
            }) else {
                return Err("the PLY face element has no vertex_indices list".into());
            };
            m.triangles.reserve(r.room_for(e));
            for i in 0..e.count {
                for (k, p) in e.props.iter().enumerate() {
                    let PropType::List { count, item } = p.ty else {
                        r.skip(p.ty).map_err(|x| fail(i, x, &r))?;
                        continue;
                    };
                    if k != list {
                        r.skip(p.ty).map_err(|x| fail(i, x, &r))?;
                        continue;
                    }
                    let n = r.read_count(count).map_err(|x| fail(i, x, &r))?;
                    face.clear();
                    for _ in 0..n {
                        let x = r.read(item).map_err(|x| fail(i, x, &r))?;
                        if !(x >= 0.0 && x < nverts as f64 && x.fract() == 0.0) {
                            return Err(format!(
                                "face {} of {} has vertex index {x}, outside the {nverts} vertices{}",
                                i + 1,
                                e.count,
                                r.where_()
                            ));
                        }
                        face.push(x as u32);
                    }
                    // Faces of fewer than three vertices have no area: left out.
                    for w in face.windows(2).skip(1) {
                        m.triangles.push([face[0], w[0], w[1]]);
                    }
                }
            }
        } else {
            for i in 0..e.count {
                for p in &e.props {
                    r.skip(p.ty).map_err(|x| fail(i, x, &r))?;
                }
            }
        }
    }
    let nt = m.triangles.len();
    m.normal_indices = if has_normals {
        m.triangles.iter().map(|t| Some(*t)).collect()
    } else {
        vec![None; nt]
    };
    if has_uvs {
        m.uv_indices = m.triangles.iter().map(|t| Some(*t)).collect();
    }
    m.triangle_textures = vec![None; nt];
    Ok(m)
}

/// The format, the elements, where the data starts and its first line number.
fn parse_ply_header(bytes: &[u8]) -> Result<(Format, Vec<Element>, usize, usize), String> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let Some(nl) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err(if line_no == 0 {
                "not a PLY file (no `ply` line)".into()
            } else {
                "the PLY header has no end_header line (truncated?)".into()
            });
        };
        let raw = &bytes[pos..pos + nl];
        pos += nl + 1;
        line_no += 1;
        let line = String::from_utf8_lossy(trim(raw));
        let words: Vec<&str> = line.split_ascii_whitespace().collect();
        let bad = || format!("bad PLY header line {line_no}: `{line}`");
        if line_no == 1 {
            if words != ["ply"] {
                return Err("not a PLY file (it does not start with a `ply` line)".into());
            }
            continue;
        }
        match words.as_slice() {
            [] | ["comment", ..] | ["obj_info", ..] => {}
            ["format", f, version] => {
                if !version.starts_with('1') {
                    return Err(format!(
                        "PLY format version {version} is not supported (1.0 is)"
                    ));
                }
                format = Some(match *f {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::LittleEndian,
                    "binary_big_endian" => Format::BigEndian,
                    _ => return Err(format!("unknown PLY format `{f}` (line {line_no})")),
                });
            }
            ["element", name, count] => {
                let count = count.parse::<u64>().map_err(|_| bad())?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            ["property", rest @ ..] => {
                let Some(e) = elements.last_mut() else {
                    return Err(format!(
                        "PLY header line {line_no}: a property before any element"
                    ));
                };
                let scalar = |s: &str| {
                    Scalar::from_name(s).ok_or_else(|| {
                        format!("PLY header line {line_no}: unknown property type `{s}`")
                    })
                };
                let (ty, name) = match rest {
                    ["list", c, i, name] => {
                        let count = scalar(c)?;
                        let item = scalar(i)?;
                        if !count.is_int() {
                            return Err(format!(
                                "PLY header line {line_no}: a list count must be an integer type, not `{c}`"
                            ));
                        }
                        if (*name == "vertex_indices" || *name == "vertex_index") && !item.is_int()
                        {
                            return Err(format!(
                                "PLY header line {line_no}: vertex indices must be an integer type, not `{i}`"
                            ));
                        }
                        (PropType::List { count, item }, name)
                    }
                    [t, name] => (PropType::Scalar(scalar(t)?), name),
                    _ => return Err(bad()),
                };
                e.props.push(Property {
                    name: name.to_string(),
                    ty,
                });
            }
            ["end_header"] => break,
            _ => return Err(bad()),
        }
    }
    let Some(format) = format else {
        return Err("the PLY header has no format line".into());
    };
    Ok((format, elements, pos, line_no + 1))
}

enum ReadError {
    Eof,
    Bad(String),
}

/// The PLY data after the header.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    format: Format,
    /// Line number (ascii).
    line: usize,
}

impl Reader<'_> {
    /// " (line N)" for ascii files, nothing for binary ones.
    fn where_(&self) -> String {
        if self.format == Format::Ascii {
            format!(" (line {})", self.line)
        } else {
            String::new()
        }
    }

    /// How many items of `e` the rest of the file can hold at most: a reservation that a
    /// wrong count in the header cannot blow up.
    fn room_for(&self, e: &Element) -> usize {
        let per_item: usize = e
            .props
            .iter()
            .map(|p| match (self.format, p.ty) {
                (Format::Ascii, _) => 2,
                (_, PropType::Scalar(s)) => s.size(),
                (_, PropType::List { count, .. }) => count.size(),
            })
            .sum();
        let left = self.bytes.len().saturating_sub(self.pos) / per_item.max(1);
        (e.count.min(left as u64)) as usize
    }

    fn take(&mut self, n: usize) -> Result<&[u8], ReadError> {
        let s = self
            .bytes
            .get(self.pos..self.pos.checked_add(n).ok_or(ReadError::Eof)?)
            .ok_or(ReadError::Eof)?;
        self.pos += n;
        Ok(s)
    }

    /// The next whitespace-separated word of an ascii file.
    fn word(&mut self) -> Result<&[u8], ReadError> {
        let b = self.bytes;
        let mut p = self.pos;
        while p < b.len() && b[p].is_ascii_whitespace() {
            if b[p] == b'\n' {
                self.line += 1;
            }
            p += 1;
        }
        let start = p;
        while p < b.len() && !b[p].is_ascii_whitespace() {
            p += 1;
        }
        self.pos = p;
        if start == p {
            return Err(ReadError::Eof);
        }
        Ok(&b[start..p])
    }

    /// One value of type `s`, as f64 (exact for every type).
    fn read(&mut self, s: Scalar) -> Result<f64, ReadError> {
        macro_rules! bin {
            ($t:ty) => {{
                let a: [u8; std::mem::size_of::<$t>()] =
                    self.take(std::mem::size_of::<$t>())?.try_into().unwrap();
                if self.format == Format::LittleEndian {
                    <$t>::from_le_bytes(a) as f64
                } else {
                    <$t>::from_be_bytes(a) as f64
                }
            }};
        }
        Ok(match self.format {
            Format::Ascii => {
                let w = self.word()?;
                let v = if s.is_int() {
                    parse_i64(w)
                        .map(|v| v as f64)
                        .or_else(|| parse_f64(w).filter(|v| v.fract() == 0.0))
                } else {
                    parse_f64(w)
                };
                let v = v.ok_or_else(|| ReadError::Bad(bad_number(w)))?;
                let (lo, hi) = match s {
                    Scalar::I8 => (i8::MIN as f64, i8::MAX as f64),
                    Scalar::U8 => (0.0, u8::MAX as f64),
                    Scalar::I16 => (i16::MIN as f64, i16::MAX as f64),
                    Scalar::U16 => (0.0, u16::MAX as f64),
                    Scalar::I32 => (i32::MIN as f64, i32::MAX as f64),
                    Scalar::U32 => (0.0, u32::MAX as f64),
                    Scalar::F32 | Scalar::F64 => (f64::NEG_INFINITY, f64::INFINITY),
                };
                if s.is_int() && !(lo..=hi).contains(&v) {
                    return Err(ReadError::Bad(format!(
                        "{} is out of range for its type",
                        String::from_utf8_lossy(w)
                    )));
                }
                v
            }
            _ => match s {
                Scalar::I8 => bin!(i8),
                Scalar::U8 => bin!(u8),
                Scalar::I16 => bin!(i16),
                Scalar::U16 => bin!(u16),
                Scalar::I32 => bin!(i32),
                Scalar::U32 => bin!(u32),
                Scalar::F32 => bin!(f32),
                Scalar::F64 => bin!(f64),
            },
        })
    }

    /// A list's length.
    fn read_count(&mut self, s: Scalar) -> Result<u64, ReadError> {
        let n = self.read(s)?;
        if n < 0.0 {
            return Err(ReadError::Bad(format!("a list of length {n}")));
        }
        Ok(n as u64)
    }

    /// Read past one property.
    fn skip(&mut self, ty: PropType) -> Result<(), ReadError> {
        match ty {
            PropType::Scalar(s) => self.skip_scalars(s, 1),
            PropType::List { count, item } => {
                let n = self.read_count(count)?;
                self.skip_scalars(item, n)
            }
        }
    }

    fn skip_scalars(&mut self, s: Scalar, n: u64) -> Result<(), ReadError> {
        if self.format == Format::Ascii {
            for _ in 0..n {
                self.read(s)?;
            }
            Ok(())
        } else {
            let len = (s.size() as u64)
                .checked_mul(n)
                .and_then(|l| usize::try_from(l).ok())
                .ok_or(ReadError::Eof)?;
            self.take(len).map(|_| ())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_are_fanned_and_indices_resolved() {
        let m = parse_obj(b"# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\nf -4 -3 -2\n").unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
        assert_eq!(
            m.normal_indices,
            vec![Some([0, 0, 0]), Some([0, 0, 0]), None]
        );
        assert!(m.uvs.is_empty() && m.uv_indices.is_empty());
        assert_eq!(parse_obj(b"v 0 0 0\nf 1 2 3\n").unwrap_err().0, 2);
        assert!(parse_obj(b"v 0 x 0\n").is_err());
    }

    #[test]
    fn obj_normals_uvs_mixed_faces_and_negative_indices() {
        let text = b"v 0 0 0\nv 1 0 0\nv 1 1 0\r\nv 0 1 0\n\
            vt 0 0\nvt 1 0\nvt 1 1\nvt\t0 1 0.5\nvt 0.25\n\
            vn 0 0 1\nvn 0 0 -1\n\
            g quad\nusemtl grey\ns 1\n\
            f 1/1/1 2/2/1 3/3/1 4/4/1\n\
            f -4/-5 -3/-4 -2/-3\n\
            f 1//2 2//2 3//2\n\
            f\t1 2 3\n\
            f 1/1/1 2//1 3/3/1\n\
            f 1/1/1 2/2 3/3/-1 4/5/-2\n";
        let m = parse_obj(text).unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(
            m.uvs,
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.25, 0.0]]
        );
        assert_eq!(
            m.normals,
            vec![Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0)]
        );
        assert_eq!(
            m.triangles,
            vec![
                [0, 1, 2],
                [0, 2, 3],
                [0, 1, 2],
                [0, 1, 2],
                [0, 1, 2],
                [0, 1, 2],
                [0, 1, 2],
                [0, 2, 3]
            ]
        );
        // A face whose entries all have normals (uvs) keeps them, corner by corner through
        // the fan; one entry without is enough for the face to have none.
        assert_eq!(
            m.normal_indices,
            vec![
                Some([0, 0, 0]),
                Some([0, 0, 0]),
                None,
                Some([1, 1, 1]),
                None,
                Some([0, 0, 0]),
                None,
                None
            ]
        );
        assert_eq!(
            m.uv_indices,
            vec![
                Some([0, 1, 2]),
                Some([0, 2, 3]),
                Some([0, 1, 2]),
                None,
                None,
                None,
                Some([0, 1, 2]),
                Some([0, 2, 4])
            ]
        );
        assert_eq!(m.triangle_textures, vec![None; 8]);
        // uvs that first appear after some faces: the earlier triangles have none.
        let m = parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nvt 0 0\nf 1/1 2/1 3/1\nf 1 2 3\n")
            .unwrap();
        assert_eq!(m.uv_indices, vec![None, Some([0, 0, 0]), None]);
    }

    #[test]
    fn non_finite_coordinates_are_errors() {
        for (text, line) in [
            ("v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", 2),
            ("v 0 0 0\nv 1 0 0\nv inf 1 0\nf 1 2 3\n", 3),
            ("v 0 0 1e400\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 1),
            ("v 0 0 0\nvn 0 0 -inf\n", 2),
        ] {
            let (l, msg) = parse_obj(text.as_bytes()).unwrap_err();
            assert_eq!(l, line, "{text}");
            assert!(msg.contains("not a finite number"), "{msg}");
        }
        let ply = |x: &str| {
            format!("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 {x}\n0 1 0\n3 0 1 2\n")
        };
        assert!(parse_ply(ply("0").as_bytes()).is_ok());
        for x in ["nan", "inf", "1e999"] {
            let e = parse_ply(ply(x).as_bytes()).unwrap_err();
            assert!(e.contains("finite") || e.contains("bad"), "{x}: {e}");
        }
        // Binary NaN too.
        let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
        for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, f32::NAN, 0.0, 1.0, 0.0] {
            b.extend_from_slice(&c.to_le_bytes());
        }
        b.push(3);
        for i in [0i32, 1, 2] {
            b.extend_from_slice(&i.to_le_bytes());
        }
        let e = parse_ply(&b).unwrap_err();
        assert!(
            e.contains("element `vertex` 2 of 3") && e.contains("finite"),
            "{e}"
        );
    }

    #[test]
    fn obj_errors_name_the_line() {
        let head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
        for (tail, want) in [
            ("f 1/2 2 3\n", "outside the 1 texture coordinates"),
            ("f 1//2 2 3\n", "outside the 1 normals"),
            ("f 0 1 2\n", "face index 0 is outside the 3 vertices"),
            ("f -4 1 2\n", "face index -4"),
            ("f 1/1/1/1 2 3\n", "bad face entry"),
            ("f 1/x 2 3\n", "bad face index"),
            ("f /1 2 3\n", "bad face index"),
            ("f 1 2\n", "at least three"),
            ("vn 0 0\n", "three coordinates"),
            ("vt x 0\n", "bad number `x`"),
            ("vt\n", "needs a number"),
            ("v 1 2 3e\n", "bad number"),
        ] {
            let text = format!("{head}# comment\n{tail}");
            let (line, m) = parse_obj(text.as_bytes()).unwrap_err();
            assert_eq!(line, 7, "{tail}: {m}");
            assert!(m.contains(want), "{tail}: {m}");
        }
    }

    #[test]
    fn append_mesh_shifts_indices_and_keeps_uvs_per_triangle() {
        let a = parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        let b = parse_obj(b"v 0 0 1\nv 1 0 1\nv 0 1 1\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\n")
            .unwrap();
        let mut m = MeshData::default();
        append_mesh(&mut m, a.clone());
        assert!(m.uv_indices.is_empty());
        append_mesh(&mut m, b);
        append_mesh(&mut m, a);
        assert_eq!(m.vertices.len(), 9);
        assert_eq!(m.triangles, vec![[0, 1, 2], [3, 4, 5], [6, 7, 8]]);
        assert_eq!(m.normal_indices, vec![None, Some([0, 0, 0]), None]);
        assert_eq!(m.uv_indices, vec![None, Some([0, 0, 0]), None]);
        assert_eq!(m.triangle_textures, vec![None; 3]);
    }

    // ----- PLY ----------------------------------------------------------------------------

    /// One element of a test PLY file: header property lines and items as typed values.
    struct El {
        name: &'static str,
        props: Vec<String>,
        items: Vec<Vec<(Scalar, f64)>>,
    }

    fn put(out: &mut Vec<u8>, f: Format, s: Scalar, v: f64) {
        macro_rules! bin {
            ($t:ty) => {
                if f == Format::LittleEndian {
                    out.extend_from_slice(&(v as $t).to_le_bytes())
                } else {
                    out.extend_from_slice(&(v as $t).to_be_bytes())
                }
            };
        }
        match (f, s) {
            (Format::Ascii, s) if s.is_int() => out.extend(format!("{} ", v as i64).bytes()),
            (Format::Ascii, _) => out.extend(format!("{v} ").bytes()),
            (_, Scalar::I8) => bin!(i8),
            (_, Scalar::U8) => bin!(u8),
            (_, Scalar::I16) => bin!(i16),
            (_, Scalar::U16) => bin!(u16),
            (_, Scalar::I32) => bin!(i32),
            (_, Scalar::U32) => bin!(u32),
            (_, Scalar::F32) => bin!(f32),
            (_, Scalar::F64) => bin!(f64),
        }
    }

    fn ply_file(f: Format, elements: &[El]) -> Vec<u8> {
        let name = match f {
            Format::Ascii => "ascii",
            Format::LittleEndian => "binary_little_endian",
            Format::BigEndian => "binary_big_endian",
        };
        let mut out = format!("ply\nformat {name} 1.0\ncomment a test model\nobj_info luz\n");
        for e in elements {
            out += &format!("element {} {}\n", e.name, e.items.len());
            for p in &e.props {
                out += &format!("property {p}\n");
            }
        }
        out += "end_header\n";
        let mut out = out.into_bytes();
        for e in elements {
            for item in &e.items {
                for &(s, v) in item {
                    put(&mut out, f, s, v);
                }
                if f == Format::Ascii {
                    out.push(b'\n');
                }
            }
        }
        out
    }

    /// The unit cube's corners, as in the OBJ tests: bit 0 x, bit 1 y, bit 2 z.
    fn corner(i: u32) -> [f64; 3] {
        [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]
    }

    /// Five quads, the sixth face as two triangles, and a two-vertex face (left out).
    const CUBE_FACES: [&[u32]; 8] = [
        &[0, 2, 3, 1],
        &[4, 5, 7, 6],
        &[0, 1, 5, 4],
        &[2, 6, 7, 3],
        &[0, 4, 6, 2],
        &[1, 3, 7],
        &[1, 7, 5],
        &[0, 7],
    ];

    /// A cube with normals, uvs named `uv`, skipped properties (also a list) on the vertices,
    /// a skipped `edge` element before the faces and a `material` one after them.
    fn cube(f: Format, count: &str, index: &str, uv: [&str; 2]) -> Vec<u8> {
        use Scalar::*;
        let (ct, it) = (
            Scalar::from_name(count).unwrap(),
            Scalar::from_name(index).unwrap(),
        );
        let vertex = El {
            name: "vertex",
            props: [
                "float x",
                "float32 y",
                "float z",
                "uchar red",
                "double nx",
                "float ny",
                "float nz",
                "short flags",
                &format!("float {}", uv[0]),
                &format!("double {}", uv[1]),
                "list uint8 int16 neighbours",
                "float64 quality",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            items: (0..8)
                .map(|i| {
                    let [x, y, z] = corner(i);
                    let mut v = vec![(F32, x), (F32, y), (F32, z), (U8, 200.0)];
                    v.extend([
                        (F64, 2.0 * x - 1.0),
                        (F32, 2.0 * y - 1.0),
                        (F32, 2.0 * z - 1.0),
                    ]);
                    v.extend([(I16, -7.0), (F32, x), (F64, 0.5 * y)]);
                    v.extend([(U8, 2.0), (I16, -300.0), (I16, 301.0), (F64, 0.125)]);
                    v
                })
                .collect(),
        };
        let edge = El {
            name: "edge",
            props: vec![
                "int vertex1".into(),
                "uint vertex2".into(),
                "list ushort char tags".into(),
            ],
            items: vec![
                vec![(I32, 0.0), (U32, 1.0), (U16, 0.0)],
                vec![
                    (I32, 2.0),
                    (U32, 3.0),
                    (U16, 3.0),
                    (I8, -1.0),
                    (I8, 2.0),
                    (I8, 3.0),
                ],
            ],
        };
        let face = El {
            name: "face",
            props: vec![
                "uchar flag".into(),
                format!("list {count} {index} vertex_indices"),
                "float weight".into(),
            ],
            items: CUBE_FACES
                .iter()
                .map(|f| {
                    let mut v = vec![(U8, 1.0), (ct, f.len() as f64)];
                    v.extend(f.iter().map(|&i| (it, i as f64)));
                    v.push((F32, 0.75));
                    v
                })
                .collect(),
        };
        let material = El {
            name: "material",
            props: vec!["float ambient".into(), "list int uint ids".into()],
            items: vec![vec![(F32, 0.25), (I32, 1.0), (U32, 9.0)]],
        };
        ply_file(f, &[vertex, edge, face, material])
    }

    fn check_cube(m: &MeshData) {
        let want_v: Vec<Vec3> = (0..8)
            .map(|i| {
                let [x, y, z] = corner(i);
                Vec3::new(x, y, z)
            })
            .collect();
        assert_eq!(m.vertices, want_v);
        let want_n: Vec<Vec3> = want_v
            .iter()
            .map(|v| *v * 2.0 - Vec3::new(1.0, 1.0, 1.0))
            .collect();
        assert_eq!(m.normals, want_n);
        let want_uv: Vec<[f64; 2]> = want_v.iter().map(|v| [v.x, 0.5 * v.y]).collect();
        assert_eq!(m.uvs, want_uv);
        let mut want_t = Vec::new();
        for f in CUBE_FACES {
            for j in 1..f.len().saturating_sub(1) {
                want_t.push([f[0], f[j], f[j + 1]]);
            }
        }
        assert_eq!(want_t.len(), 12);
        assert_eq!(m.triangles, want_t);
        let per_vertex: Vec<_> = want_t.iter().map(|t| Some(*t)).collect();
        assert_eq!(m.normal_indices, per_vertex);
        assert_eq!(m.uv_indices, per_vertex);
        assert_eq!(m.triangle_textures, vec![None; 12]);
    }

    fn same(a: &MeshData, b: &MeshData) {
        assert_eq!(a.vertices, b.vertices);
        assert_eq!(a.normals, b.normals);
        assert_eq!(a.uvs, b.uvs);
        assert_eq!(a.triangles, b.triangles);
        assert_eq!(a.normal_indices, b.normal_indices);
        assert_eq!(a.uv_indices, b.uv_indices);
        assert_eq!(a.triangle_textures, b.triangle_textures);
    }

    #[test]
    fn ply_ascii_and_binary_cubes_agree() {
        let uv = ["s", "t"];
        let ascii = parse_ply(&cube(Format::Ascii, "uchar", "int", uv)).unwrap();
        check_cube(&ascii);
        for f in [Format::LittleEndian, Format::BigEndian] {
            let m = parse_ply(&cube(f, "uchar", "int", uv)).unwrap();
            same(&ascii, &m);
        }
    }

    #[test]
    fn ply_list_types_and_uv_names() {
        let reference = parse_ply(&cube(Format::Ascii, "uchar", "int", ["s", "t"])).unwrap();
        for f in [Format::Ascii, Format::LittleEndian, Format::BigEndian] {
            for (count, index) in [
                ("uchar", "int"),
                ("int", "int"),
                ("uint8", "uint32"),
                ("ushort", "ushort"),
                ("char", "uchar"),
                ("int32", "int16"),
                ("uint", "uint"),
            ] {
                for uv in [
                    ["s", "t"],
                    ["u", "v"],
                    ["texture_u", "texture_v"],
                    ["texture_s", "texture_t"],
                ] {
                    let m = parse_ply(&cube(f, count, index, uv)).unwrap();
                    same(&reference, &m);
                }
            }
            // uvs under another name are not uvs.
            let m = parse_ply(&cube(f, "uchar", "int", ["q", "r"])).unwrap();
            assert!(m.uvs.is_empty() && m.uv_indices.is_empty());
            assert_eq!(m.triangles, reference.triangles);
        }
    }

    #[test]
    fn ply_hand_written_binary_big_endian_triangle() {
        let mut b = b"ply\r\nformat binary_big_endian 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\nelement face 1\r\nproperty list uchar uint vertex_index\r\nend_header\r\n".to_vec();
        b.extend_from_slice(&[0x3f, 0x80, 0, 0, 0, 0, 0, 0, 0xc0, 0, 0, 0]); // 1 0 -2
        b.extend_from_slice(&[0, 0, 0, 0, 0x3f, 0, 0, 0, 0, 0, 0, 0]); // 0 0.5 0
        b.extend_from_slice(&[0, 0, 0, 0, 0, 0, 0, 0, 0x41, 0x20, 0, 0]); // 0 0 10
        b.extend_from_slice(&[3, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 1]); // 3: 2 0 1
        let m = parse_ply(&b).unwrap();
        assert_eq!(
            m.vertices,
            vec![
                Vec3::new(1.0, 0.0, -2.0),
                Vec3::new(0.0, 0.5, 0.0),
                Vec3::new(0.0, 0.0, 10.0)
            ]
        );
        assert_eq!(m.triangles, vec![[2, 0, 1]]);
        assert_eq!(m.normal_indices, vec![None]);
        assert!(m.normals.is_empty() && m.uvs.is_empty() && m.uv_indices.is_empty());
        // The same little endian.
        let mut l = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar uint vertex_index\nend_header\n".to_vec();
        l.extend_from_slice(&[0, 0, 0x80, 0x3f, 0, 0, 0, 0, 0, 0, 0, 0xc0]);
        l.extend_from_slice(&[0, 0, 0, 0, 0, 0, 0, 0x3f, 0, 0, 0, 0]);
        l.extend_from_slice(&[0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x20, 0x41]);
        l.extend_from_slice(&[3, 2, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0]);
        same(&m, &parse_ply(&l).unwrap());
    }

    #[test]
    fn ply_truncated_or_corrupt_files_give_errors_not_panics() {
        for f in [Format::LittleEndian, Format::BigEndian, Format::Ascii] {
            let b = cube(f, "int", "uint", ["u", "v"]);
            assert!(parse_ply(&b).is_ok());
            for n in 0..b.len() {
                let r = parse_ply(&b[..n]);
                // Every byte of a binary file counts; an ascii file may lose trailing space.
                if f != Format::Ascii {
                    let e = r.expect_err(&format!("{f:?} cut at {n} of {}", b.len()));
                    assert!(
                        e.contains("ends early") || e.contains("header") || e.contains("PLY file"),
                        "{e}"
                    );
                }
            }
            // Any byte set to 0xff or 0: whatever comes back, no panic.
            for n in 0..b.len() {
                for x in [0xff, 0x00, b'9'] {
                    let mut c = b.clone();
                    c[n] = x;
                    let _ = parse_ply(&c);
                }
            }
        }
    }

    #[test]
    fn ply_errors_are_clear() {
        let head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
        let verts = "0 0 0\n1 0 0\n0 1 0\n";
        let ok = format!("{head}{verts}3 0 1 2\n");
        assert_eq!(parse_ply(ok.as_bytes()).unwrap().triangles, vec![[0, 1, 2]]);
        for (text, want) in [
            ("plyx\n".to_string(), "not a PLY file"),
            ("".into(), "not a PLY file"),
            ("ply\nelement vertex 0\nend_header\n".into(), "no format line"),
            ("ply\nformat ascii 2.0\nend_header\n".into(), "version 2.0"),
            ("ply\nformat text 1.0\nend_header\n".into(), "unknown PLY format `text`"),
            ("ply\nformat ascii 1.0\nproperty float x\nend_header\n".into(), "before any element"),
            ("ply\nformat ascii 1.0\nelement vertex 1\nproperty flot x\nend_header\n".into(), "unknown property type `flot`"),
            ("ply\nformat ascii 1.0\nelement vertex -1\nend_header\n".into(), "bad PLY header line 3"),
            ("ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\nend_header\n".into(), "integer type"),
            ("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar float vertex_indices\nend_header\n".into(), "integer type"),
            ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n".into(), "no end_header"),
            ("ply\nformat ascii 1.0\nfoo bar\nend_header\n".into(), "bad PLY header line 3: `foo bar`"),
            ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n".into(), "no x, y and z"),
            ("ply\nformat ascii 1.0\nelement face 1\nproperty int n\nend_header\n0\n".into(), "no vertex_indices list"),
            (format!("{head}{verts}3 0 1 3\n"), "face 1 of 1 has vertex index 3, outside the 3 vertices (line 13)"),
            (format!("{head}{verts}3 0 -1 2\n"), "vertex index -1"),
            (format!("{head}{verts}3 0 1.5 2\n"), "bad number `1.5`"),
            (format!("{head}0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n"), "bad number `x` in element `vertex` 2 of 3 (line 11)"),
            (format!("{head}{verts}3 0 1\n"), "ends early, in element `face` 1 of 1"),
            (format!("{head}{verts}-3 0 1 2\n"), "out of range"),
            (format!("{head}{verts}300 0 1 2\n"), "out of range"),
            (format!("{head}0 0 0\n1 0 0\n"), "ends early, in element `vertex` 3 of 3"),
        ] {
            let e = parse_ply(text.as_bytes()).unwrap_err();
            assert!(e.contains(want), "{text:?}: {e}");
        }
        // Huge counts in the header of a short file: an error, not an allocation failure.
        let e = parse_ply(b"ply\nformat binary_little_endian 1.0\nelement vertex 99999999999999\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0").unwrap_err();
        assert!(e.contains("ends early"), "{e}");
        // An element without properties takes no bytes, whatever its count.
        let m = parse_ply(
            b"ply\nformat binary_little_endian 1.0\nelement nothing 99999999999999\nend_header\n",
        )
        .unwrap();
        assert!(m.triangles.is_empty());
    }
}
