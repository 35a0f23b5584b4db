"""File input and output (HDF5 results, checkpoints, CSV)."""
