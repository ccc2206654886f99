"""Benchmarks behind ``arl bench``: each prints JSON lines, one per measured figure."""
