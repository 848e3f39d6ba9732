"""Scenarios, compiled integration, results files and plots."""
