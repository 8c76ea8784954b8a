//! `luz bench accel --mesh FILE.obj|ply --rays FILE.rays [--accel A] [--threads N] [--reps R]`:
//! build an accelerator over a mesh and trace a file of rays (raw little-endian
//! float32 `ox oy oz dx dy dz`), as ../shared/bench/embree_files_bench.cpp does
//! for Embree, and print one JSON line with the same fields.

use std::path::PathBuf;
use std::time::Instant;

use luz_render::accel::{Accelerator, TraversalStats, TriRay, TriangleMesh};
use rayon::prelude::*;

struct BenchArgs {
    mesh: PathBuf,
    rays: PathBuf,
    accel: String,
    threads: usize,
    reps: usize,
}

/// The value after the flag at `args[*i]`, moving `i` onto it.
fn value(args: &[String], i: &mut usize) -> Result<String, String> {
    let flag = &args[*i];
    *i += 1;
    args.get(*i)
        .cloned()
        .ok_or_else(|| format!("{flag} needs a value"))
}

fn parse(args: &[String]) -> Result<BenchArgs, String> {
    let mut mesh = None;
    let mut rays = None;
    let mut accel = "bvh".to_string();
    let mut threads = 0;
    let mut reps = 5;
    let mut i = 0;
    while i < args.len() {
        let a = args[i].as_str();
        match a {
            "--mesh" => mesh = Some(PathBuf::from(value(args, &mut i)?)),
            "--rays" => rays = Some(PathBuf::from(value(args, &mut i)?)),
            "--accel" => accel = value(args, &mut i)?,
            "--threads" => {
                threads = value(args, &mut i)?
                    .parse()
                    .map_err(|_| "--threads takes a number".to_string())?
            }
            "--reps" => {
                reps = value(args, &mut i)?
                    .parse()
                    .map_err(|_| "--reps takes a number".to_string())?
            }
            _ => return Err(format!("unknown option {a}")),
        }
        i += 1;
    }
    Ok(BenchArgs {
        mesh: mesh.ok_or("--mesh FILE.obj|ply is required")?,
        rays: rays.ok_or("--rays FILE.rays is required")?,
        accel,
        threads,
        reps: reps.max(1),
    })
}

