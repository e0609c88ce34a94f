#!/usr/bin/env python3
"""A reader of vfb's VTK XML snapshots that is not vfb's: Python's standard
library only (xml.etree, zlib, struct). Used by tests/vtk_xml.sh.

    vtk_xml.py fields XML_RUN LEGACY_RUN   every .vti of XML_RUN/fields against
                                           the legacy .vtk of LEGACY_RUN/fields
                                           (the same run written as
                                           output.format = vtk-legacy), the
                                           collection fields.pvd, index.txt
    vtk_xml.py particles RUN               the last particles/*.vtp against
                                           RUN/particles.csv, particles.pvd
    vtk_xml.py same-points A.vtp B.vtp     the two hold the same points (any order)
    vtk_xml.py tovti LEGACY_RUN            rewrite LEGACY_RUN/fields/*.vtk as .vti
                                           (a writer that is not vfb's: UInt32
                                           headers, 4096-byte zlib blocks) and
                                           index.txt to list them

Prints one line per check, "ok ..." or "FAIL ...", and exits 1 on a failure.
"""
import struct
import sys
import xml.etree.ElementTree as ET
import zlib

failures = 0


def check(cond, what):
    global failures
    print(("ok " if cond else "FAIL ") + what)
    if not cond:
        failures += 1


def load(path):
    """The XML element tree (without the appended bytes) and a decoder."""
    raw = open(path, "rb").read()
    at = raw.index(b"<AppendedData")
    head = raw[:at] + b"</VTKFile>"
    root = ET.fromstring(head)
    tag_end = raw.index(b">", at)
    data0 = raw.index(b"_", tag_end) + 1
    compressed = root.get("compressor") == "vtkZLibDataCompressor"
    word = "<Q" if root.get("header_type") == "UInt64" else "<I"
    wsz = struct.calcsize(word)
    assert root.get("byte_order") == "LittleEndian"

    def decode(el):
        fmt = {"Float64": "d", "Float32": "f", "Int64": "q", "Int32": "i"}[el.get("type")]
        p = data0 + int(el.get("offset"))
        if compressed:
            nb, bs, last = struct.unpack_from("<3" + word[1], raw, p)
            sizes = struct.unpack_from("<%d%s" % (nb, word[1]), raw, p + 3 * wsz)
            q = p + (3 + nb) * wsz
            out = b""
            for b, cs in enumerate(sizes):
                block = zlib.decompress(raw[q : q + cs])
                want = last if (b == nb - 1 and last) else bs
                assert len(block) == want, "block %d: %d bytes, want %d" % (b, len(block), want)
                out += block
                q += cs
        else:
            (n,) = struct.unpack_from(word, raw, p)
            out = raw[p + wsz : p + wsz + n]
        k = len(out) // struct.calcsize(fmt)
        return list(struct.unpack("<%d%s" % (k, fmt), out))

    return root, decode


def legacy_fields(path):
    """Tokens of a legacy ASCII snapshot: {name: [text of each value]}, time."""
    toks = open(path).read().split("\n")
    fields, name, time = {}, None, None
    i = 0
    while i < len(toks):
        line = toks[i]
        if line.startswith("TIME 1 1 double"):
            time = float(toks[i + 1])
        if line.startswith("SCALARS"):
            name = line.split()[1]
            fields[name] = []
            i += 2
            continue
        if name is not None and line and not line[0].isalpha():
            fields[name].extend(line.split())
        i += 1
    return fields, time


def read_index(path):
    rows = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        f, t = line.split()
        rows.append((f, t))
    return rows


def pvd_entries(path):
    root = ET.parse(path).getroot()
    check(root.get("type") == "Collection", "%s is a Collection" % path)
    return [(d.get("file"), d.get("timestep")) for d in root.iter("DataSet")]


def check_fields(xml_run, legacy_run):
    idx = read_index(xml_run + "/fields/index.txt")
    pvd = pvd_entries(xml_run + "/fields/fields.pvd")
    check(len(idx) > 1, "index.txt lists %d snapshots" % len(idx))
    check(pvd == idx, "fields.pvd lists the files and times of index.txt")
    leg = read_index(legacy_run + "/fields/index.txt")
    check([t for _, t in leg] == [t for _, t in idx], "the legacy run has the same times")
    for (f, t), (lf, _) in zip(idx, leg):
        root, decode = load(xml_run + "/fields/" + f)
        img = root.find("ImageData")
        ext = [int(v) for v in img.get("WholeExtent").split()]
        nx, nz = ext[1] - ext[0], ext[3] - ext[2]
        tv = [a for a in root.find("ImageData/FieldData") if a.get("Name") == "TimeValue"]
        time = decode(tv[0])[0]
        check("%.9g" % time == t, "%s: TimeValue %r is the index time %s" % (f, time, t))
        lfields, ltime = legacy_fields(legacy_run + "/fields/" + lf)
        check(ltime == time, "%s: the legacy TIME equals TimeValue" % f)
        cells = root.find("ImageData/Piece/CellData")
        names = [a.get("Name") for a in cells]
        check(names == list(lfields), "%s: fields %s as in the legacy file" % (f, " ".join(names)))
        for a in cells:
            v = decode(a)
            ok = len(v) == nx * nz and ["%.9g" % x for x in v] == lfields[a.get("Name")]
            check(ok, "%s: %s, %d x %d values, each prints as the legacy file's"
                  % (f, a.get("Name"), nx, nz))


