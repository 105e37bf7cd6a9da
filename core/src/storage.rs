//! Coords and Values: point coordinates and array values kept in the file's float width (`f32` or `f64`), read as `f64`.
//!
//! A file's `float` coordinates and values are kept as `f32` (half the memory of `f64`); every
//! reader of a value gets `value as f64`, which is exact, so nothing computed from them changes.
//! Everything that is not `f32` on disk is `f64` (every integer up to 32 bits converts exactly).
//!
//! Hot loops must not match on the storage per value: they match once per loop or batch, with
//! [`with_coords!`](crate::with_coords) / [`with_values!`](crate::with_values) (one monomorphized
//! body per width, the elements read through [`Real::wide`] / [`Point::wide`]) or with the
//! range copies [`Coords::copy_into`], [`Values::copy_into`] and [`Values::gather`].
//!
//! Equality (`==`) compares the values as `f64` (as `Vec<f64>`'s does: NaN differs from NaN),
//! whatever their storage: an `f32` store equals an `f64` store of the same widened values.

use std::collections::TryReserveError;
use std::fmt;
use std::ops::{Bound, Range, RangeBounds};

/// `range` as a `start..end` over `len` elements (unbounded ends filled in).
#[inline]
fn bounds(range: impl RangeBounds<usize>, len: usize) -> Range<usize> {
    let start = match range.start_bound() {
        Bound::Included(&s) => s,
        Bound::Excluded(&s) => s + 1,
        Bound::Unbounded => 0,
    };
    let end = match range.end_bound() {
        Bound::Included(&e) => e + 1,
        Bound::Excluded(&e) => e,
        Bound::Unbounded => len,
    };
    start..end
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
    impl Sealed for [f32; 3] {}
    impl Sealed for [f64; 3] {}
}

/// `f32` or `f64`: a stored value, read as `f64` (exactly).
pub trait Real: Copy + Send + Sync + PartialEq + fmt::Debug + 'static + sealed::Sealed {
    /// The value as `f64` (exact).
    fn wide(self) -> f64;
}

impl Real for f32 {
    #[inline(always)]
    fn wide(self) -> f64 {
        f64::from(self)
    }
}

impl Real for f64 {
    #[inline(always)]
    fn wide(self) -> f64 {
        self
    }
}

/// `[f32; 3]` or `[f64; 3]`: a stored point, read as `[f64; 3]` (exactly).
pub trait Point: Copy + Send + Sync + fmt::Debug + 'static + sealed::Sealed {
    /// The point as `[f64; 3]` (exact).
    fn wide(self) -> [f64; 3];
}

impl<T: Real + sealed::Sealed> Point for [T; 3]
where
    [T; 3]: sealed::Sealed,
{
    #[inline(always)]
    fn wide(self) -> [f64; 3] {
        [self[0].wide(), self[1].wide(), self[2].wide()]
    }
}

/// Runs `$body` with `$v` bound to the storage's vector (`&Vec<[f64; 3]>` or `&Vec<[f32; 3]>`,
/// or `&mut` when given `&mut coords`): one `match`, one monomorphized body per width. Read the
/// elements with [`Point::wide`].
#[macro_export]
macro_rules! with_coords {
    ($coords:expr, |$v:ident| $body:expr) => {
        match $coords {
            $crate::storage::Coords::F64($v) => $body,
            $crate::storage::Coords::F32($v) => $body,
        }
    };
}

/// Runs `$body` with `$v` bound to the storage's vector (`&Vec<f64>` or `&Vec<f32>`): one
/// `match`, one monomorphized body per width. Read the elements with [`Real::wide`].
#[macro_export]
macro_rules! with_values {
    ($values:expr, |$v:ident| $body:expr) => {
        match $values {
            $crate::storage::Values::F64($v) => $body,
            $crate::storage::Values::F32($v) => $body,
        }
    };
}

/// Runs `$body` with `$v` bound to the slice (`&[f64]` or `&[f32]`) of a [`Slice`].
#[macro_export]
macro_rules! with_slice {
    ($slice:expr, |$v:ident| $body:expr) => {
        match $slice {
            $crate::storage::Slice::F64($v) => $body,
            $crate::storage::Slice::F32($v) => $body,
        }
    };
}

/// A vector with room for exactly `n` elements, or the allocator's refusal (for the readers'
/// "not enough memory" errors: a big input must not abort the process).
pub fn try_vec<T>(n: usize) -> Result<Vec<T>, TryReserveError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)?;
    Ok(v)
}

