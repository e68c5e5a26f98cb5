find_package(SQLite3 REQUIRED)

add_library(rodflow_db
  sqlite.cpp
  connection.cpp
  schema.cpp
  queue.cpp
  results.cpp
  snapshot.cpp
)
add_library(rodflow::db ALIAS rodflow_db)
target_include_directories(rodflow_db PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# store.hpp does not include sqlite3.h; only the implementation needs SQLite.
target_link_libraries(rodflow_db PRIVATE SQLite::SQLite3)
