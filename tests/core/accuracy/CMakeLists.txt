mcvr_add_test(test_accuracy SOURCES xray_accuracy_test.cpp LABELS core accuracy)
