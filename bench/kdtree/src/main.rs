//! Build a photon map of N photons on the six faces of a box (as photons lie on
//! surfaces), then time Q k-nearest queries at points near those faces, by luz's
//! left-balanced heap-order kd-tree and by kiddo's `ImmutableKdTree` over the same
//! points, on one thread. Prints one line each and the ratio; the two must find
//! the same k-th distances.
use std::num::NonZero;
use std::time::Instant;

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use luz_render::photon_map::{Nearest, Photon, PhotonMap};
use luz_render::sampling::SampleRng;

fn on_box(rng: &mut SampleRng) -> [f32; 3] {
    let face = (rng.next_f64() * 6.0) as usize % 6;
    let (u, v) = (
        rng.next_f64() as f32 * 2.0 - 1.0,
        rng.next_f64() as f32 * 2.0 - 1.0,
    );
    let s = if face.is_multiple_of(2) { -1.0 } else { 1.0 };
    match face / 2 {
        0 => [s, u, v],
        1 => [u, s, v],
        _ => [u, v, s],
    }
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let n = args.first().copied().unwrap_or(1_000_000);
    let q = args.get(1).copied().unwrap_or(200_000);
    let k = args.get(2).copied().unwrap_or(50);
    let mut rng = SampleRng::from_seed(1);
    let points: Vec<[f32; 3]> = (0..n).map(|_| on_box(&mut rng)).collect();
    let queries: Vec<[f32; 3]> = (0..q)
        .map(|_| {
            let p = on_box(&mut rng);
            p.map(|x| x + (rng.next_f64() as f32 - 0.5) * 0.01)
        })
        .collect();

    let photons: Vec<Photon> = points
        .iter()
        .map(|&p| Photon::new(p, [1.0, 1.0, 1.0], [0.0, 0.0, 1.0]))
        .collect();
    let t = Instant::now();
    let map = PhotonMap::build(photons);
    let luz_build = t.elapsed().as_secs_f64();
    let mut out = Nearest::with_capacity(k);
    let t = Instant::now();
    let mut luz_sum = 0.0f64;
    for p in &queries {
        map.nearest(*p, k, f32::INFINITY, &mut out);
        luz_sum += f64::from(out.farthest().unwrap_or(0.0));
    }
    let luz_query = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let tree: ImmutableKdTree<f32, 3> = ImmutableKdTree::new_from_slice(&points);
    let kiddo_build = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut kiddo_sum = 0.0f64;
    let kk = NonZero::new(k).expect("k > 0");
    for p in &queries {
        let found = tree.nearest_n::<SquaredEuclidean>(p, kk);
        kiddo_sum += f64::from(found.iter().map(|f| f.distance).fold(0.0f32, f32::max));
    }
    let kiddo_query = t.elapsed().as_secs_f64();

    println!("{n} photons on a box's faces, {q} queries of k = {k}, one thread");
    println!(
        "luz PhotonMap:        build {luz_build:.3} s, {:.0} queries/s",
        q as f64 / luz_query
    );
    println!(
        "kiddo ImmutableKdTree: build {kiddo_build:.3} s, {:.0} queries/s",
        q as f64 / kiddo_query
    );
    println!(
        "queries: luz {:.2}x kiddo's rate; k-th distances agree: {}",
        kiddo_query / luz_query,
        (luz_sum - kiddo_sum).abs() <= 1e-6 * luz_sum.abs().max(1.0)
    );
}
