//! Mesh files: Wavefront OBJ (positions, faces of any size fanned into
//! triangles, negative indices; normals and uvs are read past), read fast
//! enough for meshes of millions of triangles.

use std::path::Path;

use luz_math::Vec3;
use luz_scene::MeshData;

/// An OBJ file's triangles, or an error with the line number.
pub fn read_obj(path: &Path) -> Result<MeshData, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    parse_obj(&bytes).map_err(|(line, m)| format!("{}:{line}: {m}", path.display()))
}

/// Parse OBJ text; errors carry a 1-based line number.
pub fn parse_obj(bytes: &[u8]) -> Result<MeshData, (usize, String)> {
    let mut m = MeshData::default();
    let mut face: Vec<u32> = Vec::with_capacity(8);
    for (n, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = trim(line);
        if line.len() < 2 {
            continue;
        }
        match (line[0], line[1]) {
            (b'v', b' ') | (b'v', b'\t') => {
                let mut it = fields(&line[2..]);
                let mut v = [0.0f64; 3];
                for c in &mut v {
                    let f = it
                        .next()
                        .ok_or((n + 1, "a vertex needs three coordinates".to_string()))?;
                    *c = parse_f64(f).ok_or((
                        n + 1,
                        format!("bad number `{}`", String::from_utf8_lossy(f)),
                    ))?;
                }
                m.vertices.push(Vec3::new(v[0], v[1], v[2]));
            }
            (b'f', b' ') | (b'f', b'\t') => {
                face.clear();
                for f in fields(&line[2..]) {
                    // `v`, `v/vt`, `v//vn`, `v/vt/vn`: the position index comes first.
                    let idx = f.split(|&b| b == b'/').next().unwrap_or(f);
                    let i = parse_i64(idx).ok_or((
                        n + 1,
                        format!("bad face index `{}`", String::from_utf8_lossy(f)),
                    ))?;
                    let nv = m.vertices.len() as i64;
                    let k = if i < 0 { nv + i } else { i - 1 };
                    if k < 0 || k >= nv {
                        return Err((
                            n + 1,
                            format!("face index {i} is outside the {nv} vertices so far"),
                        ));
                    }
                    face.push(k as u32);
                }
                if face.len() < 3 {
                    return Err((n + 1, "a face needs at least three vertices".into()));
                }
                for j in 1..face.len() - 1 {
                    m.triangles.push([face[0], face[j], face[j + 1]]);
                }
            }
            _ => {}
        }
    }
    m.normal_indices = vec![None; m.triangles.len()];
    m.triangle_textures = vec![None; m.triangles.len()];
    Ok(m)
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

fn parse_f64(f: &[u8]) -> Option<f64> {
    std::str::from_utf8(f).ok()?.parse().ok()
}

fn parse_i64(f: &[u8]) -> Option<i64> {
    let (neg, digits) = match f {
        [b'-', rest @ ..] => (true, rest),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_are_fanned_and_indices_resolved() {
        let m = parse_obj(b"# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\nf -4 -3 -2\n").unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
        assert_eq!(parse_obj(b"v 0 0 0\nf 1 2 3\n").unwrap_err().0, 2);
        assert!(parse_obj(b"v 0 x 0\n").is_err());
    }
}
