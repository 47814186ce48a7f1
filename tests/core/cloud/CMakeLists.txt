# tests for core/cloud
