"""Helpers of the reliability fuzz tests (tests/test_reliability_fuzz.py): a TOML writer and
hypothesis strategies that mutate the valid example files (docs/reliability.md)."""
