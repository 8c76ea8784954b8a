//! The radiosity method checked against closed forms (Howell's catalogue of
//! form factors, the closed enclosure) through the solution it exports, and
//! against Mitsuba's Cornell box.

use std::path::Path;

use crate::common::{run, scratch, shared_or_skip, stderr};

/// An ASCII PLY file of luz's radiosity solution: vertices (x y z r g b) and
/// triangles.
struct Ply {
    vertices: Vec<[f64; 6]>,
    faces: Vec<[usize; 3]>,
}

fn read_ply(path: &Path) -> Ply {
    let text = std::fs::read_to_string(path).expect("a PLY file");
    let mut lines = text.lines();
    let (mut nv, mut nf) = (0, 0);
    for l in lines.by_ref() {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.as_slice() {
            ["element", "vertex", n] => nv = n.parse().unwrap(),
            ["element", "face", n] => nf = n.parse().unwrap(),
            ["end_header"] => break,
            _ => {}
        }
    }
    let vertices = (0..nv)
        .map(|_| {
            let v: Vec<f64> = lines
                .next()
                .unwrap()
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            [v[0], v[1], v[2], v[3], v[4], v[5]]
        })
        .collect();
    let faces = (0..nf)
        .map(|_| {
            let f: Vec<usize> = lines
                .next()
                .unwrap()
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            assert_eq!(f[0], 3);
            [f[1], f[2], f[3]]
        })
        .collect();
    Ply { vertices, faces }
}

impl Ply {
    /// The area-weighted mean red radiosity over the faces `keep` accepts
    /// (given their corners and their normal).
    fn mean_red(&self, keep: impl Fn([[f64; 3]; 3], [f64; 3]) -> bool) -> f64 {
        let (mut sum, mut area) = (0.0, 0.0);
        for f in &self.faces {
            let p = f.map(|i| {
                [
                    self.vertices[i][0],
                    self.vertices[i][1],
                    self.vertices[i][2],
                ]
            });
            let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
            let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let a = 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if a > 0.0 && keep(p, n) {
                let red: f64 = f.iter().map(|&i| self.vertices[i][3]).sum::<f64>() / 3.0;
                sum += a * red;
                area += a;
            }
        }
        assert!(area > 0.0, "no face kept");
        sum / area
    }
}

/// The mean of channel `c` over an image.
fn channel_mean(i: &luz_image::Rgb32Image, c: usize) -> f64 {
    i.pixels.iter().map(|p| f64::from(p[c])).sum::<f64>() / i.pixels.len() as f64
}

/// Solve `scene` with luz's radiosity and read the exported mesh.
fn solve(dir: &Path, name: &str, scene: &str, more: &[&str]) -> Ply {
    let s = dir.join(format!("{name}.pov"));
    std::fs::write(&s, scene).unwrap();
    let out = dir.join(format!("{name}.ply"));
    let mut a = vec![
        "render",
        s.to_str().unwrap(),
        "--method",
        "radiosity",
        "--output",
        out.to_str().unwrap(),
    ];
    a.extend_from_slice(more);
    let o = run(&a);
    assert!(o.status.success(), "{name}: {}", stderr(&o));
    read_ply(&out)
}

/// An emitter of exitance π (radiance 1) that neither reflects nor is lit.
const EMITTER: &str = "pigment { rgb 1 } finish { ambient 0 diffuse 0 emission 1 }";
/// A white Lambertian receiver.
const WHITE: &str = "pigment { rgb 1 } finish { ambient 0 diffuse 1 }";

