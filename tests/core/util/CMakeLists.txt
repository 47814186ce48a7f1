mcvr_add_test(test_util SOURCES test_huge_pages.cpp LABELS core util)
