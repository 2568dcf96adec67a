"""Floor plans to grids: rasterisation and the sharded raster store."""
