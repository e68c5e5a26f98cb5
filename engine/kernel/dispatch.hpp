// The kernel layer's entry: which backends this CPU and build can run, and
// the pair, drift and kick functions of a backend. The Scalar backend is
// defined beside the dispatch (kernel/dispatch.cpp), the AVX-512 one in
// kernel/avx512.cpp; both instantiate the same pipelines
// (kernel/pair_pipeline.hpp, kernel/drift_pipeline.hpp), so every backend
// gives the Scalar backend's bits.
#pragma once

#include "kernel/backend.hpp"
#include "kernel/drift_kernel.hpp"
#include "kernel/pair_kernel.hpp"

namespace rodflow::kernel {

// Whether this CPU (and this build) can run the backend.
bool available(Backend b) noexcept;
// The fastest available backend.
Backend best_backend() noexcept;
const char* backend_name(Backend b) noexcept;

// friction: the frictional variant (rod path only; kernel/pair_pipeline.hpp);
// pair_damping: each pair's dashpot from its reduced mass (PairInput).
ChunkFunction chunk_function(Backend b, bool rod, bool friction = false,
                             bool pair_damping = false) noexcept;
// spin (with rod false): spinning spheres (angular momentum, no orientation).
DriftFunction drift_function(Backend b, bool rod, bool spin = false) noexcept;
KickFunction kick_function(Backend b, bool rod) noexcept;

}  // namespace rodflow::kernel