// ---------------------------------------------------------------------------------------------
// Coords

/// Point coordinates, in the width the input gave them (`F32` for a file's `float` points).
#[derive(Clone)]
pub enum Coords {
    /// Double precision (the default; every computed point).
    F64(Vec<[f64; 3]>),
    /// Single precision, as a file's `float` / `Float32` points were stored.
    F32(Vec<[f32; 3]>),
}

impl Default for Coords {
    fn default() -> Coords {
        Coords::F64(Vec::new())
    }
}

impl fmt::Debug for Coords {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        with_coords!(self, |v| f.debug_tuple(self.width()).field(v).finish())
    }
}

impl PartialEq for Coords {
    fn eq(&self, other: &Coords) -> bool {
        self.len() == other.len() && self.iter().zip(other.iter()).all(|(a, b)| a == b)
    }
}

impl From<Vec<[f64; 3]>> for Coords {
    fn from(v: Vec<[f64; 3]>) -> Coords {
        Coords::F64(v)
    }
}

impl From<Vec<[f32; 3]>> for Coords {
    fn from(v: Vec<[f32; 3]>) -> Coords {
        Coords::F32(v)
    }
}

impl<const N: usize> From<[[f64; 3]; N]> for Coords {
    fn from(v: [[f64; 3]; N]) -> Coords {
        Coords::F64(v.to_vec())
    }
}

impl From<&[[f64; 3]]> for Coords {
    fn from(v: &[[f64; 3]]) -> Coords {
        Coords::F64(v.to_vec())
    }
}

impl FromIterator<[f64; 3]> for Coords {
    fn from_iter<I: IntoIterator<Item = [f64; 3]>>(iter: I) -> Coords {
        Coords::F64(iter.into_iter().collect())
    }
}

impl Extend<[f64; 3]> for Coords {
    fn extend<I: IntoIterator<Item = [f64; 3]>>(&mut self, iter: I) {
        for p in iter {
            self.push(p);
        }
    }
}

impl PartialEq<Vec<[f64; 3]>> for Coords {
    fn eq(&self, other: &Vec<[f64; 3]>) -> bool {
        *self == other[..]
    }
}

impl PartialEq<[[f64; 3]]> for Coords {
    fn eq(&self, other: &[[f64; 3]]) -> bool {
        self.len() == other.len() && self.iter().zip(other).all(|(a, b)| a == *b)
    }
}

impl<const N: usize> PartialEq<[[f64; 3]; N]> for Coords {
    fn eq(&self, other: &[[f64; 3]; N]) -> bool {
        *self == other[..]
    }
}

impl<'a> IntoIterator for &'a Coords {
    type Item = [f64; 3];
    type IntoIter = CoordsIter<'a>;
    fn into_iter(self) -> CoordsIter<'a> {
        self.iter()
    }
}

/// The points of a [`Coords`] as `[f64; 3]` (a `match` per point: not for hot loops).
#[derive(Clone, Debug)]
pub enum CoordsIter<'a> {
    /// Over `f64` storage.
    F64(std::slice::Iter<'a, [f64; 3]>),
    /// Over `f32` storage.
    F32(std::slice::Iter<'a, [f32; 3]>),
}

impl Iterator for CoordsIter<'_> {
    type Item = [f64; 3];
    #[inline]
    fn next(&mut self) -> Option<[f64; 3]> {
        match self {
            CoordsIter::F64(it) => it.next().copied(),
            CoordsIter::F32(it) => it.next().map(|p| p.wide()),
        }
    }
    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        match self {
            CoordsIter::F64(it) => it.size_hint(),
            CoordsIter::F32(it) => it.size_hint(),
        }
    }
    fn fold<B, F: FnMut(B, [f64; 3]) -> B>(self, init: B, mut f: F) -> B {
        match self {
            CoordsIter::F64(it) => it.fold(init, |b, p| f(b, *p)),
            CoordsIter::F32(it) => it.fold(init, |b, p| f(b, p.wide())),
        }
    }
}

impl ExactSizeIterator for CoordsIter<'_> {}

impl DoubleEndedIterator for CoordsIter<'_> {
    fn next_back(&mut self) -> Option<[f64; 3]> {
        match self {
            CoordsIter::F64(it) => it.next_back().copied(),
            CoordsIter::F32(it) => it.next_back().map(|p| p.wide()),
        }
    }
}

