# Exact and numerical reference integrators.
target_sources(mcvr_core PRIVATE axis_projection.cpp)