/// Run `luz bench accel ...`.
pub fn run(args: &[String]) -> Result<(), String> {
    if let Some(("photons", rest)) = args.split_first().map(|(a, r)| (a.as_str(), r)) {
        return photons(rest);
    }
    let Some(("accel", rest)) = args.split_first().map(|(a, r)| (a.as_str(), r)) else {
        return Err("usage: luz bench accel --mesh FILE.obj|ply --rays FILE.rays [--accel bvh|grid|kdtree|none] [--threads N] [--reps R]".into());
    };
    let a = parse(rest)?;
    let t0 = Instant::now();
    let data = luz_pov::mesh_files::read_mesh_file(&a.mesh)?;
    let mesh = TriangleMesh {
        positions: data
            .vertices
            .iter()
            .map(|v| [v.x as f32, v.y as f32, v.z as f32])
            .collect(),
        indices: data.triangles.clone(),
    };
    let load_mesh_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let rays = read_rays(&a.rays)?;
    let load_rays_seconds = t1.elapsed().as_secs_f64();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()
        .map_err(|e| e.to_string())?;
    let threads = pool.current_num_threads();
    let (accel, build_seconds): (Box<dyn Accelerator>, f64) = pool.install(|| {
        let t = Instant::now();
        let Some(b) = luz_render::accel::build(&a.accel, &mesh) else {
            return Err(format!(
                "unknown accelerator `{}` (bvh, grid, kdtree)",
                a.accel
            ));
        };
        Ok((b, t.elapsed().as_secs_f64()))
    })?;
    // Blocks of 4096 rays; per-block sums in ray order, then summed in block order.
    const BLOCK: usize = 4096;
    let exact = std::env::var_os("LUZ_BENCH_EXACT_T").is_some();
    let trace = || {
        pool.install(|| {
            rays.par_chunks(BLOCK)
                .map(|block| {
                    let c0 = thread_cpu_seconds();
                    let mut st = TraversalStats::default();
                    let mut hits = 0u64;
                    let mut sum = 0.0f64;
                    for r in block {
                        if let Some(h) = accel.intersect(&mesh, r, &mut st) {
                            hits += 1;
                            sum += if exact {
                                exact_t(&mesh, r, h.triangle)
                            } else {
                                h.t as f64
                            };
                        }
                    }
                    (hits, sum, st, thread_cpu_seconds() - c0)
                })
                .collect::<Vec<_>>()
        })
    };
    let _ = trace(); // warm-up
    let mut best = f64::INFINITY;
    let mut best_cpu = f64::INFINITY;
    let mut result = Vec::new();
    let mut consistent = true;
    for _ in 0..a.reps {
        let t = Instant::now();
        let r = trace();
        best = best.min(t.elapsed().as_secs_f64());
        best_cpu = best_cpu.min(r.iter().map(|b| b.3).sum::<f64>());
        if !result.is_empty() {
            let same = r
                .iter()
                .zip(&result)
                .all(|(x, y): (&Block, &Block)| x.0 == y.0 && x.1 == y.1);
            consistent &= same;
        }
        result = r;
    }
    if let Some(path) = std::env::var_os("LUZ_BENCH_DUMP") {
        // Per ray: f32 t (inf for a miss) and u32 triangle (u32::MAX), as embree_files_bench --dump.
        let mut out = Vec::with_capacity(rays.len() * 8);
        let mut st = TraversalStats::default();
        for r in &rays {
            let h = accel.intersect(&mesh, r, &mut st);
            out.extend_from_slice(&h.map_or(f32::INFINITY, |h| h.t).to_le_bytes());
            out.extend_from_slice(&h.map_or(u32::MAX, |h| h.triangle).to_le_bytes());
        }
        std::fs::write(&path, out).map_err(|e| e.to_string())?;
    }
    let hits: u64 = result.iter().map(|r| r.0).sum();
    let sum_t: f64 = result.iter().map(|r| r.1).sum();
    let nodes: u64 = result.iter().map(|r| r.2.nodes).sum();
    let tris: u64 = result.iter().map(|r| r.2.triangles).sum();
    let n = rays.len() as f64;
    println!(
        "{{\"mesh\":\"{}\",\"rays_file\":\"{}\",\"accel\":\"{}\",\"triangles\":{},\"vertices\":{},\"rays\":{},\"threads\":{},\"build_seconds\":{:.6},\"trace_seconds\":{:.6},\"mrays_per_s\":{:.4},\"mrays_per_cpu_s\":{:.4},\"hits\":{},\"sum_t\":{:.10},\"memory_bytes\":{},\"nodes_per_ray\":{:.2},\"triangles_per_ray\":{:.2},\"reps\":{},\"reps_consistent\":{},\"load_mesh_seconds\":{:.3},\"load_rays_seconds\":{:.3}}}",
        a.mesh.display(),
        a.rays.display(),
        accel.name(),
        mesh.indices.len(),
        mesh.positions.len(),
        rays.len(),
        threads,
        build_seconds,
        best,
        n / best / 1e6,
        n / best_cpu / 1e6,
        hits,
        sum_t,
        accel.memory_bytes(),
        nodes as f64 / n,
        tris as f64 / n,
        a.reps,
        consistent,
        load_mesh_seconds,
        load_rays_seconds
    );
    Ok(())
}

/// Per block of rays: hits, sum of t, traversal counters, CPU seconds.
type Block = (u64, f64, TraversalStats, f64);

/// CPU time of the calling thread, as embree_files_bench measures it (robust to
/// time slicing on a shared machine).
fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return 0.0;
    }
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}

fn read_rays(path: &std::path::Path) -> Result<Vec<TriRay>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    if bytes.len() % 24 != 0 {
        return Err(format!(
            "{}: size {} is not a multiple of 24 bytes (ox oy oz dx dy dz as float32)",
            path.display(),
            bytes.len()
        ));
    }
    Ok(bytes
        .chunks_exact(24)
        .map(|c| {
            let f =
                |i: usize| f32::from_le_bytes([c[i * 4], c[i * 4 + 1], c[i * 4 + 2], c[i * 4 + 3]]);
            TriRay {
                origin: [f(0), f(1), f(2)],
                direction: [f(3), f(4), f(5)],
                t_min: 0.0,
                t_max: f32::INFINITY,
            }
        })
        .collect())
}

/// The distance to a triangle's plane in double precision (for checking sums).
fn exact_t(mesh: &TriangleMesh, r: &TriRay, tri: u32) -> f64 {
    let p = mesh.corners(tri as usize).map(|c| c.map(f64::from));
    let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
    let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
    let n = [
        e1[1] * e2[2] - e1[2] * e2[1],
        e1[2] * e2[0] - e1[0] * e2[2],
        e1[0] * e2[1] - e1[1] * e2[0],
    ];
    let o = r.origin.map(f64::from);
    let d = r.direction.map(f64::from);
    let num = n[0] * (p[0][0] - o[0]) + n[1] * (p[0][1] - o[1]) + n[2] * (p[0][2] - o[2]);
    let den = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
    num / den
}

