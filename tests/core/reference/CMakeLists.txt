# tests for core/reference
