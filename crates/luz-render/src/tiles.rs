//! The finished tiles of a classic render, pass by pass (the centres, corners
//! and supersampling passes of POV-Ray's antialiasing), kept so that an
//! interrupted render can be continued (`+C`, `--resume`): every tile is a
//! pure function of the scene, the settings and the passes before it, so the
//! tiles computed later complete the image exactly as an uninterrupted render
//! would have.
//!
//! Values are kept as `f64`: the later passes read the earlier ones (which
//! pixels to supersample), and a rounding would change their choices.

use luz_math::Vec3;

/// File signature of a checkpoint.
const MAGIC: &[u8; 10] = b"LUZTILES1\n";

/// Finished tiles, per pass in the order the render runs them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TileStore {
    /// What the render's settings and scene hash to: a checkpoint of other
    /// settings is refused.
    pub fingerprint: u64,
    /// Per pass, per tile in row-major tile order: its pixels, if it finished.
    pub(crate) passes: Vec<Vec<Option<Vec<Vec3>>>>,
    /// The pass the render is at (not saved).
    pub(crate) next: usize,
}

impl TileStore {
    /// An empty store for a render of settings that hash to `fingerprint`.
    pub fn new(fingerprint: u64) -> TileStore {
        TileStore {
            fingerprint,
            ..TileStore::default()
        }
    }

    /// Tiles finished, over all passes.
    pub fn finished_tiles(&self) -> usize {
        self.passes.iter().flatten().filter(|t| t.is_some()).count()
    }

    /// The saved tiles of the next pass (empty when none), taken out.
    pub(crate) fn take_next(&mut self) -> Vec<Option<Vec<Vec3>>> {
        let k = self.next;
        self.next += 1;
        self.passes
            .get_mut(k)
            .map(std::mem::take)
            .unwrap_or_default()
    }

    /// Put back the tiles of the pass [`TileStore::take_next`] took.
    pub(crate) fn put_back(&mut self, tiles: Vec<Option<Vec<Vec3>>>) {
        let k = self.next - 1;
        if self.passes.len() <= k {
            self.passes.resize(k + 1, Vec::new());
        }
        self.passes[k] = tiles;
    }

    /// The checkpoint's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&self.fingerprint.to_le_bytes());
        b.extend_from_slice(&(self.passes.len() as u32).to_le_bytes());
        for pass in &self.passes {
            b.extend_from_slice(&(pass.len() as u32).to_le_bytes());
            for tile in pass {
                match tile {
                    None => b.push(0),
                    Some(v) => {
                        b.push(1);
                        b.extend_from_slice(&(v.len() as u32).to_le_bytes());
                        for c in v {
                            for x in [c.x, c.y, c.z] {
                                b.extend_from_slice(&x.to_le_bytes());
                            }
                        }
                    }
                }
            }
        }
        let sum = checksum(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// A store from checkpoint bytes, refused when damaged or made for other
    /// settings (another `fingerprint`).
    pub fn from_bytes(bytes: &[u8], fingerprint: u64) -> Result<TileStore, String> {
        let damaged = || "the checkpoint is damaged (or not one of luz's)".to_string();
        if bytes.len() < MAGIC.len() + 8 + 4 + 8 || &bytes[..MAGIC.len()] != MAGIC {
            return Err(damaged());
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        if checksum(body).to_le_bytes() != sum {
            return Err(damaged());
        }
        let mut r = Reader {
            b: body,
            at: MAGIC.len(),
        };
        let fp = r.u64().ok_or_else(damaged)?;
        if fp != fingerprint {
            return Err(
                "the checkpoint was made for another scene or other settings: render again without continuing"
                    .into(),
            );
        }
        let n = r.u32().ok_or_else(damaged)? as usize;
        let mut passes = Vec::with_capacity(n.min(64));
        for _ in 0..n {
            let tiles = r.u32().ok_or_else(damaged)? as usize;
            let mut pass = Vec::with_capacity(tiles.min(1 << 20));
            for _ in 0..tiles {
                match r.u8().ok_or_else(damaged)? {
                    0 => pass.push(None),
                    1 => {
                        let len = r.u32().ok_or_else(damaged)? as usize;
                        let mut v = Vec::with_capacity(len.min(1 << 16));
                        for _ in 0..len {
                            let (x, y, z) = (r.f64(), r.f64(), r.f64());
                            v.push(Vec3::new(
                                x.ok_or_else(damaged)?,
                                y.ok_or_else(damaged)?,
                                z.ok_or_else(damaged)?,
                            ));
                        }
                        pass.push(Some(v));
                    }
                    _ => return Err(damaged()),
                }
            }
            passes.push(pass);
        }
        if r.at != body.len() {
            return Err(damaged());
        }
        Ok(TileStore {
            fingerprint,
            passes,
            next: 0,
        })
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let s = self.b.get(self.at..self.at + N)?;
        self.at += N;
        s.try_into().ok()
    }
    fn u8(&mut self) -> Option<u8> {
        self.take::<1>().map(|b| b[0])
    }
    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take().map(u64::from_le_bytes)
    }
    fn f64(&mut self) -> Option<f64> {
        self.take().map(f64::from_le_bytes)
    }
}

/// FNV-1a over a checkpoint's bytes.
pub(crate) fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &v| {
        (h ^ u64::from(v)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_store_comes_back_from_its_bytes_and_refuses_damage_and_other_settings() {
        let mut s = TileStore::new(42);
        let _ = s.take_next();
        s.put_back(vec![Some(vec![Vec3::new(0.1, -2.0, 1e300)]), None]);
        let _ = s.take_next();
        s.put_back(vec![None, Some(vec![Vec3::splat(0.5); 3])]);
        let b = s.to_bytes();
        let back = TileStore::from_bytes(&b, 42).expect("reads back");
        assert_eq!(back.passes, s.passes);
        assert_eq!(back.finished_tiles(), 2);
        assert!(TileStore::from_bytes(&b, 43)
            .unwrap_err()
            .contains("other settings"));
        for cut in [0, 5, b.len() / 2, b.len() - 1] {
            assert!(
                TileStore::from_bytes(&b[..cut], 42).is_err(),
                "cut at {cut}"
            );
        }
        let mut flipped = b.clone();
        flipped[30] ^= 1;
        assert!(TileStore::from_bytes(&flipped, 42).is_err());
    }
}