/// True when every coordinate converts to `f32` and back unchanged (NaN counts as exact: it
/// stays NaN, though its payload may not).
fn f32_exact3(p: [f64; 3]) -> bool {
    p.iter().all(|&v| (v as f32) as f64 == v || v.is_nan())
}

impl Coords {
    /// No points (`f64` storage).
    pub fn new() -> Coords {
        Coords::default()
    }

    /// No points, `f32` storage (for a reader that pushes a file's `float` points).
    pub fn new_f32() -> Coords {
        Coords::F32(Vec::new())
    }

    /// No points, in this one's storage width.
    pub fn empty_like(&self) -> Coords {
        match self {
            Coords::F64(_) => Coords::F64(Vec::new()),
            Coords::F32(_) => Coords::F32(Vec::new()),
        }
    }

    /// Number of points.
    #[inline]
    pub fn len(&self) -> usize {
        with_coords!(self, |v| v.len())
    }

    /// True when there are no points.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `"F64"` or `"F32"`.
    pub fn width(&self) -> &'static str {
        match self {
            Coords::F64(_) => "F64",
            Coords::F32(_) => "F32",
        }
    }

    /// True for `f32` storage.
    pub fn is_f32(&self) -> bool {
        matches!(self, Coords::F32(_))
    }

    /// Point `i` as `f64` (panics when `i >= len()`, like indexing).
    #[inline]
    pub fn get(&self, i: usize) -> [f64; 3] {
        with_coords!(self, |v| v[i].wide())
    }

    /// Point `i` as `f64`, `None` past the end.
    #[inline]
    pub fn try_get(&self, i: usize) -> Option<[f64; 3]> {
        with_coords!(self, |v| v.get(i).map(|p| p.wide()))
    }

    /// The first point, if any.
    pub fn first(&self) -> Option<[f64; 3]> {
        self.try_get(0)
    }

    /// The last point, if any.
    pub fn last(&self) -> Option<[f64; 3]> {
        self.len().checked_sub(1).map(|i| self.get(i))
    }

    /// Every point as `[f64; 3]`.
    pub fn iter(&self) -> CoordsIter<'_> {
        match self {
            Coords::F64(v) => CoordsIter::F64(v.iter()),
            Coords::F32(v) => CoordsIter::F32(v.iter()),
        }
    }

    /// Points `start..start + out.len()` widened into `out` (one `match` for the whole range).
    #[inline]
    pub fn copy_into(&self, start: usize, out: &mut [[f64; 3]]) {
        match self {
            Coords::F64(v) => out.copy_from_slice(&v[start..start + out.len()]),
            Coords::F32(v) => {
                let end = start + out.len();
                for (o, p) in out.iter_mut().zip(&v[start..end]) {
                    *o = p.wide();
                }
            }
        }
    }

    /// The coordinates, `x y z` after `x y z`, borrowed in their storage width.
    pub fn flat(&self) -> Slice<'_> {
        match self {
            Coords::F64(v) => Slice::F64(v.as_flattened()),
            Coords::F32(v) => Slice::F32(v.as_flattened()),
        }
    }

    /// The `f64` points, when that is the storage.
    pub fn as_f64(&self) -> Option<&[[f64; 3]]> {
        match self {
            Coords::F64(v) => Some(v),
            Coords::F32(_) => None,
        }
    }

    /// The `f32` points, when that is the storage.
    pub fn as_f32(&self) -> Option<&[[f32; 3]]> {
        match self {
            Coords::F32(v) => Some(v),
            Coords::F64(_) => None,
        }
    }

    /// Every point as `f64`, in a new vector.
    pub fn to_f64_vec(&self) -> Vec<[f64; 3]> {
        match self {
            Coords::F64(v) => v.clone(),
            Coords::F32(v) => v.iter().map(|p| p.wide()).collect(),
        }
    }

    /// Every point as `f64` (no copy when that is the storage).
    pub fn into_f64_vec(self) -> Vec<[f64; 3]> {
        match self {
            Coords::F64(v) => v,
            Coords::F32(v) => v.iter().map(|p| p.wide()).collect(),
        }
    }

    /// The points as an `f64` vector to change in place: `f32` storage is widened first
    /// (exactly), so any `f64` may then be written.
    pub fn make_f64_mut(&mut self) -> &mut Vec<[f64; 3]> {
        if let Coords::F32(v) = self {
            *self = Coords::F64(v.iter().map(|p| p.wide()).collect());
        }
        match self {
            Coords::F64(v) => v,
            Coords::F32(_) => unreachable!("widened above"),
        }
    }

    /// Appends a point, exactly: `f32` storage stays `f32` when the point converts exactly,
    /// else it is widened to `f64` first.
    pub fn push(&mut self, p: [f64; 3]) {
        match self {
            Coords::F64(v) => v.push(p),
            Coords::F32(v) if f32_exact3(p) => v.push(p.map(|x| x as f32)),
            Coords::F32(_) => self.make_f64_mut().push(p),
        }
    }

    /// Appends an `f32` point (widened when the storage is `f64`).
    pub fn push_f32(&mut self, p: [f32; 3]) {
        match self {
            Coords::F64(v) => v.push(p.wide()),
            Coords::F32(v) => v.push(p),
        }
    }

    /// Appends every point of `other`, exactly (the storage stays `f32` only when both are).
    pub fn extend_from(&mut self, other: &Coords) {
        match (&mut *self, other) {
            (Coords::F32(a), Coords::F32(b)) => a.extend_from_slice(b),
            (Coords::F64(a), Coords::F64(b)) => a.extend_from_slice(b),
            (Coords::F64(a), Coords::F32(b)) => a.extend(b.iter().map(|p| p.wide())),
            (Coords::F32(_), Coords::F64(b)) => self.make_f64_mut().extend_from_slice(b),
        }
    }

    /// Room for `n` more points, or the allocator's refusal.
    pub fn try_reserve_exact(&mut self, n: usize) -> Result<(), TryReserveError> {
        with_coords!(self, |v| v.try_reserve_exact(n))
    }

    /// Room for `n` more points.
    pub fn reserve(&mut self, n: usize) {
        with_coords!(self, |v| v.reserve(n))
    }

    /// Keeps the first `n` points.
    pub fn truncate(&mut self, n: usize) {
        with_coords!(self, |v| v.truncate(n))
    }

    /// Removes every point (the storage and its allocation stay).
    pub fn clear(&mut self) {
        with_coords!(self, |v| v.clear())
    }

    /// Bytes the points take (`len * 12` or `len * 24`).
    pub fn bytes(&self) -> usize {
        with_coords!(self, |v| std::mem::size_of_val(&v[..]))
    }
}

