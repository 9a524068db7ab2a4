"""Moving base: base-motion loads and matrices, ground-motion models, seismic outputs."""