/// `luz bench photons SCENE [--photons N] [--threads T] [--max-depth D]`: trace
/// photons from the scene's lights (issue 13's photon pass), build the caustic
/// and global maps, and print one JSON line: the time, photons per second, how
/// many each map holds, the flux emitted and stored, where the caustic photons
/// lie (their mean and spread), and a hash of both maps (the same on any
/// thread count).
fn photons(args: &[String]) -> Result<(), String> {
    let mut scene_path = None;
    let mut count = 1_000_000usize;
    let mut threads = 0usize;
    let mut max_depth = 8u32;
    let mut i = 0;
    while i < args.len() {
        let a = args[i].as_str();
        match a {
            "--photons" => {
                count = value(args, &mut i)?
                    .parse()
                    .map_err(|_| "--photons takes a number")?
            }
            "--threads" => {
                threads = value(args, &mut i)?
                    .parse()
                    .map_err(|_| "--threads takes a number")?
            }
            "--max-depth" => {
                max_depth = value(args, &mut i)?
                    .parse()
                    .map_err(|_| "--max-depth takes a number")?
            }
            _ if scene_path.is_none() && !a.starts_with("--") => {
                scene_path = Some(PathBuf::from(a))
            }
            _ => return Err(format!("unknown option {a}")),
        }
        i += 1;
    }
    let scene_path = scene_path
        .ok_or("usage: luz bench photons SCENE.pov [--photons N] [--threads T] [--max-depth D]")?;
    let parsed = luz_pov::parse_file(&scene_path, &luz_pov::ParseOptions::default());
    let Some(scene) = parsed.scene else {
        return Err(format!("{} does not parse", scene_path.display()));
    };
    let world = luz_render::world::World::build(&scene);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    let threads = pool.current_num_threads();
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let t = Instant::now();
    let maps = pool.install(|| {
        luz_render::photons::trace(
            &world,
            &scene,
            luz_render::photons::PhotonOptions {
                count,
                max_depth,
                seed: 0,
                media: true,
            },
            &cancel,
        )
    })?;
    let seconds = t.elapsed().as_secs_f64();
    let flux = |m: &luz_render::photon_map::PhotonMap| {
        let mut f = [0.0f64; 3];
        for p in m.photons() {
            let c = p.power();
            for k in 0..3 {
                f[k] += f64::from(c[k]);
            }
        }
        f
    };
    let spread = |m: &luz_render::photon_map::PhotonMap| {
        let n = m.len().max(1) as f64;
        let mut mean = [0.0f64; 3];
        for p in m.photons() {
            for (acc, x) in mean.iter_mut().zip(p.position) {
                *acc += f64::from(x) / n;
            }
        }
        let mut sd = [0.0f64; 3];
        for p in m.photons() {
            for k in 0..3 {
                sd[k] += (f64::from(p.position[k]) - mean[k]).powi(2) / n;
            }
        }
        (mean, sd.map(f64::sqrt))
    };
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for m in [&maps.caustic, &maps.global, &maps.volume] {
        for p in m.photons() {
            for b in p
                .position
                .iter()
                .flat_map(|x| x.to_le_bytes())
                .chain(p.power)
                .chain([p.theta, p.phi, p.axis])
            {
                hash = (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    let (c_mean, c_sd) = spread(&maps.caustic);
    let e = maps.emitted_flux;
    println!(
        "{{\"photons\": {count}, \"threads\": {threads}, \"seconds\": {seconds:.4}, \"photons_per_second\": {:.0}, \"caustic\": {}, \"global\": {}, \"volume\": {}, \"emitted_flux\": [{:.6}, {:.6}, {:.6}], \"caustic_flux\": {:?}, \"global_flux\": {:?}, \"caustic_mean\": {c_mean:?}, \"caustic_spread\": {c_sd:?}, \"hash\": \"{hash:016x}\"}}",
        count as f64 / seconds,
        maps.caustic.len(),
        maps.global.len(),
        maps.volume.len(),
        e.r,
        e.g,
        e.b,
        flux(&maps.caustic),
        flux(&maps.global),
    );
    Ok(())
}
