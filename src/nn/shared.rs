//! The one way fisx's kernels share an output buffer between rayon tasks: each task writes its
//! own disjoint part (its images, its column block, its partial sum) through a [`SharedMut`]
//! that borrows the whole buffer for as long as any task may use it.

use std::marker::PhantomData;

/// A mutable `f32` buffer handed to several tasks at once. Handing out parts is `unsafe`:
/// the caller promises that no two live parts overlap.
#[derive(Clone, Copy)]
pub struct SharedMut<'a> {
    ptr: *mut f32,
    len: usize,
    _buf: PhantomData<&'a mut [f32]>,
}

// SAFETY: a SharedMut is a `&mut [f32]` split between tasks; `f32` is Send and Sync, and every
// access goes through `part` or `ptr_at`, whose callers guarantee disjointness.
unsafe impl Send for SharedMut<'_> {}
// SAFETY: as above: shared references only hand out disjoint parts.
unsafe impl Sync for SharedMut<'_> {}

impl<'a> SharedMut<'a> {
    pub fn new(buf: &'a mut [f32]) -> Self {
        SharedMut { ptr: buf.as_mut_ptr(), len: buf.len(), _buf: PhantomData }
    }

    /// A buffer known only by its pointer, e.g. a gemm destination or spare capacity.
    ///
    /// # Safety
    /// `ptr` must be valid for reads and writes of `len` elements for `'a`, and nothing else
    /// may access them meanwhile.
    pub unsafe fn from_raw(ptr: *mut f32, len: usize) -> Self {
        SharedMut { ptr, len, _buf: PhantomData }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Elements `off..off + len` as a slice.
    ///
    /// # Safety
    /// No other live part (slice or pointer from this buffer) may overlap it.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn part(&self, off: usize, len: usize) -> &'a mut [f32] {
        assert!(off + len <= self.len, "part {off}..{} of a buffer of {}", off + len, self.len);
        // SAFETY: in bounds (asserted); disjoint from every other live part (the caller's promise).
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(off), len) }
    }

    /// A pointer to element `off` for a kernel that writes up to `extent` elements from there
    /// (at its own strides); still the caller's to keep disjoint from other tasks' writes.
    pub fn ptr_at(&self, off: usize, extent: usize) -> *mut f32 {
        assert!(off + extent <= self.len, "{extent} elements from {off} in a buffer of {}", self.len);
        // SAFETY: off <= len (asserted), so the pointer stays inside the allocation.
        unsafe { self.ptr.add(off) }
    }
}
