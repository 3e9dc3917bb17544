// The heap bytes a program has in use and their peak, counted by interposing glibc's malloc
// family (heap_counter.cpp): what a benchmark reports as the memory one call needs.
#pragma once

#include <cstddef>

namespace comap::bench {

/// True when the counter works (glibc); elsewhere the figures below stay 0.
bool heapCounted();
/// Bytes allocated and not yet freed (malloc_usable_size of each block).
std::size_t heapInUse();
/// The largest heapInUse() since the last resetHeapPeak().
std::size_t heapPeak();
/// Start a new peak from the bytes in use now.
void resetHeapPeak();

}  // namespace comap::bench
