//! Bonn University's DFMF BTF files (`!DFMF08FC…`, the UBO2014 database's `.btf`): a reader
//! that turns them into weft's [`Btf`], and a writer (for round-trip tests and for handing weft
//! captures to Bonn's tools).
//!
//! Layout, little-endian: a 10-byte signature (`!DFMF08FCR`: the trailing `R` means a rotations
//! block follows the sampling); the meta block (`u32` size, `u32` version, three `char[80]`,
//! `f32` ppmm, `f32[3]` rgb scale; from version 2 a `u32` cosine flag, from 3 a `u32` length
//! and XML, from 4 a `u32` channel count and per channel `u32` length + name); the sampling (`u32` views, per
//! view `f32` θ, φ in radians, `u32` lights and their θ, φ — every view must list the same
//! lights); `u32` width, height; with `R`, `u32` count + 3×3 `f32` each; then `u32` components,
//! `i32` colour model, `f32[3]` mean, `f32[9]` transform, and per channel a `u8` scalar size
//! (2 half, 4 f32, 8 f64), `u32` n_comp, rows, cols, S[n_comp], U[rows·n_comp] and
//! S·V[cols·n_comp] (component index fastest), value(row, col) = Σ_k U[row,k]·SV[col,k], rows =
//! views·lights (index view·nL + light), cols = W·H (index y·W + x, as btflib's texture decoder
//! reshapes them). If rows = W·H instead, the two factors are swapped, as btflib allows.
//!
//! Colour models: 0 RGB, 1 YUV, 3 PCA (x·T + mean), 4 YCoCg, 9 Y in log + UV, 10 all in log,
//! 11 Y in log with U/Y and V/Y, 12 RGB in log; the logarithms are value = exp(x) − ε with
//! ε = 1e-5. Model 11 stores U/(Y + ε), so U = u·(Y + ε) = u·exp(y): the form that stays finite at
//! Y = 0 (the encoder must divide by Y + ε to avoid dividing by zero; a reader multiplying by Y
//! alone would lose ε·u, a relative error of ε/Y, large in the dark texels where it matters).
//!
//! Cosine: with the cosine flag set the data already carry cosθ_light (btflib divides it out
//! to get an ABRDF); weft's B keeps the cosine, so such values are taken as they are. With the
//! flag clear the data are cosine-free, and weft multiplies by cosθ_light. Linear models are
//! re-encoded exactly (geometry maps = the channels' S·V side by side, angular factors = their
//! U through the colour matrix, a constant term for PCA's mean); logarithmic ones are decoded
//! to the full matrix and refactorized (see [`svd`](super::svd)) with as many terms as the file
//! had, so spatial filtering of the maps stays exact.

use super::{Btf, BtfData, Direction, Dome};
use glam::Vec3;

/// The DFMF signature without its last byte (`R` when rotations follow).
const SIGNATURE: &[u8; 9] = b"!DFMF08FC";
/// The logarithm offset of models 9–12.
pub const LOG_EPSILON: f32 = 1e-5;
/// btflib's YUV → RGB matrix, row = output channel.
const YUV_TO_RGB: [[f32; 3]; 3] = [
    [1.0, 0.0, 1.13983],
    [1.0, -0.39465, -0.5806],
    [1.0, 2.03211, 0.0],
];
/// btflib's YCoCg → RGB matrix.
const YCOCG_TO_RGB: [[f32; 3]; 3] = [[1.0, 1.0, -1.0], [1.0, 0.0, 1.0], [1.0, -1.0, -1.0]];
/// Most directions a dome may list (UBO2014 has 151).
const MAX_DIRECTIONS: u32 = 100_000;

/// What a DFMF header says besides the data, kept for `weft btf info`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DfmfMeta {
    /// Meta block version.
    pub version: u32,
    /// Colour model number.
    pub color_model: i32,
    /// Whether the data carry cosθ_light.
    pub cosine: bool,
    /// The header's RGB scale factor (recorded, not applied, as btflib's decoders do).
    pub rgb_scale: [f32; 3],
    /// Components per channel.
    pub components: Vec<u32>,
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if self.bytes.len() - self.pos < n {
            return Err(format!(
                "truncated at byte {} reading {what} ({n} bytes needed, {} left)",
                self.pos,
                self.bytes.len() - self.pos
            ));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().unwrap()))
    }
    fn i32(&mut self, what: &str) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.take(4, what)?.try_into().unwrap()))
    }
    fn f32(&mut self, what: &str) -> Result<f32, String> {
        Ok(f32::from_le_bytes(self.take(4, what)?.try_into().unwrap()))
    }
    /// `n` scalars of `size` bytes as f32.
    fn scalars(&mut self, n: usize, size: u8, what: &str) -> Result<Vec<f32>, String> {
        let bytes = self.take(n.checked_mul(size as usize).ok_or("size overflows")?, what)?;
        Ok(match size {
            2 => bytes
                .chunks_exact(2)
                .map(|b| half::f16::from_le_bytes([b[0], b[1]]).to_f32())
                .collect(),
            4 => bytes
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
                .collect(),
            _ => bytes
                .chunks_exact(8)
                .map(|b| f64::from_le_bytes(b.try_into().unwrap()) as f32)
                .collect(),
        })
    }
}

