// Per-thread caches of the localiser's precomputed tables (disc templates, fit windows, ray tables), one per marker
// radius and blur in use: markers of one sensor differ in size (perspective), so the tables of a few radii are kept
// rather than rebuilt whenever the radius changes. Private to tactile::tracking.
#pragma once

#include <array>
#include <memory>

namespace tactile::tracking::detail {

/// A ring of the most recently built tables of type T (T has float members radius and sigma).
template <class T>
struct TableCache {
  static constexpr size_t kSlots = 24;
  std::array<std::unique_ptr<T>, kSlots> slots;
  size_t next = 0;
};

template <class T>
TableCache<T>& cache_of() {
  thread_local TableCache<T> cache;
  return cache;
}

/// Points `slot` at the table for (radius, sigma): true if it was built already, false if `slot` is a slot to build it
/// in (the oldest one is reused). A table returned stays valid until kSlots other tables have been built.
template <class T>
bool lookup(TableCache<T>& c, float radius, float sigma, T*& slot) {
  for (auto& s : c.slots) {
    if (s && s->radius == radius && s->sigma == sigma) {
      slot = s.get();
      return true;
    }
  }
  auto& s = c.slots[c.next];
  c.next = (c.next + 1) % TableCache<T>::kSlots;
  if (!s) s = std::make_unique<T>();
  slot = s.get();
  return false;
}

}  // namespace tactile::tracking::detail
