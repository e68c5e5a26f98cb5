# The SQLite task store and queue (db/): real database files in temporary
# directories; the test reads some files with SQLite's own API.
rodflow_test(test_store LINK rodflow::db SQLite::SQLite3)
# The queue's transitions against a reference model of db/store.hpp.
rodflow_test(test_queue LINK rodflow::db)
