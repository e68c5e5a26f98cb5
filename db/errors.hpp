// The store's errors, apart from the store itself so that its SQLite layer
// (sqlite.hpp) can throw them.
#pragma once

#include <stdexcept>

namespace rodflow::db {

// Any failure of the store: a SQLite error (the message names what was
// attempted, the SQL and SQLite's message and code), a schema newer than this
// code, or a bad argument (the message names it and the allowed values).
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// The database stayed locked by another connection for the whole busy
// timeout (kBusyTimeout): retrying later may succeed.
class StoreBusy : public StoreError {
 public:
  using StoreError::StoreError;
};

}  // namespace rodflow::db