// ---------------------------------------------------------------------------------------------
// Values

/// An array's values, in the width the input gave them (`F32` for a file's `float` arrays).
#[derive(Clone)]
pub enum Values {
    /// Double precision (the default; integers and computed values).
    F64(Vec<f64>),
    /// Single precision, as a file's `float` / `Float32` values were stored.
    F32(Vec<f32>),
}

/// A borrowed run of values (a tuple, a range) in its storage width.
#[derive(Clone, Copy)]
pub enum Slice<'a> {
    /// Of `f64` storage.
    F64(&'a [f64]),
    /// Of `f32` storage.
    F32(&'a [f32]),
}

impl Default for Values {
    fn default() -> Values {
        Values::F64(Vec::new())
    }
}

impl fmt::Debug for Values {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.as_slice().fmt(f)
    }
}

impl fmt::Debug for Slice<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let width = match self {
            Slice::F64(_) => "F64",
            Slice::F32(_) => "F32",
        };
        with_slice!(self, |v| f.debug_tuple(width).field(v).finish())
    }
}

impl From<Vec<f64>> for Values {
    fn from(v: Vec<f64>) -> Values {
        Values::F64(v)
    }
}

impl From<Vec<f32>> for Values {
    fn from(v: Vec<f32>) -> Values {
        Values::F32(v)
    }
}

impl From<&[f64]> for Values {
    fn from(v: &[f64]) -> Values {
        Values::F64(v.to_vec())
    }
}

impl<const N: usize> From<[f64; N]> for Values {
    fn from(v: [f64; N]) -> Values {
        Values::F64(v.to_vec())
    }
}

impl FromIterator<f64> for Values {
    fn from_iter<I: IntoIterator<Item = f64>>(iter: I) -> Values {
        Values::F64(iter.into_iter().collect())
    }
}

impl Extend<f64> for Values {
    fn extend<I: IntoIterator<Item = f64>>(&mut self, iter: I) {
        for v in iter {
            self.push(v);
        }
    }
}

