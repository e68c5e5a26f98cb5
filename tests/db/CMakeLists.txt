# The SQLite task store and queue (db/): real database files in temporary
# directories; the test reads some files with SQLite's own API.
rodflow_test(test_store LINK rodflow::db SQLite::SQLite3)
