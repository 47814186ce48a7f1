# tests for core/sampling
