// Heap allocations (global operator new) of an executable so far, for the real-time rule
// "nothing allocated per call after warm-up". Link allocation_count.cpp into the executable:
// it replaces the global operator new / delete.
#pragma once

namespace stewart::vision::test {

long allocationCount();
/// False under AddressSanitizer (its runtime owns operator new): allocationCount() stays 0 there.
bool allocationsCounted();

}  // namespace stewart::vision::test