/// One channel's factors as stored.
struct Channel {
    n: usize,
    /// Angular side, pairs × n (component fastest).
    angular: Vec<f32>,
    /// Spatial side (S·V), texels × n.
    spatial: Vec<f32>,
}

fn read_dome(r: &mut Reader, n: u32, what: &str) -> Result<Vec<Direction>, String> {
    (0..n)
        .map(|_| {
            let t = r.f32(what)?;
            let p = r.f32(what)?;
            if !(t.is_finite() && p.is_finite()) {
                return Err(format!("{what}: a direction is not finite"));
            }
            Ok(Direction::new(t, p))
        })
        .collect()
}

/// Decodes a DFMF file into weft's BTF (the values in linear RGB, cosine included) and its
/// header; every failure is one line naming what was being read.
pub fn decode(bytes: &[u8]) -> Result<(Btf, DfmfMeta), String> {
    let mut r = Reader { bytes, pos: 0 };
    let sig = r.take(10, "signature")?;
    if &sig[..9] != SIGNATURE {
        return Err(format!(
            "not a DFMF BTF (signature `{}`, expected `!DFMF08FCR`)",
            String::from_utf8_lossy(sig).escape_default()
        ));
    }
    let rotations = sig[9] == b'R';
    // Meta block.
    let meta_start = r.pos;
    let meta_size = r.u32("meta size")? as usize;
    let version = r.u32("meta version")?;
    r.take(240, "meta strings")?;
    let _ppmm = r.f32("ppmm")?;
    let rgb_scale = [
        r.f32("rgb scale")?,
        r.f32("rgb scale")?,
        r.f32("rgb scale")?,
    ];
    let cosine = version > 1 && r.u32("cosine flag")? != 0;
    if version > 2 {
        let n = r.u32("XML length")? as usize;
        r.take(n, "XML")?;
    }
    let mut channels_n = 3;
    if version > 3 {
        channels_n = r.u32("channel count")?;
        for _ in 0..channels_n.min(1024) {
            let n = r.u32("channel name length")? as usize;
            r.take(n, "channel name")?;
        }
    }
    if r.pos - meta_start != meta_size {
        return Err(format!(
            "meta block says {meta_size} bytes but holds {}",
            r.pos - meta_start
        ));
    }
    if channels_n != 3 {
        return Err(format!("{channels_n} colour channels; weft reads 3"));
    }
    // Sampling.
    let nv = r.u32("view count")?;
    if nv == 0 || nv > MAX_DIRECTIONS {
        return Err(format!("{nv} views"));
    }
    let mut views = Vec::with_capacity(nv as usize);
    let mut lights: Option<Vec<Direction>> = None;
    for _ in 0..nv {
        views.extend(read_dome(&mut r, 1, "view direction")?);
        let nl = r.u32("light count")?;
        if nl == 0 || nl > MAX_DIRECTIONS {
            return Err(format!("{nl} lights"));
        }
        let l = read_dome(&mut r, nl, "light directions")?;
        match &lights {
            None => lights = Some(l),
            Some(first) if *first == l => {}
            Some(_) => {
                return Err(
                    "views list different light directions; weft needs one light set".into(),
                )
            }
        }
    }
    let lights = lights.unwrap_or_default();
    let width = r.u32("width")? as usize;
    let height = r.u32("height")? as usize;
    if width == 0 || height == 0 || width > 1 << 16 || height > 1 << 16 {
        return Err(format!("{width}×{height} texels"));
    }
    if rotations {
        let n = r.u32("rotation count")? as usize;
        r.take(
            n.checked_mul(36).ok_or("rotation count overflows")?,
            "rotations",
        )?;
    }
    let _components = r.u32("component count")?;
    let model = r.i32("colour model")?;
    let mean = [
        r.f32("colour mean")?,
        r.f32("colour mean")?,
        r.f32("colour mean")?,
    ];
    let mut transform = [0.0f32; 9];
    for t in &mut transform {
        *t = r.f32("colour transform")?;
    }
    let (texels, pairs) = (width * height, views.len() * lights.len());
    let mut channels = Vec::new();
    for c in 0..3 {
        let size = r.u8("scalar size")?;
        if ![2, 4, 8].contains(&size) {
            return Err(format!(
                "channel {c}: scalar size {size}, expected 2, 4 or 8"
            ));
        }
        let n = r.u32("component count")? as usize;
        let rows = r.u32("row count")? as usize;
        let cols = r.u32("column count")? as usize;
        let swapped = rows == texels && cols == pairs && rows != pairs;
        if !swapped && (rows != pairs || cols != texels) {
            return Err(format!(
                "channel {c}: {rows}×{cols} matrix, expected {pairs} pairs × {texels} texels"
            ));
        }
        if n == 0 || n > rows.min(cols) {
            return Err(format!("channel {c}: {n} components"));
        }
        let need = ((rows + cols) * n) as u64 * 4;
        weft_synth::memory::check("reading this BTF", need.saturating_mul(3))?;
        let _s = r.scalars(n, size, "singular values")?;
        let u = r.scalars(rows * n, size, "U")?;
        let sv = r.scalars(cols * n, size, "S·V")?;
        let (angular, spatial) = if swapped { (sv, u) } else { (u, sv) };
        if angular.iter().chain(&spatial).any(|x| !x.is_finite()) {
            return Err(format!("channel {c}: a value is not finite"));
        }
        channels.push(Channel {
            n,
            angular,
            spatial,
        });
    }
    let views = Dome {
        name: "imported".into(),
        directions: views,
    };
    let lights = Dome {
        name: "imported".into(),
        directions: lights,
    };
    views
        .validate()
        .map_err(|e| format!("view sampling: {e}"))?;
    lights
        .validate()
        .map_err(|e| format!("light sampling: {e}"))?;
    let cos_l: Vec<f32> = lights.vectors().iter().map(|v| v.z.max(0.0)).collect();
    // The factor cosine conversion applies per light: 1 with the flag, cosθ_light without.
    let light_scale = |l: usize| if cosine { 1.0 } else { cos_l[l] };
    let nl = lights.len();
    let meta = DfmfMeta {
        version,
        color_model: model,
        cosine,
        rgb_scale,
        components: channels.iter().map(|c| c.n as u32).collect(),
    };
    let linear = match model {
        0 => Some((ident(), None)),
        1 => Some((YUV_TO_RGB, None)),
        // PCA: rgb_r = Σ_c x_c T[c][r] + mean_r (btflib multiplies row vectors by T).
        3 => Some((
            [0, 1, 2].map(|r| [0, 1, 2].map(|c| transform[c * 3 + r])),
            Some(Vec3::from(mean)),
        )),
        4 => Some((YCOCG_TO_RGB, None)),
        9..=12 => None,
        m => {
            return Err(format!(
                "colour model {m} is not supported (0, 1, 3, 4, 9–12 are)"
            ))
        }
    };
    let mut btf = Btf {
        views,
        lights,
        width,
        height,
        data: BtfData::Full(Vec::new()),
        error: None,
    };
    if let Some((m, mean)) = linear {
        let terms: usize = channels.iter().map(|c| c.n).sum::<usize>() + mean.is_some() as usize;
        let mut maps = vec![0.0f32; texels * terms];
        let mut factors = vec![0.0f32; pairs * terms * 3];
        let mut k0 = 0;
        for (c, ch) in channels.iter().enumerate() {
            for t in 0..texels {
                maps[t * terms + k0..t * terms + k0 + ch.n]
                    .copy_from_slice(&ch.spatial[t * ch.n..(t + 1) * ch.n]);
            }
            for p in 0..pairs {
                let s = light_scale(p % nl);
                for k in 0..ch.n {
                    let u = ch.angular[p * ch.n + k] * s;
                    for (rgb, row) in m.iter().enumerate() {
                        factors[(p * terms + k0 + k) * 3 + rgb] = u * row[c];
                    }
                }
            }
            k0 += ch.n;
        }
        if let Some(mean) = mean {
            for t in 0..texels {
                maps[t * terms + k0] = 1.0;
            }
            for p in 0..pairs {
                let v = mean * light_scale(p % nl);
                factors[(p * terms + k0) * 3..(p * terms + k0) * 3 + 3]
                    .copy_from_slice(&v.to_array());
            }
        }
        btf.data = BtfData::Factored {
            terms,
            maps,
            factors,
        };
    } else {
        weft_synth::memory::check(
            "re-encoding this logarithmic BTF",
            (texels * pairs * 3) as u64 * 8,
        )?;
        let mut full = vec![0.0f32; texels * pairs * 3];
        let dot = |ch: &Channel, p: usize, t: usize| -> f32 {
            let a = &ch.angular[p * ch.n..(p + 1) * ch.n];
            let s = &ch.spatial[t * ch.n..(t + 1) * ch.n];
            a.iter().zip(s).map(|(x, y)| x * y).sum()
        };
        for t in 0..texels {
            for p in 0..pairs {
                let x = [0, 1, 2].map(|c| dot(&channels[c], p, t));
                let rgb = decode_log(model, x) * light_scale(p % nl);
                full[t * pairs * 3 + p * 3..t * pairs * 3 + p * 3 + 3]
                    .copy_from_slice(&rgb.to_array());
            }
        }
        btf.data = BtfData::Full(full);
        let terms = meta.components.iter().sum::<u32>() as usize;
        btf = btf.compress(terms, 0x0dfa_f000)?.0;
    }
    btf.validate()?;
    Ok((btf, meta))
}

