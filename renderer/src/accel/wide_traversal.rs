//! Traversal of the wide BVH ([`super::wide_bvh`]), one node or leaf at a time: for one ray
//! (closest hit, occlusion), and for batches of rays traced side by side.
//!
//! In a batch, [`LANES`] traversals advance in turn, one step each, and a finished one takes
//! the batch's next ray. Why: on a tree larger than the caches an incoherent ray's traversal
//! is a chain of dependent loads (a node's boxes tell where the next node is), and a
//! mispredicted branch at a node throws away the work queued behind it. One ray at a time
//! leaves the core waiting on that chain; independent rays interleaved give it other work
//! meanwhile. Coherent rays (a camera's) lose by it: one after another they find the caches
//! and the branch predictor already warm (BENCHMARKS.md). Each ray's steps in a batch are
//! exactly its steps alone, so its answer is bit for bit the same. Hand-written: this is
//! traversal scheduling over weft's own tree.

use super::triangle4::Ray4;
use super::wide_bvh::{WideBvh, INLINE_STACK, LEAF, PACK_BITS, PACK_MASK};
use super::wide_node::WideNode;
use std::mem::MaybeUninit;

/// Where one ray's closest-hit traversal stands: the entry to visit next, the depth of its
/// stack, and the closest hit so far ([`WideBvh::closest_step`]).
struct Closest {
    entry: u32,
    sp: usize,
    best: f32,
    /// The closest hit so far, as (distance, pack × 4 + lane).
    found: Option<(f32, u32)>,
}

impl Closest {
    /// A traversal from entry `root` accepting hits up to `tmax`.
    #[inline(always)]
    const fn new(root: u32, tmax: f32) -> Closest {
        Closest {
            entry: root,
            sp: 0,
            best: tmax,
            found: None,
        }
    }
}

/// Where one ray's occlusion traversal stands ([`WideBvh::any_step`]).
struct Any {
    entry: u32,
    sp: usize,
    tmax: f32,
    /// Whether something was found blocking the ray.
    hit: bool,
}

impl Any {
    /// A traversal from entry `root` looking for hits up to `tmax`.
    #[inline(always)]
    const fn new(root: u32, tmax: f32) -> Any {
        Any {
            entry: root,
            sp: 0,
            tmax,
            hit: false,
        }
    }
}

impl<N: WideNode> WideBvh<N> {
    /// The closest hit with distance in [tmin, tmax] as (distance, pack × 4 + lane).
    #[inline(always)]
    pub fn closest(&self, r: &Ray4, tmax: f32) -> Option<(f32, u32)> {
        let root = self.root?;
        // Uninitialised: zeroing a kilobyte per ray cost several percent of traversal. (A
        // shared helper taking the traversal as a closure measured 5–9% slower here.)
        if self.stack_need <= INLINE_STACK {
            let mut stack = [const { MaybeUninit::uninit() }; INLINE_STACK];
            self.closest_with(r, tmax, root, &mut stack)
        } else {
            let mut stack = vec![MaybeUninit::uninit(); self.stack_need];
            self.closest_with(r, tmax, root, &mut stack)
        }
    }

    #[inline(always)]
    fn closest_with(
        &self,
        r: &Ray4,
        tmax: f32,
        root: u32,
        stack: &mut [MaybeUninit<(u32, f32)>],
    ) -> Option<(f32, u32)> {
        let mut s = Closest::new(root, tmax);
        while !self.closest_step(r, &mut s, stack) {}
        s.found
    }

    /// Advances `s`, the closest-hit traversal of `r`, by one node or leaf; true once it has
    /// finished, with its hit (if any) in `s.found`. `stack` is the traversal's own.
    #[inline(always)]
    fn closest_step(
        &self,
        r: &Ray4,
        s: &mut Closest,
        stack: &mut [MaybeUninit<(u32, f32)>],
    ) -> bool {
        if s.entry & LEAF == 0 {
            let node = &self.nodes[s.entry as usize];
            let (mut mask, tnear) = node.enter(r, s.best);
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    s.entry = node.child(first);
                    return false;
                }
                // Two or more children: sort them by entry distance (insertion, stable),
                // push all but the nearest, farthest first, and go on with the nearest.
                let mut order = [(0u32, 0f32); 8];
                order[0] = (node.child(first), tnear[first]);
                let mut n = 1;
                while mask != 0 {
                    let c = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let mut j = n;
                    while j > 0 && order[j - 1].1 > tnear[c] {
                        order[j] = order[j - 1];
                        j -= 1;
                    }
                    order[j] = (node.child(c), tnear[c]);
                    n += 1;
                }
                for &e in order[1..n].iter().rev() {
                    stack[s.sp] = MaybeUninit::new(e);
                    s.sp += 1;
                }
                s.entry = order[0].0;
                return false;
            }
        } else {
            let first = (s.entry & PACK_MASK) as usize;
            let count = ((s.entry & !LEAF) >> PACK_BITS) as usize + 1;
            for (p, pack) in self.packs[first..first + count].iter().enumerate() {
                if let Some((t, lane)) = pack.intersect(r, s.best) {
                    if t < s.best {
                        s.best = t;
                        s.found = Some((t, ((first + p) * 4 + lane) as u32));
                    }
                }
            }
        }
        // Pop the next entry still nearer than the closest hit (with the slab test's
        // rounding allowance: a hit's rounded distance can fall short of its box's).
        loop {
            if s.sp == 0 {
                return true;
            }
            s.sp -= 1;
            // SAFETY: every entry below sp was written by a push.
            let (e, t) = unsafe { stack[s.sp].assume_init() };
            if t <= s.best * super::wide_node::FAR_SCALE {
                s.entry = e;
                return false;
            }
        }
    }

    /// Whether anything meets `r` at a distance in [tmin, tmax]; stops at the first hit.
    #[inline(always)]
    pub fn any(&self, r: &Ray4, tmax: f32) -> bool {
        let Some(root) = self.root else {
            return false;
        };
        if self.stack_need <= INLINE_STACK {
            let mut stack = [const { MaybeUninit::uninit() }; INLINE_STACK];
            self.any_with(r, tmax, root, &mut stack)
        } else {
            let mut stack = vec![MaybeUninit::uninit(); self.stack_need];
            self.any_with(r, tmax, root, &mut stack)
        }
    }

    #[inline(always)]
    fn any_with(&self, r: &Ray4, tmax: f32, root: u32, stack: &mut [MaybeUninit<u32>]) -> bool {
        let mut s = Any::new(root, tmax);
        while !self.any_step(r, &mut s, stack) {}
        s.hit
    }

    /// Advances `s`, the occlusion traversal of `r`, by one node or leaf; true once it has
    /// finished, with its answer in `s.hit`. `stack` is the traversal's own.
    #[inline(always)]
    fn any_step(&self, r: &Ray4, s: &mut Any, stack: &mut [MaybeUninit<u32>]) -> bool {
        if s.entry & LEAF == 0 {
            let node = &self.nodes[s.entry as usize];
            let (mut mask, _) = node.enter(r, s.tmax);
            while mask != 0 {
                stack[s.sp] = MaybeUninit::new(node.child(mask.trailing_zeros() as usize));
                s.sp += 1;
                mask &= mask - 1;
            }
        } else {
            let first = (s.entry & PACK_MASK) as usize;
            let count = ((s.entry & !LEAF) >> PACK_BITS) as usize + 1;
            if self.packs[first..first + count]
                .iter()
                .any(|p| p.any(r, s.tmax))
            {
                s.hit = true;
                return true;
            }
        }
        if s.sp == 0 {
            return true;
        }
        s.sp -= 1;
        // SAFETY: every entry below sp was written by a push.
        s.entry = unsafe { stack[s.sp].assume_init() };
        false
    }
}

