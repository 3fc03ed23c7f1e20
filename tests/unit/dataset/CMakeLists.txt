tactile_add_test(dataset_format_test SOURCES dataset_test.cpp LIBS tactile::dataset LABELS unit TIMEOUT 120)
tactile_add_test(dataset_csv_test SOURCES csv_test.cpp LIBS tactile::dataset ZLIB::ZLIB LABELS unit TIMEOUT 60)
