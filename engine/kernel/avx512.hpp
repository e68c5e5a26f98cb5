// The AVX-512 backend's functions (kernel/avx512.cpp), for the dispatch
// alone: each is null when the compiler could not build the backend.
#pragma once

#include "kernel/drift_kernel.hpp"
#include "kernel/pair_kernel.hpp"

namespace rodflow::kernel::detail {

ChunkFunction avx512_chunk_function(bool rod, bool friction, bool pair_damping) noexcept;
DriftFunction avx512_drift_function(bool rod, bool spin) noexcept;
KickFunction avx512_kick_function(bool rod) noexcept;

}  // namespace rodflow::kernel::detail
