"""The input layer: model files (models/*.toml) to a Scenario, measured data (roughness spectra,
axle-box accelerations) from files, and the precomputed tables of a scenario."""