def check_particles(run):
    idx = read_index(run + "/particles/index.txt")
    pvd = pvd_entries(run + "/particles/particles.pvd")
    check(pvd == idx and len(idx) > 1, "particles.pvd lists the %d snapshots of index.txt" % len(idx))
    f, t = idx[-1]
    root, decode = load(run + "/particles/" + f)
    piece = root.find("PolyData/Piece")
    n = int(piece.get("NumberOfPoints"))
    pts = decode(piece.find("Points/DataArray"))
    arrays = {a.get("Name"): a for a in piece.find("PointData")}
    rad = decode(arrays["radius"])
    vel = decode(arrays["velocity"])
    conn = decode(piece.find("Verts/DataArray[@Name='connectivity']"))
    check(len(pts) == 3 * n and len(rad) == n and len(vel) == 3 * n, "%s: %d particles" % (f, n))
    check(conn == list(range(n)), "%s: one vertex per particle" % f)
    rows = []
    for line in open(run + "/particles.csv"):
        if line.startswith("#") or line.startswith("x"):
            continue
        rows.append(tuple(float(v) for v in line.split(",")))
    mine = sorted(
        (pts[3 * i], pts[3 * i + 1], pts[3 * i + 2], vel[3 * i], vel[3 * i + 1], vel[3 * i + 2],
         2 * rad[i]) for i in range(n))
    check(mine == sorted(rows), "%s: positions, velocities, diameters equal particles.csv's "
          "to the bit" % f)


def to_vti(run):
    """Every legacy snapshot of run/fields as a .vti; index.txt then lists those."""
    idx = read_index(run + "/fields/index.txt")
    out_idx = ["# file time_s"]
    for f, t in idx:
        lines = open(run + "/fields/" + f).read().split("\n")
        dims = [int(v) for v in next(l for l in lines if l.startswith("DIMENSIONS")).split()[1:]]
        sp = next(l for l in lines if l.startswith("SPACING")).split()[1:]
        org = next(l for l in lines if l.startswith("ORIGIN")).split()[1:]
        fields, time = legacy_fields(run + "/fields/" + f)
        blobs, tags, off = [], [], 0
        for name, vals in [("TimeValue", [str(time)])] + list(fields.items()):
            raw = struct.pack("<%dd" % len(vals), *[float(v) for v in vals])
            bs = 4096
            blocks = [zlib.compress(raw[i : i + bs], 6) for i in range(0, len(raw), bs)]
            last = len(raw) % bs
            blob = struct.pack("<%dI" % (3 + len(blocks)), len(blocks), bs, last,
                               *[len(b) for b in blocks]) + b"".join(blocks)
            tags.append((name, off))
            blobs.append(blob)
            off += len(blob)
        cells = "".join('<DataArray type="Float64" Name="%s" format="appended" offset="%d"/>'
                        % t for t in tags[1:])
        head = ('<?xml version="1.0"?>\n<VTKFile type="ImageData" version="0.1" '
                'byte_order="LittleEndian" compressor="vtkZLibDataCompressor">'
                '<ImageData WholeExtent="0 %d 0 %d 0 0" Origin="%s %s 0" Spacing="%s %s 1">'
                '<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" '
                'format="appended" offset="0"/></FieldData>'
                '<Piece Extent="0 %d 0 %d 0 0"><CellData>%s</CellData></Piece></ImageData>'
                '<AppendedData encoding="raw">_' % (dims[0] - 1, dims[1] - 1, org[0], org[1],
                                                    sp[0], sp[1], dims[0] - 1, dims[1] - 1,
                                                    cells))
        name = f[:-4] + ".vti"
        with open(run + "/fields/" + name, "wb") as o:
            o.write(head.encode() + b"".join(blobs) + b"</AppendedData></VTKFile>\n")
        out_idx.append("%s %s" % (name, t))
    with open(run + "/fields/index.txt", "w") as o:
        o.write("\n".join(out_idx) + "\n")
    print("ok wrote %d .vti files" % len(idx))


if __name__ == "__main__":
    if sys.argv[1] == "fields":
        check_fields(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "particles":
        check_particles(sys.argv[2])
    elif sys.argv[1] == "same-points":
        pts = []
        for path in sys.argv[2:4]:
            root, decode = load(path)
            p = decode(root.find("PolyData/Piece/Points/DataArray"))
            pts.append(sorted(zip(p[0::3], p[1::3], p[2::3])))
        check(len(pts[0]) > 0 and pts[0] == pts[1], "%d points, the same in both" % len(pts[0]))
    elif sys.argv[1] == "tovti":
        to_vti(sys.argv[2])
    else:
        sys.exit("usage: vtk_xml.py fields XML_RUN LEGACY_RUN | particles RUN | tovti LEGACY_RUN")
    sys.exit(1 if failures else 0)
