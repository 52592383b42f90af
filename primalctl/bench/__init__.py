"""Benchmarks behind ``primalctl bench``: each returns a plain dict, medians over repeats."""
