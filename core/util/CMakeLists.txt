target_sources(mcvr_core PRIVATE arg_parser.cpp crc32c.cpp parallel.cpp parse.cpp progress_bar.cpp
  huge_pages.cpp resource_usage.cpp text_file.cpp)
