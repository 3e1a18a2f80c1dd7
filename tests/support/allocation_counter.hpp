#pragma once
/// Counts every operator new of the process (Pinocchio's CHECK_RUNTIME_MALLOC idea). Link
/// cobot_guard_allocation_counter into a test to replace the global operator new/delete.

namespace cobot_guard::test {

/// Heap allocations made through operator new since the process started.
long allocation_count() noexcept;

}  // namespace cobot_guard::test
