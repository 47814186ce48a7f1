# mcvr_catalogue: the volumes a server offers (names, files, content
# hashes) and who may see them (per-volume tokens), with their routes.
add_library(mcvr_catalogue STATIC
  catalogue_routes.cpp
  file_stamp.cpp
  transfer_files.cpp
  folder_paths.cpp
  volume_access.cpp
  volume_catalogue.cpp
  volume_hash_cache.cpp
  url_tickets.cpp
  volume_tokens.cpp)
target_link_libraries(mcvr_catalogue PUBLIC mcvr_net mcvr_core PRIVATE OpenSSL::Crypto mcvr_warnings)