/// Traversals in flight at once. Two, four and eight were measured within a few percent of
/// each other on the dragon's bounce rays (BENCHMARKS.md); four is in the middle.
pub const LANES: usize = 4;

impl<N: WideNode> WideBvh<N> {
    /// The closest hit of each of `n` rays, `ray(i)` giving ray i and its tmax, as
    /// [`WideBvh::closest`] finds it; `emit(i, hit)` receives each answer, in the order the
    /// rays finish.
    #[inline(always)]
    pub fn closest_batch(
        &self,
        n: usize,
        ray: impl Fn(usize) -> (Ray4, f32),
        mut emit: impl FnMut(usize, Option<(f32, u32)>),
    ) {
        match self.root {
            None => (0..n).for_each(|i| emit(i, None)),
            Some(_) if self.stack_need > INLINE_STACK => (0..n).for_each(|i| {
                let (r, tmax) = ray(i);
                emit(i, self.closest(&r, tmax));
            }),
            Some(root) => interleave(
                n,
                ray,
                |tmax| Closest::new(root, tmax),
                |r, s, stack: &mut [MaybeUninit<(u32, f32)>]| self.closest_step(r, s, stack),
                |i, s| emit(i, s.found),
            ),
        }
    }

    /// Whether each of `n` rays meets anything, `ray(i)` giving ray i and its tmax, as
    /// [`WideBvh::any`] answers; `emit(i, blocked)` receives each answer, in the order the
    /// rays finish.
    #[inline(always)]
    pub fn any_batch(
        &self,
        n: usize,
        ray: impl Fn(usize) -> (Ray4, f32),
        mut emit: impl FnMut(usize, bool),
    ) {
        match self.root {
            None => (0..n).for_each(|i| emit(i, false)),
            Some(_) if self.stack_need > INLINE_STACK => (0..n).for_each(|i| {
                let (r, tmax) = ray(i);
                emit(i, self.any(&r, tmax));
            }),
            Some(root) => interleave(
                n,
                ray,
                |tmax| Any::new(root, tmax),
                |r, s, stack: &mut [MaybeUninit<u32>]| self.any_step(r, s, stack),
                |i, s| emit(i, s.hit),
            ),
        }
    }
}

/// Runs `n` traversals, [`LANES`] at a time: `start(tmax)` begins one, `step` advances it by
/// one node or leaf (true when it has finished), `done(i, state)` takes ray i's result.
#[inline(always)]
fn interleave<S, E: Copy>(
    n: usize,
    ray: impl Fn(usize) -> (Ray4, f32),
    start: impl Fn(f32) -> S,
    step: impl Fn(&Ray4, &mut S, &mut [MaybeUninit<E>]) -> bool,
    mut done: impl FnMut(usize, &S),
) {
    let mut stacks = [[const { MaybeUninit::<E>::uninit() }; INLINE_STACK]; LANES];
    let mut lanes: [Option<(usize, Ray4, S)>; LANES] = std::array::from_fn(|_| None);
    let mut next = 0;
    for lane in lanes.iter_mut().take(n) {
        let (r, tmax) = ray(next);
        *lane = Some((next, r, start(tmax)));
        next += 1;
    }
    let mut active = LANES.min(n);
    while active > 0 {
        for (lane, stack) in lanes.iter_mut().zip(stacks.iter_mut()) {
            let Some((i, r, s)) = lane else { continue };
            if step(r, s, stack) {
                done(*i, s);
                if next < n {
                    let (r, tmax) = ray(next);
                    *lane = Some((next, r, start(tmax)));
                    next += 1;
                } else {
                    *lane = None;
                    active -= 1;
                }
            }
        }
    }
}
