#pragma once
/// Counts every heap allocation of the process (Pinocchio's CHECK_RUNTIME_MALLOC idea). Link
/// cobot_guard_allocation_counter into a test to replace the global operator new/delete and,
/// outside AddressSanitizer, malloc and its relatives.

namespace cobot_guard::test {

/// Heap allocations since the process started: operator new and, where counts_malloc(), every
/// malloc, calloc, realloc and aligned allocation.
long allocation_count() noexcept;

/// False under AddressSanitizer (which owns malloc): only operator new is counted there.
bool counts_malloc() noexcept;

}  // namespace cobot_guard::test
