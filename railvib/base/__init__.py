"""The base layer: argument checks (ArgumentError), the one cache, atomic file writing, progress
reporting, the wavenumber quadrature and TOML-table conversion. Imports nothing of railvib."""
