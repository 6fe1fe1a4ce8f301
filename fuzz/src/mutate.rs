//! The mutator: stacks of byte-level edits (AFL's havoc stage, re-implemented: bit flips,
//! interesting bytes and words, block insert/delete/duplicate, splices with other seeds) and
//! text-level edits for the text formats (numbers replaced by extreme values, lines duplicated,
//! dropped or swapped). Hand-written: the crates that do this need nightly or a C toolchain.

/// A small PCG32 generator: the mutator's only source of randomness, seeded by `--seed`.
pub struct Rng(u64);

impl Rng {
    /// A generator for `seed`.
    pub fn new(seed: u64) -> Rng {
        let mut r = Rng(seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407));
        r.next();
        r
    }

    /// The next 32 random bits.
    pub fn next(&mut self) -> u32 {
        let old = self.0;
        self.0 = old
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        xorshifted.rotate_right((old >> 59) as u32)
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next() as u64 * n as u64) >> 32) as usize
    }
}

const BYTES: [u8; 10] = [0, 1, 0x7f, 0x80, 0xff, b'\n', b'"', b'[', b'{', b'-'];
const WORDS: [u32; 12] = [
    0,
    1,
    0x7f,
    0xff,
    0x7fff,
    0xffff,
    40000,
    0x7fff_ffff,
    0x8000_0000,
    0xffff_ffff,
    0x0001_0000,
    16384,
];
const NUMBERS: [&str; 18] = [
    "0",
    "-1",
    "1",
    "2",
    "3",
    "1e30",
    "-1e30",
    "1e-30",
    "nan",
    "inf",
    "-inf",
    "4294967296",
    "99999999999",
    "16384",
    "40000",
    "0.5",
    "1e309",
    "65535",
];

/// One mutated input from `seeds` (each tried as text edits when `text`).
pub fn mutate(rng: &mut Rng, seeds: &[Vec<u8>], text: bool, max_len: usize) -> Vec<u8> {
    let mut v = seeds[rng.below(seeds.len())].clone();
    let edits = 1 << rng.below(4);
    for _ in 0..edits {
        if text && rng.below(2) == 0 {
            text_edit(rng, &mut v);
        } else {
            byte_edit(rng, &mut v, seeds);
        }
    }
    v.truncate(max_len);
    v
}

fn byte_edit(rng: &mut Rng, v: &mut Vec<u8>, seeds: &[Vec<u8>]) {
    if v.is_empty() {
        v.push(rng.next() as u8);
        return;
    }
    let n = v.len();
    match rng.below(9) {
        0 => {
            let i = rng.below(n);
            v[i] ^= 1 << rng.below(8);
        }
        1 => {
            let i = rng.below(n);
            v[i] = rng.next() as u8;
        }
        2 => {
            let i = rng.below(n);
            v[i] = BYTES[rng.below(BYTES.len())];
        }
        3 => {
            let w = WORDS[rng.below(WORDS.len())];
            let bytes = if rng.below(2) == 0 {
                w.to_le_bytes()
            } else {
                w.to_be_bytes()
            };
            let k = [1, 2, 4][rng.below(3)];
            let i = rng.below(n);
            for (j, b) in bytes.iter().take(k).enumerate() {
                if i + j < n {
                    v[i + j] = *b;
                }
            }
        }
        4 => {
            let i = rng.below(n);
            let len = 1 + rng.below(n.min(256) - (n.min(256) > 1) as usize);
            v.drain(i..(i + len).min(n));
        }
        5 => {
            let i = rng.below(n);
            let len = 1 + rng.below(n.min(256));
            let from = rng.below(n);
            let block: Vec<u8> = v[from..(from + len).min(n)].to_vec();
            v.splice(i..i, block);
        }
        6 => {
            let i = rng.below(n + 1);
            let len = 1 + rng.below(16);
            let fill: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
            v.splice(i..i, fill);
        }
        7 => {
            let other = &seeds[rng.below(seeds.len())];
            if !other.is_empty() {
                let cut = rng.below(n);
                let from = rng.below(other.len());
                v.truncate(cut);
                v.extend_from_slice(&other[from..]);
            }
        }
        _ => {
            let i = rng.below(n);
            let j = rng.below(n);
            v.swap(i, j);
        }
    }
}

fn text_edit(rng: &mut Rng, v: &mut Vec<u8>) {
    match rng.below(4) {
        0 | 1 => {
            // Replace a number.
            let starts: Vec<usize> = (0..v.len())
                .filter(|&i| v[i].is_ascii_digit() && (i == 0 || !v[i - 1].is_ascii_digit()))
                .collect();
            if starts.is_empty() {
                return;
            }
            let s = starts[rng.below(starts.len())];
            let mut e = s;
            while e < v.len() && (v[e].is_ascii_digit() || v[e] == b'.' || v[e] == b'e') {
                e += 1;
            }
            let with = NUMBERS[rng.below(NUMBERS.len())].as_bytes().to_vec();
            v.splice(s..e, with);
        }
        k => {
            let mut lines: Vec<Vec<u8>> = v.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
            if lines.is_empty() {
                return;
            }
            let i = rng.below(lines.len());
            let j = rng.below(lines.len());
            if k == 2 {
                let l = lines[i].clone();
                lines.insert(j, l);
            } else if rng.below(2) == 0 {
                lines.remove(i);
            } else {
                lines.swap(i, j);
            }
            *v = lines.join(&b'\n');
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutations_are_deterministic_and_change_the_input() {
        let seeds = vec![b"width = 64\nheight = 32\n".to_vec(), vec![1, 2, 3, 4, 5]];
        let run = |seed| {
            let mut r = Rng::new(seed);
            (0..200)
                .map(|_| mutate(&mut r, &seeds, true, 1 << 16))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(1), run(1));
        let changed = run(1).iter().filter(|m| !seeds.contains(m)).count();
        assert!(changed > 150, "{changed} of 200 differ from their seed");
    }
}
