target_sources(mcvr_core PRIVATE arg_parser.cpp cpu_features.cpp crc32c.cpp huge_pages.cpp
  interrupt_cleanup.cpp nested_json.cpp parallel.cpp parse.cpp progress_bar.cpp radix_sort.cpp
  resource_usage.cpp text_file.cpp)
