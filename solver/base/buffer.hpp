// Arrays rebuilt with the neighbour lists, sized without giving their storage back.
#pragma once

#include <cstddef>
#include <vector>

namespace rbcflow {

// v resized to n elements, keeping its storage from one list build to the next. A fresh vector
// at every build cost a zeroing on one thread and, for arrays above malloc's mmap threshold (the
// kernel factors, the chunk buffers), a page fault per page at the first touch (2.4 % of the
// whole bench process on 2 threads, about 1 % of its step figure; docs/results/speed.md). Grows
// to exactly n when n exceeds the capacity (never by the vector's doubling; that growth is then
// zeroed and faulted in once), never shrinks: the storage is the largest size seen so far.
// Elements beyond the old size are value-initialised; the others keep stale values, so every
// caller writes all n before reading them.
template <class T>
void resizeKeep(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) {
    std::vector<T>().swap(v);
    v.reserve(n);
  }
  v.resize(n);
}

}  // namespace rbcflow
