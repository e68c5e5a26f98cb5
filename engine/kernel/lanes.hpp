// The lane vectors of the kernels' pipelines (kernel/pair_pipeline.hpp,
// kernel/drift_pipeline.hpp): 3-vectors and quaternions of a backend B's
// lane type B::V, with the products written as the scalar reference (Eigen)
// writes them, so that every lane gives the reference's bits: dot products
// sum (x + y) + z, cross products as Eigen's, clamp as std::min(std::max).
#pragma once

namespace rodflow::kernel::pipeline {

template <class B>
struct Vec {
  typename B::V x, y, z;
};

template <class B>
inline typename B::V dot(const Vec<B>& a, const Vec<B>& b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
template <class B>
inline Vec<B> cross(const Vec<B>& a, const Vec<B>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// clamp(x, h) = std::min(std::max(x, -h), h)
template <class B>
inline typename B::V clamp(typename B::V x, typename B::V h) {
  return B::min(B::max(x, -h), h);
}

template <class B>
struct Quat4 {
  typename B::V x, y, z, w;
};

}  // namespace rodflow::kernel::pipeline