fn ident() -> [[f32; 3]; 3] {
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}

fn apply(m: &[[f32; 3]; 3], x: [f32; 3]) -> Vec3 {
    Vec3::from(m.map(|row| row[0] * x[0] + row[1] * x[1] + row[2] * x[2]))
}

/// Linear RGB from one stored triple of a logarithmic model (9–12).
fn decode_log(model: i32, x: [f32; 3]) -> Vec3 {
    let e = LOG_EPSILON;
    match model {
        9 => apply(&YUV_TO_RGB, [x[0].exp() - e, x[1], x[2]]),
        10 => {
            let s = |v: f32| v.signum() * (v.abs().exp() * e);
            apply(&YUV_TO_RGB, [x[0].exp() - e, s(x[1]), s(x[2])])
        }
        11 => {
            let y1 = x[0].exp();
            apply(&YUV_TO_RGB, [y1 - e, x[1] * y1, x[2] * y1])
        }
        _ => Vec3::from(x.map(|v| v.exp() - e)),
    }
}

/// Inverse of [`decode_log`] for the writer (models 11 and 12), and of the linear matrices.
fn encode_value(model: i32, rgb: Vec3) -> [f32; 3] {
    let inv = |m: &[[f32; 3]; 3]| {
        let a = glam::Mat3::from_cols_array_2d(m).transpose().inverse();
        a * rgb
    };
    match model {
        0 => rgb.to_array(),
        1 => inv(&YUV_TO_RGB).to_array(),
        11 => {
            let yuv = inv(&YUV_TO_RGB);
            let y1 = yuv.x + LOG_EPSILON;
            [y1.ln(), yuv.y / y1, yuv.z / y1]
        }
        _ => rgb.to_array().map(|v| (v + LOG_EPSILON).ln()),
    }
}