impl PartialEq for Values {
    fn eq(&self, other: &Values) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl PartialEq for Slice<'_> {
    fn eq(&self, other: &Slice<'_>) -> bool {
        self.len() == other.len() && self.iter().zip(other.iter()).all(|(a, b)| a == b)
    }
}

impl PartialEq<[f64]> for Slice<'_> {
    fn eq(&self, other: &[f64]) -> bool {
        self.len() == other.len() && self.iter().zip(other).all(|(a, b)| a == *b)
    }
}

impl PartialEq<Vec<f64>> for Slice<'_> {
    fn eq(&self, other: &Vec<f64>) -> bool {
        *self == other[..]
    }
}

impl<const N: usize> PartialEq<[f64; N]> for Slice<'_> {
    fn eq(&self, other: &[f64; N]) -> bool {
        *self == other[..]
    }
}

impl<const N: usize> PartialEq<&[f64; N]> for Slice<'_> {
    fn eq(&self, other: &&[f64; N]) -> bool {
        *self == other[..]
    }
}

impl PartialEq<&[f64]> for Slice<'_> {
    fn eq(&self, other: &&[f64]) -> bool {
        *self == **other
    }
}

impl PartialEq<[f64]> for Values {
    fn eq(&self, other: &[f64]) -> bool {
        self.as_slice() == *other
    }
}

impl PartialEq<Vec<f64>> for Values {
    fn eq(&self, other: &Vec<f64>) -> bool {
        self.as_slice() == other[..]
    }
}

impl<const N: usize> PartialEq<[f64; N]> for Values {
    fn eq(&self, other: &[f64; N]) -> bool {
        self.as_slice() == other[..]
    }
}

impl PartialEq<&[f64]> for Values {
    fn eq(&self, other: &&[f64]) -> bool {
        self.as_slice() == **other
    }
}

impl<'a> IntoIterator for &'a Values {
    type Item = f64;
    type IntoIter = ValuesIter<'a>;
    fn into_iter(self) -> ValuesIter<'a> {
        self.iter()
    }
}

impl<'a> IntoIterator for Slice<'a> {
    type Item = f64;
    type IntoIter = ValuesIter<'a>;
    fn into_iter(self) -> ValuesIter<'a> {
        self.iter()
    }
}

/// Values as `f64` (a `match` per value: not for hot loops).
#[derive(Clone, Debug)]
pub enum ValuesIter<'a> {
    /// Over `f64` storage.
    F64(std::slice::Iter<'a, f64>),
    /// Over `f32` storage.
    F32(std::slice::Iter<'a, f32>),
}

impl Iterator for ValuesIter<'_> {
    type Item = f64;
    #[inline]
    fn next(&mut self) -> Option<f64> {
        match self {
            ValuesIter::F64(it) => it.next().copied(),
            ValuesIter::F32(it) => it.next().map(|v| v.wide()),
        }
    }
    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        match self {
            ValuesIter::F64(it) => it.size_hint(),
            ValuesIter::F32(it) => it.size_hint(),
        }
    }
    fn fold<B, F: FnMut(B, f64) -> B>(self, init: B, mut f: F) -> B {
        match self {
            ValuesIter::F64(it) => it.fold(init, |b, v| f(b, *v)),
            ValuesIter::F32(it) => it.fold(init, |b, v| f(b, v.wide())),
        }
    }
}

impl ExactSizeIterator for ValuesIter<'_> {}

impl DoubleEndedIterator for ValuesIter<'_> {
    fn next_back(&mut self) -> Option<f64> {
        match self {
            ValuesIter::F64(it) => it.next_back().copied(),
            ValuesIter::F32(it) => it.next_back().map(|v| v.wide()),
        }
    }
}

impl<'a> Slice<'a> {
    /// Number of values.
    #[inline]
    pub fn len(&self) -> usize {
        with_slice!(self, |v| v.len())
    }

