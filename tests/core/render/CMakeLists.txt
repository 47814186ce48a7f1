# tests for core/render
