"""Analyses on the engine: assessment by DIN 4150-2, FTA and NS 8176, sweeps on Dask (also
through an FMU, with the one fmpy driver), and the writing of precomputed scenario tables."""
