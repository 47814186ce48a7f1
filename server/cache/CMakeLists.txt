# mcvr_cache: the cloud cache (content-named clouds, single-flight build
# jobs, lock files shared between replicas) and its routes.
add_library(mcvr_cache STATIC
  cache_budget.cpp
  cache_metrics.cpp
  cloud_cache.cpp
  cloud_audience.cpp
  cloud_download.cpp
  cloud_identity.cpp
  cloud_routes.cpp
  file_lock.cpp
  job_queue.cpp
  volume_memory.cpp)
target_link_libraries(mcvr_cache PUBLIC mcvr_catalogue mcvr_net mcvr_protocol mcvr_core
  PRIVATE mcvr_warnings)
