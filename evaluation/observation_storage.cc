#include "evaluation/observation_storage.h"

#include "core/error.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>

namespace nook::evaluation {

void ReserveForViews(std::vector<Observation>& observations, size_t size_before, size_t added, int views_done,
                     int total_views, bool first_append) {
  const size_t needed = observations.size() + added;
  const bool more_views = total_views > views_done;
  if (!(first_append && more_views) && needed <= observations.capacity()) return;
  const double rate = static_cast<double>(needed - size_before) / views_done;
  const double margin = first_append ? 2.0 : 1.1;
  observations.reserve(std::max(needed, size_before + static_cast<size_t>(margin * rate * total_views) + 1024));
}

void AdviseHugePagesOnce(const std::vector<Observation>& observations, const void** advised) {
  const size_t bytes = observations.capacity() * sizeof(Observation);
  constexpr size_t kHintBytes = size_t{8} << 20;  // worth a hint from a few huge pages on
  if (observations.data() == *advised || bytes < kHintBytes) return;
  *advised = observations.data();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // The 2 MiB-aligned part of the storage.
  constexpr uintptr_t kHugePage = uintptr_t{2} << 20;
  const uintptr_t data = reinterpret_cast<uintptr_t>(observations.data());
  const uintptr_t begin = (data + kHugePage - 1) & ~(kHugePage - 1);
  const uintptr_t end = (data + bytes) & ~(kHugePage - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#endif
}

void AppendObservations(std::span<const Observation> observations, std::span<const uint64_t> masks,
                        ObservationLog* log) {
  const size_t first = log->observations.size();
  log->observations.insert(log->observations.end(), observations.begin(), observations.end());
  if (masks.empty()) return;
  const uint64_t base = log->sample_masks.size();
  NOOK_CHECK(base + masks.size() < kWholeTriangle) << "sample masks beyond 2^32 words";
  for (size_t i = first; i < log->observations.size(); ++i) {
    if (log->observations[i].masks != kWholeTriangle) log->observations[i].masks += static_cast<uint32_t>(base);
  }
  log->sample_masks.insert(log->sample_masks.end(), masks.begin(), masks.end());
}

}  // namespace nook::evaluation
