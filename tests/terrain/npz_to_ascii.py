"""Write Debian's Jacksboro DEM (python-matplotlib-data's
sample_data/jacksboro_fault_dem.npz: a zip of .npy arrays, 3" heights over
Tennessee) as an ESRI ASCII grid, rows from the north, with Python's
standard library only; gdal_translate then makes a GeoTIFF of it. The file
names its bounds xmin/xmax/ymin/ymax (its "ymin" is the north).

Usage: python3 tests/terrain/npz_to_ascii.py IN.npz OUT.asc
"""
import ast, struct, sys, zipfile
z = zipfile.ZipFile(sys.argv[1])
def arr(name):
    b = z.read(name + ".npy"); n = struct.unpack("<H", b[8:10])[0]
    h = ast.literal_eval(b[10:10 + n].decode()); return h, b[10 + n:]
def scalar(name): return struct.unpack("<d", arr(name)[1])[0]
h, data = arr("elevation"); rows, cols = h["shape"]
z_ = struct.unpack("<%dh" % (rows * cols), data)
dx = scalar("dx"); west = scalar("xmin"); south = min(scalar("ymin"), scalar("ymax"))
out = open(sys.argv[2], "w")
out.write("ncols %d\nnrows %d\nxllcorner %r\nyllcorner %r\ncellsize %r\n" % (cols, rows, west, south, dx))
for r in range(rows): out.write(" ".join(str(v) for v in z_[r * cols:(r + 1) * cols]) + "\n")
