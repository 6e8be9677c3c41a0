"""Reports: plots, terminal tables, exports (sit above problems, algorithms and runs)."""
