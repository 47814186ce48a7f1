# tests for core/volume
