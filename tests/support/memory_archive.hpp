// An in-memory checkpoint archive with the contract of the HDF5 one
// (system/archive.hpp), for the continuation tests.
#pragma once

#include <cstring>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "geometry/vec.hpp"
#include "system/archive.hpp"

namespace rodflow::testing {

class MemoryArchive {
 public:
  bool loading() const { return loading_; }
  void start_loading() { loading_ = true; }

  template <class T>
  void io(const std::string& name, T& value) {
    if (loading_) {
      auto it = data_.find(name);
      if (it == data_.end()) throw CheckpointError("missing " + name);
      std::size_t pos = 0;
      read(it->second, pos, value);
    } else {
      std::vector<unsigned char> bytes;
      write(bytes, value);
      data_[name] = std::move(bytes);
    }
  }
  std::size_t entries() const { return data_.size(); }

 private:
  template <class T>
  static constexpr bool raw = std::is_trivially_copyable_v<T> || std::is_same_v<T, Quat> ||
                              std::is_same_v<T, Vec3> || std::is_same_v<T, Mat3>;
  template <class T>
  static void write(std::vector<unsigned char>& b, const T& v) {
    if constexpr (raw<T>) {
      const auto* p = reinterpret_cast<const unsigned char*>(&v);
      b.insert(b.end(), p, p + sizeof(T));
    } else if constexpr (std::is_same_v<T, std::string>) {
      write(b, v.size());
      b.insert(b.end(), v.begin(), v.end());
    } else {  // a vector
      write(b, v.size());
      for (const auto& x : v) write(b, x);
    }
  }
  template <class T>
  static void read(const std::vector<unsigned char>& b, std::size_t& pos, T& v) {
    if constexpr (raw<T>) {
      std::memcpy(static_cast<void*>(&v), b.data() + pos, sizeof(T));
      pos += sizeof(T);
    } else if constexpr (std::is_same_v<T, std::string>) {
      std::size_t n = 0;
      read(b, pos, n);
      v.assign(b.begin() + static_cast<long>(pos), b.begin() + static_cast<long>(pos + n));
      pos += n;
    } else {
      std::size_t n = 0;
      read(b, pos, n);
      v.resize(n);
      for (auto& x : v) read(b, pos, x);
    }
  }
  bool loading_ = false;
  std::map<std::string, std::vector<unsigned char>> data_;
};

}  // namespace rodflow::testing
