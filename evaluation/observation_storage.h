// How the observation log's storage grows while views are appended to it (visibility.cc).
// Internal to nook::evaluation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evaluation/visibility.h"

namespace nook::evaluation {

// Makes room for `added` more observations in a log that held `size_before` when this run of
// `total_views` views began and now holds the first `views_done` of them (those being appended
// included). Reserved for all the views at the rate so far: generously (2x) at the first append,
// because the first views may see less than the rest and reserved pages that are never written
// cost address space, not memory; +10 % when a later append falls short, when the rate is known
// better. Doubling would hold two copies of a log of millions of observations during the copy.
void ReserveForViews(std::vector<Observation>& observations, size_t size_before, size_t added, int views_done,
                     int total_views, bool first_append);

// Asks the kernel for 2 MiB pages over the storage, once per allocation (`*advised`: the storage
// last advised). The log is written once, front to back; with 4 KiB pages its first-touch page
// faults cost up to a fifth of the per-view loop (virtualised machine, 1M-triangle benchmark).
// Only a hint (transparent huge pages in "madvise" mode), it changes no result; from 8 MiB on,
// and ignored where there is no madvise.
void AdviseHugePagesOnce(const std::vector<Observation>& observations, const void** advised);

// Appends `observations` whose Observation::masks index into `masks` (one block's or one shard's
// own bit sets) to the log, rebasing those indices onto log->sample_masks.
void AppendObservations(std::span<const Observation> observations, std::span<const uint64_t> masks,
                        ObservationLog* log);

}  // namespace nook::evaluation
