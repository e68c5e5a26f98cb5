// The kernels' backends: Scalar (any x86-64, and the reference for the
// others) and Avx512 (AVX-512F/DQ/VL, chosen at run time when the CPU has
// it; kernel/avx512.cpp is compiled with those flags alone and shares no
// inline function with the rest of the program). Which one runs is chosen in
// kernel/dispatch.hpp.
#pragma once

namespace rodflow::kernel {

enum class Backend { Scalar, Avx512 };

}  // namespace rodflow::kernel
