// Counting replacements of the global allocation functions, for tests that prove a per-frame
// operation allocates nothing once warm (STYLE.md "Hot loops"). Link counting_allocator.cc into
// the test binary itself (it replaces operator new for the whole binary), not into a library.
#pragma once

namespace geomocap::test {

// Resets the count and counts every operator new from now on.
void StartCountingAllocations();
// Stops counting; returns the allocations since the start.
long StopCountingAllocations();

}  // namespace geomocap::test
