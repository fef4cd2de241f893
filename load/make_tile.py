"""Write a synthetic one-degree DEM tile like SRTM's and GLO-30's 1" ones:
3601 x 3601 Int16 heights (600-2400 m of smooth relief and 4 m of noise)
over 7-8 E, 46-47 N, DEFLATE-compressed in tiles, predictor 1 or 2, no-data
-32768. Needs GDAL's Python bindings and numpy (Debian: python3-gdal).

Usage: python3 load/make_tile.py OUT.tif [PREDICTOR]
"""

import sys

import numpy as np
from osgeo import gdal, osr

N = 3601


def main(out, predictor):
    y, x = np.mgrid[0:N, 0:N].astype(np.float32) / N
    noise = np.random.default_rng(7).normal(0, 4, (N, N))
    h = 1500 + 900 * np.sin(7.1 * x + 1.3) * np.cos(5.3 * y) + 300 * np.sin(31 * x * y) + noise
    options = ["COMPRESS=DEFLATE", "TILED=YES", f"PREDICTOR={predictor}"]
    ds = gdal.GetDriverByName("GTiff").Create(out, N, N, 1, gdal.GDT_Int16, options)
    # Pixel centres on whole arc seconds, the tile's edges on whole degrees.
    ds.SetGeoTransform([7.0 - 0.5 / 3600, 1 / 3600, 0, 47.0 + 0.5 / 3600, 0, -1 / 3600])
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(4326)
    ds.SetProjection(srs.ExportToWkt())
    band = ds.GetRasterBand(1)
    band.SetNoDataValue(-32768)
    band.WriteArray(h.astype(np.int16))
    ds.FlushCache()


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 2)