/// Howell's catalogue through the exported solution: a white receiver facing
/// an emitter of exitance π has radiosity π·F, F its form factor to the
/// emitter; by ray casting and by hemicube.
#[test]
fn form_factors_of_howells_catalogue_come_out_of_the_solution() {
    let dir = scratch("rad-howell");
    type Keep<'a> = &'a dyn Fn([[f64; 3]; 3], [f64; 3]) -> bool;
    let cases: [(&str, String, f64, Keep); 6] = [
        (
            "parallel unit squares one unit apart",
            format!(
                "polygon {{ 5, <0,0,0>, <1,0,0>, <1,0,1>, <0,0,1>, <0,0,0> {EMITTER} }}\n\
                 polygon {{ 5, <0,1,0>, <1,1,0>, <1,1,1>, <0,1,1>, <0,1,0> {WHITE} }}\n"
            ),
            0.19982,
            &|p, n| p.iter().all(|v| v[1] > 0.5) && n[1] < 0.0,
        ),
        (
            "perpendicular unit squares sharing an edge",
            format!(
                "polygon {{ 5, <0,0,0>, <1,0,0>, <1,0,1>, <0,0,1>, <0,0,0> {EMITTER} }}\n\
                 polygon {{ 5, <0,0,0>, <1,0,0>, <1,1,0>, <0,1,0>, <0,0,0> {WHITE} }}\n"
            ),
            0.20004,
            &|p, n| p.iter().all(|v| v[2].abs() < 1e-9) && n[2] > 0.0,
        ),
        (
            "perpendicular 1 x 1 and 1 x 2 rectangles sharing the edge of length 1",
            format!(
                "polygon {{ 5, <0,0,0>, <1,0,0>, <1,0,2>, <0,0,2>, <0,0,0> {EMITTER} }}\n\
                 polygon {{ 5, <0,0,0>, <1,0,0>, <1,1,0>, <0,1,0>, <0,0,0> {WHITE} }}\n"
            ),
            0.23285,
            &|p, n| p.iter().all(|v| v[2].abs() < 1e-9) && n[2] > 0.0,
        ),
        (
            "coaxial discs of radii 0.5 and 1 two units apart",
            format!(
                "disc {{ <0,0,0>, y, 1 {EMITTER} }}\n\
                 disc {{ <0,2,0>, y, 0.5 {WHITE} }}\n"
            ),
            0.19224,
            &|p, n| p.iter().all(|v| v[1] > 1.0) && n[1] < 0.0,
        ),
        (
            // Parallel rectangles in general position (Howell C-12): F from the
            // 0.5 × 0.5 emitter to the receiver 0.73084, so from the 3 × 3 receiver
            // to the emitter 0.73084 · 0.25 / 9 (the emitter's vertices run so that
            // its emitting side faces down). A light this small against the scene
            // is where luz adds points on the emitter to the cosine rays.
            "a 3 x 3 square under a coaxial 0.5 x 0.5 emitter one unit above",
            format!(
                "polygon {{ 5, <-0.25,1,-0.25>, <-0.25,1,0.25>, <0.25,1,0.25>, <0.25,1,-0.25>, <-0.25,1,-0.25> {EMITTER} }}\n\
                 polygon {{ 5, <-1.5,0,-1.5>, <1.5,0,-1.5>, <1.5,0,1.5>, <-1.5,0,1.5>, <-1.5,0,-1.5> {WHITE} }}\n"
            ),
            0.730_843_2 * 0.25 / 9.0,
            &|p, n| p.iter().all(|v| v[1].abs() < 1e-9) && n[1] > 0.0,
        ),
        (
            "a small area on the axis of a disc of radius R at height R",
            format!(
                "disc {{ <0,1,0>, -y, 1 {EMITTER} }}\n\
                 polygon {{ 5, <-0.01,0,-0.01>, <0.01,0,-0.01>, <0.01,0,0.01>, <-0.01,0,0.01>, <-0.01,0,-0.01> {WHITE} }}\n"
            ),
            0.5,
            &|p, n| p.iter().all(|v| v[1].abs() < 1e-9) && n[1] > 0.0,
        ),
    ];
    // Ray casting within 0.5 %, the hemicube within 1 %.
    for (method, tolerance) in [("raycast", 0.005), ("hemicube", 0.01)] {
        for (i, (what, scene, want, keep)) in cases.iter().enumerate() {
            let ply = solve(
                &dir,
                &format!("h{i}-{method}"),
                scene,
                &[
                    "--patch-size",
                    "0.1",
                    "--ff-rays",
                    "4096",
                    "--form-factors",
                    method,
                ],
            );
            let f = ply.mean_red(keep) / std::f64::consts::PI;
            let err = (f - want).abs() / want;
            eprintln!(
                "{method}: {what}: F = {f:.5} (Howell {want}, {:.3} %)",
                100.0 * err
            );
            assert!(
                err < tolerance,
                "{method}: {what}: F = {f:.5}, Howell {want} ({:.2} %)",
                100.0 * err
            );
        }
    }
}

