"""Benchmarks: each reports its numbers against a baseline measured in the same run.
`showface bench NAME` runs `core.bench.NAME.run(...)`."""
