"""The base layer: argument checks (ArgumentError), the one cache, atomic file writing, progress
reporting, the numerical settings (every quadrature and grid) and TOML-table conversion. Imports
nothing of railvib."""
