//! Fuzz bytes read as a stream of choices: every read takes a few bytes and yields zeros once
//! the bytes run out, so any input decodes to something.

use mikp_core::math::Pose;
use nalgebra::{Point3, Vector3};

/// The hostile values [`Input::float`] draws from (index 0 is an ordinary zero, which is also
/// what an exhausted input gives).
const SPECIAL: [f64; 12] =
    [0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 1e300, -1e300, 1e-300, f64::MAX, f64::MIN, 1e16, -1e16];

/// A cursor over fuzz bytes.
pub struct Input<'a> {
    bytes: &'a [u8],
    /// Whether [`Input::float`] draws hostile values (true unless a target turns it off).
    pub hostile: bool,
}

impl<'a> Input<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Input { bytes, hostile: true }
    }

    /// The next byte (0 when none is left).
    pub fn byte(&mut self) -> u8 {
        match self.bytes.split_first() {
            Some((&b, rest)) => {
                self.bytes = rest;
                b
            }
            None => 0,
        }
    }

    /// Uniform-ish in `0..n` (`n > 0`), from one byte, or two when `n > 256`.
    pub fn below(&mut self, n: usize) -> usize {
        let v =
            if n > 256 { usize::from(self.byte()) << 8 | usize::from(self.byte()) } else { usize::from(self.byte()) };
        v % n
    }

    /// A coin flip.
    pub fn flag(&mut self) -> bool {
        self.byte() & 1 == 1
    }

    /// One of `items` (not empty).
    pub fn pick<T: Clone>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())].clone()
    }

    /// In `[lo, hi]`, from two bytes.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        let v = u16::from_be_bytes([self.byte(), self.byte()]);
        lo + (hi - lo) * f64::from(v) / f64::from(u16::MAX)
    }

    /// A float that is hostile about a third of the time (NaN, infinities, huge, tiny, any
    /// bit pattern), else in `[-2, 2]`; always in `[-2, 2]` when not [`Input::hostile`].
    pub fn float(&mut self) -> f64 {
        if !self.hostile {
            return self.range(-2.0, 2.0);
        }
        let tag = usize::from(self.byte() % 36);
        match tag {
            0..12 => SPECIAL[tag],
            12 => f64::from_bits(u64::from_be_bytes(std::array::from_fn(|_| self.byte()))),
            _ => self.range(-2.0, 2.0),
        }
    }

    /// A vector of [`Input::float`]s.
    pub fn vector(&mut self) -> Vector3<f64> {
        Vector3::new(self.float(), self.float(), self.float())
    }

    /// A point of [`Input::float`]s.
    pub fn point(&mut self) -> Point3<f64> {
        Point3::from(self.vector())
    }

    /// The identity half of the time, else a translation and a rotation vector of
    /// [`Input::float`]s (which may be NaN).
    pub fn pose(&mut self) -> Pose {
        if self.flag() { Pose::identity() } else { Pose::new(self.vector(), self.vector()) }
    }

    /// A pose within a metre and any rotation: never hostile.
    pub fn sane_pose(&mut self) -> Pose {
        let t = Vector3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
        let r = Vector3::new(self.range(-3.2, 3.2), self.range(-3.2, 3.2), self.range(-3.2, 3.2));
        Pose::new(t, r)
    }
}