/// A closed enclosure of uniform albedo ρ and emission E: B = E / (1 − ρ)
/// everywhere, in a sphere (curved, cut into chords) and in a box; Gauss-Seidel,
/// Southwell and hierarchical radiosity agree.
#[test]
fn a_closed_enclosure_has_radiosity_e_over_one_minus_rho_by_every_solver() {
    let dir = scratch("rad-enclosure");
    // Radiance 0.25 (exitance π/4), albedo 0.6: B = (π/4) / 0.4.
    let stuff = "pigment { rgb 1 } finish { ambient 0 diffuse 0.6 emission 0.25 }";
    let want = std::f64::consts::PI / 4.0 / 0.4;
    for (name, scene) in [
        ("sphere", format!("sphere {{ 0, 1 inverse {stuff} }}\n")),
        (
            "box",
            format!("box {{ <-1,-2,-3>, <1,2,3> inverse {stuff} }}\n"),
        ),
    ] {
        let mut means = Vec::new();
        for solver in ["gauss-seidel", "southwell", "hierarchical"] {
            let ply = solve(
                &dir,
                &format!("{name}-{solver}"),
                &scene,
                &[
                    "--patch-size",
                    "0.3",
                    "--ff-rays",
                    "256",
                    "--solver",
                    solver,
                    "--residual",
                    "1e-4",
                ],
            );
            // Hierarchical radiosity gives a patch the light its cluster
            // gathered from far away: a patch at the edge of its cluster (the
            // box's corners) is off by up to 12 % at the default --link-error.
            let bound = if solver == "hierarchical" {
                0.25
            } else {
                0.005
            };
            for v in &ply.vertices {
                let err = (v[3] - want).abs() / want;
                assert!(
                    err < bound,
                    "{name}, {solver}: vertex B {} against {want}",
                    v[3]
                );
            }
            means.push(ply.mean_red(|_, _| true));
        }
        assert!(
            (means[0] - means[1]).abs() / want < 1e-3 && (means[0] - means[2]).abs() / want < 0.01,
            "{name}: {means:?}"
        );
    }
}

/// A lone sphere in open space lit by a point light: each patch reflects the
/// light that reaches the surface beneath it, `B = ρ π cos θ` (a POV-Ray light
/// of colour 1 gives irradiance π at normal incidence), with no form factors
/// to add anything. The patches' flat centroids lie inside the sphere, which
/// once shadowed them all (a black image).
#[test]
fn a_lone_sphere_lit_by_a_point_light_follows_the_cosine_law() {
    let dir = scratch("rad-lone-sphere");
    let scene = "light_source { <0, 50, 0> color rgb 1 }\n\
                 sphere { 0, 1 pigment { rgb 1 } finish { ambient 0 diffuse 0.5 } }\n";
    let ply = solve(&dir, "sphere", scene, &["--patch-size", "0.1"]);
    let peak = 0.5 * std::f64::consts::PI;
    let mut lit = 0;
    for v in &ply.vertices {
        let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let cos = v[1] / r;
        if cos > 0.2 {
            lit += 1;
            assert!(
                (v[3] - peak * cos).abs() < 0.04 * peak,
                "vertex at cos {cos:.3}: B {} against {}",
                v[3],
                peak * cos
            );
        } else if cos < -0.2 {
            assert!(v[3].abs() < 1e-9, "vertex at cos {cos:.3} lit: B {}", v[3]);
        }
    }
    assert!(lit > 100, "only {lit} lit vertices");
}

