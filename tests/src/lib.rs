//! Independent numeric references used by the end-to-end tests.
