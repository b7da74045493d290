"""Studies: sweep specs expanded into runs, executed serially, on processes or on Dask, and reported."""