    /// True when there are none.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` as `f64` (panics past the end, like indexing).
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        with_slice!(self, |v| v[i].wide())
    }

    /// Value `i` as `f64`, `None` past the end.
    #[inline]
    pub fn try_get(&self, i: usize) -> Option<f64> {
        with_slice!(self, |v| v.get(i).map(|x| x.wide()))
    }

    /// The values as `f64`.
    pub fn iter(&self) -> ValuesIter<'a> {
        match *self {
            Slice::F64(v) => ValuesIter::F64(v.iter()),
            Slice::F32(v) => ValuesIter::F32(v.iter()),
        }
    }

    /// The values `range` of this run (panics when it is out of bounds, like indexing).
    pub fn slice(&self, range: impl RangeBounds<usize>) -> Slice<'a> {
        let r = bounds(range, self.len());
        match *self {
            Slice::F64(v) => Slice::F64(&v[r]),
            Slice::F32(v) => Slice::F32(&v[r]),
        }
    }

    /// The values as `f64`, in a new vector.
    pub fn to_vec(&self) -> Vec<f64> {
        match *self {
            Slice::F64(v) => v.to_vec(),
            Slice::F32(v) => v.iter().map(|x| x.wide()).collect(),
        }
    }

    /// A copy in the same storage width.
    pub fn to_values(&self) -> Values {
        match *self {
            Slice::F64(v) => Values::F64(v.to_vec()),
            Slice::F32(v) => Values::F32(v.to_vec()),
        }
    }

    /// The first three values (a normal, a vector, a colour); panics when there are fewer.
    #[inline]
    pub fn xyz(&self) -> [f64; 3] {
        with_slice!(self, |v| [v[0].wide(), v[1].wide(), v[2].wide()])
    }

    /// Values widened into `out` (`out.len() == self.len()`), one `match` for the run.
    #[inline]
    pub fn copy_into(&self, out: &mut [f64]) {
        match *self {
            Slice::F64(v) => out.copy_from_slice(v),
            Slice::F32(v) => {
                for (o, x) in out.iter_mut().zip(v) {
                    *o = x.wide();
                }
            }
        }
    }
}

impl Values {
    /// No values (`f64` storage).
    pub fn new() -> Values {
        Values::default()
    }

    /// Number of values.
    #[inline]
    pub fn len(&self) -> usize {
        with_values!(self, |v| v.len())
    }

    /// True when there are none.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True for `f32` storage.
    pub fn is_f32(&self) -> bool {
        matches!(self, Values::F32(_))
    }

    /// No values, in this one's storage width.
    pub fn empty_like(&self) -> Values {
        match self {
            Values::F64(_) => Values::F64(Vec::new()),
            Values::F32(_) => Values::F32(Vec::new()),
        }
    }

