//! Shared fixtures for the integration tests in this folder.
