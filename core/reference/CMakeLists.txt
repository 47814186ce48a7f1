# Exact and numerical reference integrators.