    /// Value `i` as `f64` (panics past the end, like indexing).
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        with_values!(self, |v| v[i].wide())
    }

    /// Value `i` as `f64`, `None` past the end.
    #[inline]
    pub fn try_get(&self, i: usize) -> Option<f64> {
        with_values!(self, |v| v.get(i).map(|x| x.wide()))
    }

    /// Every value as `f64`.
    pub fn iter(&self) -> ValuesIter<'_> {
        self.as_slice().iter()
    }

    /// All the values, borrowed.
    #[inline]
    pub fn as_slice(&self) -> Slice<'_> {
        match self {
            Values::F64(v) => Slice::F64(v),
            Values::F32(v) => Slice::F32(v),
        }
    }

    /// The values `range`, borrowed (panics when it is out of bounds, like indexing).
    #[inline]
    pub fn slice(&self, range: impl RangeBounds<usize>) -> Slice<'_> {
        self.as_slice().slice(range)
    }

    /// The `f64` values, when that is the storage.
    pub fn as_f64(&self) -> Option<&[f64]> {
        match self {
            Values::F64(v) => Some(v),
            Values::F32(_) => None,
        }
    }

    /// The `f32` values, when that is the storage.
    pub fn as_f32(&self) -> Option<&[f32]> {
        match self {
            Values::F32(v) => Some(v),
            Values::F64(_) => None,
        }
    }

    /// Every value as `f64`, in a new vector.
    pub fn to_vec(&self) -> Vec<f64> {
        self.as_slice().to_vec()
    }

    /// Every value as `f64` (no copy when that is the storage).
    pub fn into_f64_vec(self) -> Vec<f64> {
        match self {
            Values::F64(v) => v,
            Values::F32(v) => v.iter().map(|x| x.wide()).collect(),
        }
    }

    /// Values `start..start + out.len()` widened into `out` (one `match` for the range).
    #[inline]
    pub fn copy_into(&self, start: usize, out: &mut [f64]) {
        self.slice(start..start + out.len()).copy_into(out);
    }

    /// `out[k] = value(first + k * stride)`: one component of consecutive tuples, one `match`
    /// for the run (panics past the end).
    #[inline]
    pub fn gather(&self, first: usize, stride: usize, out: &mut [f64]) {
        with_values!(self, |v| {
            for (k, o) in out.iter_mut().enumerate() {
                *o = v[first + k * stride].wide();
            }
        })
    }

    /// The values as an `f64` vector to change in place: `f32` storage is widened first
    /// (exactly), so any `f64` may then be written.
    pub fn make_f64_mut(&mut self) -> &mut Vec<f64> {
        if let Values::F32(v) = self {
            *self = Values::F64(v.iter().map(|x| x.wide()).collect());
        }
        match self {
            Values::F64(v) => v,
            Values::F32(_) => unreachable!("widened above"),
        }
    }

    /// Appends a value, exactly: `f32` storage stays `f32` when the value converts exactly,
    /// else it is widened to `f64` first.
    pub fn push(&mut self, x: f64) {
        match self {
            Values::F64(v) => v.push(x),
            Values::F32(v) if (x as f32) as f64 == x || x.is_nan() => v.push(x as f32),
            Values::F32(_) => self.make_f64_mut().push(x),
        }
    }

    /// Appends an `f32` value (widened when the storage is `f64`).
    pub fn push_f32(&mut self, x: f32) {
        match self {
            Values::F64(v) => v.push(x.wide()),
            Values::F32(v) => v.push(x),
        }
    }

    /// Appends every value of `other`, exactly (the storage stays `f32` only when both are).
    pub fn extend_from(&mut self, other: Slice<'_>) {
        match (&mut *self, other) {
            (Values::F32(a), Slice::F32(b)) => a.extend_from_slice(b),
            (Values::F64(a), Slice::F64(b)) => a.extend_from_slice(b),
            (Values::F64(a), Slice::F32(b)) => a.extend(b.iter().map(|x| x.wide())),
            (Values::F32(_), Slice::F64(b)) => self.make_f64_mut().extend_from_slice(b),
        }
    }

    /// Resizes to `n` values, new ones `x` (widening `f32` storage first unless `x` is exact
    /// in `f32`).
    pub fn resize(&mut self, n: usize, x: f64) {
        match self {
            Values::F64(v) => v.resize(n, x),
            Values::F32(v) if (x as f32) as f64 == x || x.is_nan() => v.resize(n, x as f32),
            Values::F32(_) => self.make_f64_mut().resize(n, x),
        }
    }

    /// Room for `n` more values, or the allocator's refusal.
    pub fn try_reserve_exact(&mut self, n: usize) -> Result<(), TryReserveError> {
        with_values!(self, |v| v.try_reserve_exact(n))
    }

    /// Keeps the first `n` values.
    pub fn truncate(&mut self, n: usize) {
        with_values!(self, |v| v.truncate(n))
    }

    /// Bytes the values take (`len * 4` or `len * 8`).
    pub fn bytes(&self) -> usize {
        with_values!(self, |v| std::mem::size_of_val(&v[..]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_storage_reads_widened_and_pushes_exactly() {
        let mut c = Coords::from(vec![[0.1f32, 2.5, -3.0]]);
        assert_eq!(c.get(0), [0.1f32 as f64, 2.5, -3.0]);
        c.push([1.0, 2.0, 3.0]);
        assert!(c.is_f32());
        // 0.1 (f64) is not an f32: the storage widens rather than rounding it.
        c.push([0.1, 0.0, 0.0]);
        assert!(!c.is_f32());
        assert_eq!(c.get(0)[0].to_bits(), f64::from(0.1f32).to_bits());
        assert_eq!(c.get(2)[0].to_bits(), 0.1f64.to_bits());
        assert_eq!(c.len(), 3);

        let mut v = Values::from(vec![1.5f32, 0.1]);
        v.push(0.1);
        assert!(!v.is_f32());
        assert_eq!(v, vec![1.5, f64::from(0.1f32), 0.1]);
        let mut out = [0.0; 2];
        v.gather(0, 2, &mut out);
        assert_eq!(out, [1.5, 0.1]);
    }

    #[test]
    fn equality_is_by_value_whatever_the_width() {
        let a = Values::from(vec![1.0f32, 2.0]);
        let b = Values::from(vec![1.0f64, 2.0]);
        assert_eq!(a, b);
        assert_ne!(a, Values::from(vec![1.0f64, 2.5]));
        assert_eq!(
            Coords::from(vec![[1.0f32, 2.0, 3.0]]),
            Coords::from(vec![[1.0f64, 2.0, 3.0]])
        );
    }
}