/// Encodes `btf` as a DFMF file in colour `model` (0, 1, 11 or 12) with `scalar_size`-byte
/// scalars (2 or 4), one full-rank SVD per channel; `cosine` sets the cosine flag (without
/// it the stored values are divided by cosθ_light). Values must be ≥ 0 for the log models.
pub fn encode(btf: &Btf, model: i32, scalar_size: u8, cosine: bool) -> Result<Vec<u8>, String> {
    if ![0, 1, 11, 12].contains(&model) || ![2, 4].contains(&scalar_size) {
        return Err(format!(
            "cannot write model {model} with {scalar_size}-byte scalars"
        ));
    }
    let (texels, pairs, nl) = (btf.texels(), btf.pairs(), btf.lights.len());
    let cos_l: Vec<f32> = btf.lights.vectors().iter().map(|v| v.z).collect();
    let mut out = Vec::new();
    let push_u32 = |o: &mut Vec<u8>, v: u32| o.extend_from_slice(&v.to_le_bytes());
    let push_f32 = |o: &mut Vec<u8>, v: f32| o.extend_from_slice(&v.to_le_bytes());
    out.extend_from_slice(b"!DFMF08FCR");
    let mut meta = Vec::new();
    push_u32(&mut meta, 2);
    meta.extend_from_slice(&[0u8; 240]);
    push_f32(&mut meta, 1.0);
    for _ in 0..3 {
        push_f32(&mut meta, 1.0);
    }
    push_u32(&mut meta, cosine as u32);
    push_u32(&mut out, meta.len() as u32 + 4);
    out.extend_from_slice(&meta);
    push_u32(&mut out, btf.views.len() as u32);
    for v in &btf.views.directions {
        push_f32(&mut out, v.theta);
        push_f32(&mut out, v.phi);
        push_u32(&mut out, nl as u32);
        for l in &btf.lights.directions {
            push_f32(&mut out, l.theta);
            push_f32(&mut out, l.phi);
        }
    }
    push_u32(&mut out, btf.width as u32);
    push_u32(&mut out, btf.height as u32);
    push_u32(&mut out, 0); // no rotations
                           // Per channel: the pairs × texels matrix in the model's space.
    let mut chans = vec![vec![0.0f32; pairs * texels]; 3];
    for t in 0..texels {
        for p in 0..pairs {
            let mut v = btf.value(t, p / nl, p % nl);
            if !cosine {
                v /= cos_l[p % nl].max(1e-6);
            }
            let x = encode_value(model, v);
            for c in 0..3 {
                chans[c][p * texels + t] = x[c];
            }
        }
    }
    let rank = pairs.min(texels);
    push_u32(&mut out, rank as u32);
    out.extend_from_slice(&model.to_le_bytes());
    for _ in 0..3 {
        push_f32(&mut out, 0.0);
    }
    for v in ident().iter().flatten() {
        push_f32(&mut out, *v);
    }
    for ch in &chans {
        let f = super::svd::factorize(ch, pairs, texels, rank, 1)?;
        out.push(scalar_size);
        for v in [f.terms, pairs, texels] {
            push_u32(&mut out, v as u32);
        }
        let scalar = |o: &mut Vec<u8>, v: f32| {
            if scalar_size == 2 {
                o.extend_from_slice(&half::f16::from_f32(v).to_le_bytes());
            } else {
                o.extend_from_slice(&v.to_le_bytes());
            }
        };
        for &s in &f.singular_values {
            scalar(&mut out, s);
        }
        // U = maps (pairs × K, S included — the reader uses U·SVᵀ, so where S goes is free).
        for &u in &f.maps {
            scalar(&mut out, u);
        }
        for t in 0..texels {
            for k in 0..f.terms {
                scalar(&mut out, f.factors[k * texels + t]);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::test_btf::analytic;
    use super::*;

    fn max_rel(a: &Btf, b: &Btf) -> f32 {
        let (x, y) = (a.matrix(), b.matrix());
        let scale = x.iter().fold(0.0f32, |m, v| m.max(v.abs()));
        x.iter()
            .zip(&y)
            .fold(0.0f32, |m, (p, q)| m.max((p - q).abs()))
            / scale
    }

    #[test]
    fn every_model_round_trips() {
        let b = analytic(&Dome::coarse(), 4, 3);
        for model in [0, 1, 11, 12] {
            for (size, tol) in [(4u8, 2e-4f32), (2, 4e-3)] {
                for cosine in [true, false] {
                    let bytes = encode(&b, model, size, cosine).unwrap();
                    let (back, meta) = decode(&bytes).unwrap();
                    assert_eq!(meta.color_model, model);
                    assert_eq!(meta.cosine, cosine);
                    let e = max_rel(&b, &back);
                    assert!(e < tol, "model {model}, {size}-byte, cosine {cosine}: {e}");
                }
            }
        }
    }

    #[test]
    fn corrupt_and_truncated_files_are_one_line_errors() {
        let b = analytic(&Dome::coarse(), 2, 2);
        let bytes = encode(&b, 1, 4, true).unwrap();
        assert!(decode(b"!DFMF08FCRxx").unwrap_err().contains("truncated"));
        assert!(decode(b"!FMF12FCER ").unwrap_err().contains("not a DFMF"));
        for cut in [5, 20, 300, bytes.len() / 2, bytes.len() - 1] {
            let e = decode(&bytes[..cut]).unwrap_err();
            assert!(!e.contains('\n') && e.contains("truncated"), "{cut}: {e}");
        }
        // The colour model: after signature, meta block, sampling, size, rotations, count.
        let n = b.views.len();
        let at = 10 + 4 + 264 + 4 + n * (12 + 8 * n) + 8 + 4 + 4;
        assert_eq!(bytes[at..at + 4], 1i32.to_le_bytes());
        let mut bad = bytes.clone();
        bad[at..at + 4].copy_from_slice(&7i32.to_le_bytes());
        assert!(decode(&bad).unwrap_err().contains("colour model 7"));
        let mut bad = bytes.clone();
        bad[at + 4 + 12 + 36] = 3; // channel 0's scalar size
        assert!(decode(&bad).unwrap_err().contains("scalar size 3"));
    }
}
