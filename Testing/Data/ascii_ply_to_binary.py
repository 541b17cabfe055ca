#!/usr/bin/python3
"""Re-encode a Stanford range-scan PLY (ASCII: float x y z vertices and a uchar/int range_grid
list) as binary little-endian PLY with the same header lines and the same values.

The floats are parsed from their decimal text into float32, which is what every PLY reader
(vtkPLYReader included) stores, so the binary file decodes to the identical numbers; the
script checks that by parsing both files and comparing bit for bit.
"""
import sys
import numpy as np


def parse_ascii(path):
    with open(path, "rb") as f:
        lines = [l.rstrip(b"\r") for l in f.read().split(b"\n")]
    end = lines.index(b"end_header")
    header = [l.decode() for l in lines[: end + 1]]
    nvert = int([l for l in header if l.startswith("element vertex")][0].split()[2])
    ngrid = int([l for l in header if l.startswith("element range_grid")][0].split()[2])
    body = lines[end + 1:]
    verts = np.array([[np.float32(t) for t in body[i].split()] for i in range(nvert)], dtype="<f4")
    grid = []
    for i in range(nvert, nvert + ngrid):
        toks = body[i].split()
        grid.append([int(t) for t in toks[1:]])
        assert int(toks[0]) == len(toks) - 1
    return header, verts, grid


def write_binary(path, header, verts, grid):
    header = [("format binary_little_endian 1.0" if l.startswith("format") else l) for l in header]
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode())
        f.write(verts.astype("<f4").tobytes())
        for cell in grid:
            f.write(np.uint8(len(cell)).tobytes())
            f.write(np.array(cell, dtype="<i4").tobytes())


def parse_binary(path, nvert, ngrid):
    data = open(path, "rb").read()
    start = data.index(b"end_header\n") + len(b"end_header\n")
    verts = np.frombuffer(data, dtype="<f4", count=3 * nvert, offset=start).reshape(-1, 3)
    pos = start + 12 * nvert
    grid = []
    for _ in range(ngrid):
        k = data[pos]
        grid.append(list(np.frombuffer(data, dtype="<i4", count=k, offset=pos + 1)))
        pos += 1 + 4 * k
    assert pos == len(data)
    return verts, grid


if __name__ == "__main__":
    src, dst = sys.argv[1], sys.argv[2]
    header, verts, grid = parse_ascii(src)
    write_binary(dst, header, verts, grid)
    v2, g2 = parse_binary(dst, len(verts), len(grid))
    assert np.array_equal(verts.view("<u4"), v2.view("<u4")), "vertices differ"
    assert grid == [list(map(int, c)) for c in g2], "range grid differs"
    print(f"{src} -> {dst}: {len(verts)} vertices, {len(grid)} grid cells, identical")