/// Mitsuba's Cornell box by radiosity against Mitsuba's 8192-spp path-traced
/// reference: every channel's mean within 2 %, and HDR-FLIP (the issue asks
/// for 0.08), with the command: luz's default patches and rays.
#[test]
fn the_cornell_box_by_radiosity_agrees_with_mitsubas_reference() {
    let Some(shared) = shared_or_skip() else {
        return;
    };
    let dir = scratch("rad-cornell");
    let out = dir.join("cornell.exr");
    let o = run(&[
        "render",
        shared.join("scenes/cornell_box.pov").to_str().unwrap(),
        "--method",
        "radiosity",
        "--width",
        "256",
        "--height",
        "256",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = luz_image::read_exr_rgb32(&out).unwrap();
    let reference =
        luz_image::read_exr_rgb32(shared.join("reference/cornell_box.mitsuba.8192spp.exr"))
            .unwrap();
    for c in 0..3 {
        let (a, b) = (channel_mean(&img, c), channel_mean(&reference, c));
        eprintln!(
            "channel {c}: {a:.5} against {b:.5} ({:+.2} %)",
            100.0 * (a / b - 1.0)
        );
        assert!((a - b).abs() / b < 0.02, "channel {c}: {a} against {b}");
    }
    let flip = luz_image::mean_hdr_flip(&reference, &img).unwrap();
    eprintln!("HDR-FLIP {flip:.4}");
    assert!(flip <= 0.08, "HDR-FLIP {flip}");
}

/// Hierarchical radiosity on Mitsuba's Cornell box (luz's default patches):
/// far fewer links than pairs of patches, every channel's mean within 2 % of
/// Mitsuba's reference and HDR-FLIP at most 0.11 (measured 0.096; 0.0755 by
/// Gauss-Seidel over all the form factors), and the same solution on 1 and 2
/// threads.
#[test]
fn hierarchical_radiosity_links_clusters_and_agrees_with_the_reference() {
    let Some(shared) = shared_or_skip() else {
        return;
    };
    let dir = scratch("rad-hierarchical");
    let scene = shared.join("scenes/cornell_box.pov");
    let render = |out: &str, threads: &str| {
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "--method",
            "radiosity",
            "--solver",
            "hierarchical",
            "--width",
            "256",
            "--height",
            "256",
            "--threads",
            threads,
            "--output",
            dir.join(out).to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let err = render("hr.exr", "2");
    // "21406 patches, hierarchical: N nodes, L links (Kx fewer than ...)"
    let fewer: f64 = err
        .split(" links (")
        .nth(1)
        .and_then(|t| t.split('x').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no link count in {err}"));
    assert!(fewer >= 100.0, "{err}");
    let img = luz_image::read_exr_rgb32(dir.join("hr.exr")).unwrap();
    let reference =
        luz_image::read_exr_rgb32(shared.join("reference/cornell_box.mitsuba.8192spp.exr"))
            .unwrap();
    for c in 0..3 {
        let (a, b) = (channel_mean(&img, c), channel_mean(&reference, c));
        assert!((a - b).abs() / b < 0.02, "channel {c}: {a} against {b}");
    }
    let flip = luz_image::mean_hdr_flip(&reference, &img).unwrap();
    eprintln!("hierarchical: HDR-FLIP {flip:.4}, {fewer}x fewer links than pairs");
    assert!(flip <= 0.11, "HDR-FLIP {flip}");
    render("hr1.ply", "1");
    render("hr2.ply", "2");
    assert_eq!(
        std::fs::read(dir.join("hr1.ply")).unwrap(),
        std::fs::read(dir.join("hr2.ply")).unwrap(),
        "the solution differs on 1 and 2 threads"
    );
}

/// Adaptive refinement (`--refine N`): a point light over a floor, a square
/// between them; the floor's patches are cut where the solution changes fast,
/// so they are small along the shadow's edge and stay large far from it, and
/// a T-vertex (the middle of an edge cut on one side only) takes the value the
/// uncut side interpolates there, so the shading has no seam.
#[test]
fn adaptive_refinement_cuts_patches_along_the_shadow_edge_without_seams() {
    let dir = scratch("rad-refine");
    // The light at height 4 and the square (−0.5..0.5) at height 2 cast the
    // shadow −1..1 on the floor (−2..2).
    let scene = format!(
        "light_source {{ <0, 4, 0> rgb 10 }}\n\
         polygon {{ 4, <-2, 0, -2>, <2, 0, -2>, <2, 0, 2>, <-2, 0, 2> {WHITE} }}\n\
         polygon {{ 4, <-0.5, 2, -0.5>, <0.5, 2, -0.5>, <0.5, 2, 0.5>, <-0.5, 2, 0.5> {WHITE} }}\n"
    );
    let floor = |ply: &Ply| -> Vec<([f64; 3], f64, [usize; 3])> {
        ply.faces
            .iter()
            .filter_map(|f| {
                let p = f.map(|i| [ply.vertices[i][0], ply.vertices[i][1], ply.vertices[i][2]]);
                let up = (p[1][2] - p[0][2]) * (p[2][0] - p[0][0])
                    - (p[1][0] - p[0][0]) * (p[2][2] - p[0][2]);
                let on = p.iter().all(|v| v[1].abs() < 1e-6);
                (on && up > 0.0).then(|| {
                    let c = [
                        (p[0][0] + p[1][0] + p[2][0]) / 3.0,
                        0.0,
                        (p[0][2] + p[1][2] + p[2][2]) / 3.0,
                    ];
                    (c, 0.5 * up, *f)
                })
            })
            .collect()
    };
    let args = ["--patch-size", "0.5", "--ff-rays", "64"];
    let plain = solve(&dir, "plain", &scene, &args);
    let mut more = args.to_vec();
    more.extend(["--refine", "3"]);
    let refined = solve(&dir, "refined", &scene, &more);
    let (before, after) = (floor(&plain), floor(&refined));
    assert!(
        after.len() > before.len(),
        "{} against {}",
        after.len(),
        before.len()
    );
    // Mean patch area by distance from the shadow's edge (max(|x|, |z|) = 1).
    let mean_area = |keep: &dyn Fn(f64) -> bool| {
        let v: Vec<f64> = after
            .iter()
            .filter(|(c, _, _)| keep((c[0].abs().max(c[2].abs()) - 1.0).abs()))
            .map(|f| f.1)
            .collect();
        assert!(!v.is_empty());
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (near, far) = (mean_area(&|d| d < 0.2), mean_area(&|d| d > 0.7));
    eprintln!(
        "{} floor patches, then {}: mean area {near:.5} near the shadow's edge, {far:.5} far from it",
        before.len(),
        after.len()
    );
    assert!(near * 8.0 < far, "{near} near, {far} far");
    // Every T-vertex is the mean of the edge it splits.
    let key = |v: &[f64; 6]| ((v[0] * 1e6).round() as i64, (v[2] * 1e6).round() as i64);
    let mut at: std::collections::HashMap<(i64, i64), usize> = Default::default();
    for (_, _, f) in &after {
        for &i in f {
            at.insert(key(&refined.vertices[i]), i);
        }
    }
    let mut t_vertices = 0;
    for (_, _, f) in &after {
        for k in 0..3 {
            let (a, b) = (&refined.vertices[f[k]], &refined.vertices[f[(k + 1) % 3]]);
            let m = [0.5 * (a[0] + b[0]), 0.0, 0.5 * (a[2] + b[2]), 0.0, 0.0, 0.0];
            if let Some(&i) = at.get(&key(&m)) {
                let want = 0.5 * (a[3] + b[3]);
                let got = refined.vertices[i][3];
                assert!(
                    (got - want).abs() <= 1e-4 * want.abs().max(1e-3),
                    "T-vertex at {:?}: {got} against {want}",
                    &refined.vertices[i][..3]
                );
                t_vertices += 1;
            }
        }
    }
    assert!(t_vertices > 0, "no T-vertex to check");
}

/// `--view patches` shows the mesh: a colour per patch.
#[test]
fn the_patches_view_gives_each_patch_its_colour() {
    let dir = scratch("rad-patches");
    let s = dir.join("p.pov");
    std::fs::write(
        &s,
        format!(
            "camera {{ location <0.5, 0.5, -1.5> look_at <0.5, 0.5, 0> }}\n\
             polygon {{ 5, <0,0,0>, <1,0,0>, <1,1,0>, <0,1,0>, <0,0,0> {WHITE} }}\n\
             light_source {{ <0.5, 0.5, -2> rgb 1 }}\n"
        ),
    )
    .unwrap();
    let out = dir.join("p.png");
    let o = run(&[
        "render",
        s.to_str().unwrap(),
        "--method",
        "radiosity",
        "--view",
        "patches",
        "--patch-size",
        "0.2",
        "--spp",
        "1",
        "--width",
        "64",
        "--height",
        "64",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = luz_image::read_png(&out).unwrap();
    let mut colours: Vec<[u8; 3]> = img.pixels.clone();
    colours.sort();
    colours.dedup();
    // 2 × 8 × 8 triangles at most on the square: many colours, not a handful.
    assert!(colours.len() > 20, "{} colours", colours.len());
    // Elsewhere the view belongs to radiosity alone.
    let o = run(&["render", s.to_str().unwrap(), "--view", "patches"]);
    assert!(!o.status.success());
}

/// `--ply binary` writes the same solution as the ASCII file, little-endian.
#[test]
fn the_binary_ply_holds_the_ascii_ply() {
    let dir = scratch("rad-binary-ply");
    let s = dir.join("two.pov");
    std::fs::write(
        &s,
        format!(
            "polygon {{ 5, <0,0,0>, <1,0,0>, <1,0,1>, <0,0,1>, <0,0,0> {EMITTER} }}\n\
             polygon {{ 5, <0,1,0>, <1,1,0>, <1,1,1>, <0,1,1>, <0,1,0> {WHITE} }}\n"
        ),
    )
    .unwrap();
    let write = |name: &str, format: &str| {
        let out = dir.join(name);
        let o = run(&[
            "render",
            s.to_str().unwrap(),
            "--method",
            "radiosity",
            "--patch-size",
            "0.25",
            "--ply",
            format,
            "--output",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        out
    };
    let ascii = read_ply(&write("a.ply", "ascii"));
    let bytes = std::fs::read(write("b.ply", "binary")).unwrap();
    let end = b"end_header\n";
    let at = bytes
        .windows(end.len())
        .position(|w| w == end)
        .expect("a header")
        + end.len();
    let header = std::str::from_utf8(&bytes[..at]).unwrap();
    assert!(
        header.contains("format binary_little_endian 1.0"),
        "{header}"
    );
    let mut body = &bytes[at..];
    let mut f32_ = || {
        let v = f32::from_le_bytes(body[..4].try_into().unwrap());
        body = &body[4..];
        v
    };
    for v in &ascii.vertices {
        for &x in v {
            let b = f64::from(f32_());
            assert!((b - x).abs() <= 1e-6 * x.abs().max(1.0), "{b} against {x}");
        }
    }
    for f in &ascii.faces {
        assert_eq!(body[0], 3);
        body = &body[1..];
        for &k in f {
            let i = i32::from_le_bytes(body[..4].try_into().unwrap());
            body = &body[4..];
            assert_eq!(i as usize, k);
        }
    }
    assert!(body.is_empty());
}

/// `--method hybrid`: the radiosity solution gives the diffuse terms and ray
/// tracing the rest. In a room of diffuse boxes it shows what the radiosity
/// method shows (the same solution, looked up at the ray tracer's hits); a mirror
/// ball, black by radiosity (its albedo is 0), reflects the lit room by the
/// hybrid; and POV-Ray's `phong` highlight comes back.
#[test]
fn the_hybrid_takes_diffuse_light_from_the_solution_and_the_rest_from_rays() {
    let dir = scratch("rad-hybrid");
    let room = "camera { location <0, 0, -2.9> look_at 0 angle 70 }\n\
         box { -3, 3 inverse pigment { rgb <0.7, 0.6, 0.5> } finish { ambient 0 diffuse 1 } }\n\
         box { <-0.5, 2.9, -0.5>, <0.5, 2.95, 0.5> pigment { rgb 1 } finish { ambient 0 diffuse 0 emission 6 } }\n\
         box { <-2.2, -3, 0>, <-1.2, -1, 1> pigment { rgb <0.2, 0.7, 0.2> } finish { ambient 0 diffuse 1 } }\n";
    let render = |name: &str, method: &str, extra: &str| {
        let s = dir.join(format!("{name}.pov"));
        std::fs::write(&s, format!("{room}{extra}")).unwrap();
        let out = dir.join(format!("{name}-{method}.exr"));
        let o = run(&[
            "render",
            s.to_str().unwrap(),
            "--method",
            method,
            "--width",
            "48",
            "--height",
            "36",
            "--spp",
            "16",
            "--filter",
            "gaussian",
            "--patch-size",
            "0.4",
            "--ff-rays",
            "512",
            "--output",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{name} {method}: {}", stderr(&o));
        luz_image::read_exr_rgb32(&out).unwrap()
    };
    // Diffuse only: the two methods agree.
    let (r, h) = (
        render("plain", "radiosity", ""),
        render("plain", "hybrid", ""),
    );
    for c in 0..3 {
        let (a, b) = (channel_mean(&r, c), channel_mean(&h, c));
        assert!(
            (a - b).abs() / a < 0.01,
            "channel {c}: hybrid {b} against radiosity {a}"
        );
    }
    // A mirror ball in the middle of the picture.
    let ball =
        "sphere { <0, 0, 0>, 0.6 pigment { rgb 1 } finish { ambient 0 diffuse 0 reflection 1 } }\n";
    let (r, h) = (
        render("mirror", "radiosity", ball),
        render("mirror", "hybrid", ball),
    );
    let centre = |i: &luz_image::Rgb32Image| {
        let p = i.pixels[(i.height / 2) * i.width + i.width / 2];
        f64::from(p[0] + p[1] + p[2]) / 3.0
    };
    let room_mean = (channel_mean(&h, 0) + channel_mean(&h, 1) + channel_mean(&h, 2)) / 3.0;
    assert!(
        centre(&r) < 0.02 * room_mean,
        "radiosity's mirror: {}",
        centre(&r)
    );
    assert!(
        centre(&h) > 0.3 * room_mean,
        "hybrid's mirror: {} (room {room_mean})",
        centre(&h)
    );
    // A phong highlight from a point light: the hybrid's brightest pixel on the
    // ball is far above the radiosity method's.
    let shiny = "light_source { <0, 2, -2.5> rgb 1 }\n\
         sphere { <0, 0, 0>, 0.6 pigment { rgb 0.5 } finish { ambient 0 diffuse 0.6 phong 1 phong_size 40 } }\n";
    let (r, h) = (
        render("shiny", "radiosity", shiny),
        render("shiny", "hybrid", shiny),
    );
    // The hybrid adds a highlight where the radiosity method has none: the
    // largest difference between the two pictures.
    let most = h
        .pixels
        .iter()
        .zip(&r.pixels)
        .map(|(a, b)| f64::from(a[0] + a[1] + a[2] - b[0] - b[1] - b[2]) / 3.0)
        .fold(0.0, f64::max);
    assert!(most > 0.2, "the highlight adds at most {most}");
}

/// `--view progressive --steps N`: a picture of the solution after each of N
/// shooting steps (with the ambient term), the last the converged solution; and
/// `--view form-factors --pixel X,Y`: the form factors of the patch seen there,
/// which sum to at most 1.
#[test]
fn the_progressive_and_form_factor_views_show_the_solution() {
    let dir = scratch("rad-views");
    let s = dir.join("room.pov");
    std::fs::write(
        &s,
        "camera { location <0, 0, -2.9> look_at 0 angle 70 }\n\
         box { -3, 3 inverse pigment { rgb <0.7, 0.6, 0.5> } finish { ambient 0 diffuse 1 } }\n\
         box { <-0.5, 2.9, -0.5>, <0.5, 2.95, 0.5> pigment { rgb 1 } finish { ambient 0 diffuse 0 emission 6 } }\n",
    )
    .unwrap();
    let out = dir.join("p.exr");
    let common = [
        "render",
        s.to_str().unwrap(),
        "--method",
        "radiosity",
        "--width",
        "32",
        "--height",
        "24",
        "--patch-size",
        "0.5",
        "--ff-rays",
        "256",
    ];
    let mut a = common.to_vec();
    a.extend([
        "--view",
        "progressive",
        "--steps",
        "4",
        "--output",
        out.to_str().unwrap(),
    ]);
    let o = run(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    let mean = |p: &Path| {
        let i = luz_image::read_exr_rgb32(p).unwrap();
        i.pixels
            .iter()
            .map(|p| f64::from(p[0] + p[1] + p[2]))
            .sum::<f64>()
            / i.pixels.len() as f64
    };
    let means: Vec<f64> = (1..=4)
        .map(|k| mean(&dir.join(format!("p-step{k}.exr"))))
        .collect();
    assert!(!dir.join("p-step5.exr").exists());
    // The last steps agree; the first one, mostly ambient term, differs.
    assert!((means[3] - means[2]).abs() / means[3] < 0.01, "{means:?}");
    assert!((means[0] - means[3]).abs() / means[3] > 0.01, "{means:?}");
    let mut a = common.to_vec();
    let ff = dir.join("ff.exr");
    a.extend([
        "--view",
        "form-factors",
        "--pixel",
        "16,20",
        "--output",
        ff.to_str().unwrap(),
    ]);
    let o = run(&a);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    let sum: f64 = err
        .split("summing to ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    // A closed room: the patch's hemisphere sees only patches.
    assert!((sum - 1.0).abs() < 0.01, "{err}");
    let img = luz_image::read_exr_rgb32(&ff).unwrap();
    assert_eq!(
        img.pixels[20 * 32 + 16],
        [1.0, 1.0, 1.0],
        "the picked patch is white"
    );
    // Without --pixel it is an error.
    let mut a = common.to_vec();
    a.extend(["--view", "form-factors", "--output", ff.to_str().unwrap()]);
    assert_eq!(run(&a).status.code(), Some(1));
}

/// POV-Ray's `+RFO` writes the radiosity cache after the pretrace and `+RFI` starts
/// from it (the same picture, found with the cache); a cache of other settings is
/// refused with a warning, and the render goes on.
#[test]
fn the_radiosity_cache_file_is_written_and_read_back() {
    let dir = scratch("rad-cache-file");
    let scene = |count: u32| {
        format!(
            "#version 3.7;\nglobal_settings {{ radiosity {{ count {count} recursion_limit 2 }} }}\n\
             camera {{ location <0, 0, -2.9> look_at 0 angle 70 }}\n\
             light_source {{ <0, 2.5, -1> rgb 1 }}\n\
             box {{ -3, 3 inverse pigment {{ rgb <0.7, 0.6, 0.5> }} finish {{ diffuse 0.8 }} }}\n\
             sphere {{ <0, -2, 0>, 1 pigment {{ rgb <0.2, 0.7, 0.2> }} }}\n"
        )
    };
    let s = dir.join("room.pov");
    std::fs::write(&s, scene(60)).unwrap();
    let render = |out: &str, flag: &str| {
        let o = run(&[
            "render",
            s.to_str().unwrap(),
            "--width",
            "48",
            "--height",
            "36",
            flag,
            "--output",
            dir.join(out).to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let err = render("a.exr", "+RFO");
    assert!(err.contains("wrote the radiosity cache"), "{err}");
    assert!(dir.join("room.rca").is_file());
    let err = render("b.exr", "+RFI");
    assert!(!err.contains("is not used"), "{err}");
    let mean = |name: &str| {
        let i = luz_image::read_exr_rgb32(dir.join(name)).unwrap();
        i.pixels
            .iter()
            .map(|p| f64::from(p[0] + p[1] + p[2]))
            .sum::<f64>()
            / i.pixels.len() as f64
    };
    let (a, b) = (mean("a.exr"), mean("b.exr"));
    assert!((a - b).abs() / a < 0.02, "{a} against {b}");
    // Other settings: the file is not used.
    std::fs::write(&s, scene(70)).unwrap();
    let err = render("c.exr", "+RFI");
    assert!(
        err.contains("is not used") && err.contains("other radiosity settings"),
        "{err}"
    );
    // POV-Ray 3.6's `save_file` and `load_file` in the scene do the same,
    // their names taken from the scene's folder.
    let with_file = |word: &str| {
        scene(60).replace(
            "recursion_limit 2",
            &format!("recursion_limit 2 {word} \"saved.rca\""),
        )
    };
    std::fs::write(&s, with_file("save_file")).unwrap();
    let err = render("d.exr", "--quiet");
    assert!(dir.join("saved.rca").is_file(), "{err}");
    std::fs::write(&s, with_file("load_file")).unwrap();
    let err = render("e.exr", "+V");
    assert!(!err.contains("is not used"), "{err}");
    let (d, e) = (mean("d.exr"), mean("e.exr"));
    assert!((d - e).abs() / d < 0.02, "{d} against {e}");
    assert!((d - a).abs() / a < 0.02, "{d} against {a}");
    // A cache that is not there is a warning, and the render goes on.
    std::fs::remove_file(dir.join("saved.rca")).unwrap();
    let err = render("f.exr", "+V");
    assert!(
        err.contains("saved.rca") && err.contains("is not used"),
        "{err}"
    );
}
